"""Seeded robustness trials of the closed loop (issue 6): one demonstration
(or a strategy library), one target, N perturbed simulator scenarios, each run
by exemplar.run.

    python -m exemplar.run.trials DEMO TARGET --family offset [--trials 10] [--need 9] [--jobs 2] [--out DIR]

DEMO is a demonstration JSON or a strategy library (library.json or its folder,
docs/strategy-library.md); with a library the friction family takes the hand
friction of the strategy the planner chooses when the target does not give it.

Families (the issue's three, each on its own):
  offset    the box up to 2 cm off its expected place along and across the
            tumble direction (uniform in +-2 cm each) and up to 3 deg of yaw
  vision    vision noise 1 mm / 0.5 deg with 20 ms latency (60 Hz)
  friction  the true hand friction 20 % below what the plan assumes
Trial i uses seed SEED0 + i for both its perturbation and the simulator's
noise, so a failing trial can be rerun alone (its scenario file is kept).

Prints one line per trial and a summary; writes DIR/trials.json. Exit status
0 when at least --need trials succeeded, 1 otherwise (2: bad arguments).
"""
from __future__ import annotations

import argparse
import concurrent.futures as cf
import json
import math
import pathlib
import subprocess
import sys
import time

import numpy as np

from exemplar.paths import ROOT

FAMILIES = ("offset", "vision", "friction")


def scenario(family: str, seed: int, mu_hand: float) -> dict:
    rng = np.random.default_rng(seed)
    s = {"format": "exemplar-sim-scenario", "version": 1, "seed": int(seed)}
    if family == "offset":
        along, across = rng.uniform(-0.02, 0.02, 2)
        yaw = rng.uniform(-math.radians(3), math.radians(3))
        s["box"] = {"offset_along": round(float(along), 5), "offset_across": round(float(across), 5),
                    "yaw": round(float(yaw), 5)}
        s["description"] = f"box {along * 100:+.2f} cm along, {across * 100:+.2f} cm across, yaw {math.degrees(yaw):+.2f} deg"
    elif family == "vision":
        s["vision"] = {"rate": 60, "latency": 0.020, "position_noise": 0.001, "angle_noise": round(math.radians(0.5), 6)}
        s["description"] = "vision noise 1 mm / 0.5 deg, 20 ms latency"
    elif family == "friction":
        s["friction"] = {"hand_box": round(0.8 * mu_hand, 6)}
        s["description"] = f"hand friction {0.8 * mu_hand:.3f}, 20 % below the planned {mu_hand:.3f}"
    else:
        raise ValueError(f"unknown family {family!r} (one of {', '.join(FAMILIES)})")
    return s


def run_trial(demo, target, scen_path: pathlib.Path, out: pathlib.Path, timeout: float) -> dict:
    t0 = time.monotonic()
    r = subprocess.run([sys.executable, "-m", "exemplar.run", str(demo), str(target), "--scenario", str(scen_path),
                        "--out", str(out), "--no-plots"], capture_output=True, text=True, timeout=timeout)
    (out / "run.log").write_text(r.stdout + r.stderr)
    result = {"exit": r.returncode, "wall_s": time.monotonic() - t0}
    if (out / "result.json").exists() and r.returncode in (0, 1):
        res = json.loads((out / "result.json").read_text())
        result["success"] = res["success"]
        result["failed"] = [k for k, c in res["checks"].items() if not c["ok"]]
        result["checks"] = {k: c["value"] for k, c in res["checks"].items()}
    else:
        result["success"] = False
        lines = (r.stderr.strip().splitlines() or ["no output"])
        result["failed"] = [lines[-1]]
    return result


def demo_mu_hand(demo) -> float:
    """The hand friction the plan assumes when the target gives none: the library's
    target_mu_hand (a plain demonstration's own mu_hand), the same for every strategy."""
    from exemplar.formats import library

    return library.read(demo).target_mu_hand()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m exemplar.run.trials", allow_abbrev=False, description=__doc__.split("\n\n")[0])
    ap.add_argument("demo", help="demonstration JSON, or a strategy library (library.json or its folder)")
    ap.add_argument("target", help="target object JSON")
    ap.add_argument("--family", required=True, choices=FAMILIES)
    ap.add_argument("--trials", type=int, default=10, help="how many trials, a count")
    ap.add_argument("--need", type=int, default=9, help="successes required for exit status 0")
    ap.add_argument("--seed0", type=int, default=100, help="the first trial's scenario seed (then seed0 + 1, ...)")
    ap.add_argument("--jobs", type=int, default=2, help="trials run at once (each in its own network namespace)")
    ap.add_argument("--timeout-s", type=float, default=300.0, help="s per trial")
    ap.add_argument("--out", default=str(ROOT / "out" / "trials"))
    args = ap.parse_args(argv)
    if args.trials < 1 or not 0 <= args.need <= args.trials:
        ap.error("need 0 <= --need <= --trials, --trials >= 1")

    out = pathlib.Path(args.out) / args.family
    out.mkdir(parents=True, exist_ok=True)
    tgt = json.loads(pathlib.Path(args.target).read_text())
    mu_hand = float(tgt["mu_hand"]) if "mu_hand" in tgt else demo_mu_hand(args.demo)

    jobs = {}
    print(f"{args.family}: {args.trials} trials of {pathlib.Path(args.target).stem}, {args.jobs} at a time", flush=True)
    with cf.ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        for i in range(args.trials):
            seed = args.seed0 + i
            d = out / f"trial-{i:02d}"
            d.mkdir(exist_ok=True)
            sc = scenario(args.family, seed, mu_hand)
            (d / "scenario.json").write_text(json.dumps(sc, indent=1) + "\n")
            jobs[pool.submit(run_trial, args.demo, args.target, d / "scenario.json", d, args.timeout_s)] = (i, seed, sc)
        results = []
        for f in cf.as_completed(jobs):
            i, seed, sc = jobs[f]
            try:
                r = f.result()
            except subprocess.TimeoutExpired:
                r = {"exit": 3, "success": False, "failed": [f"timed out after {args.timeout_s} s"]}
            r.update(trial=i, seed=seed, scenario=sc.get("description", ""))
            results.append(r)
            mark = "ok  " if r["success"] else "FAIL"
            print(f"  {mark} trial {i:2d} (seed {seed}): {r['scenario']}"
                  + ("" if r["success"] else f"  -- {', '.join(r['failed'])}"), flush=True)
    results.sort(key=lambda r: r["trial"])
    ok = sum(r["success"] for r in results)
    summary = {"family": args.family, "target": str(args.target), "trials": args.trials, "succeeded": ok,
               "need": args.need, "results": results}
    (out / "trials.json").write_text(json.dumps(summary, indent=1) + "\n")
    worst = {}
    for r in results:
        for k, v in r.get("checks", {}).items():
            worst[k] = max(worst.get(k, -math.inf), v)
    print(f"{args.family}: {ok}/{args.trials} succeeded (need {args.need}); worst: "
          + ", ".join(f"{k} {v:.3g}" for k, v in worst.items()))
    return 0 if ok >= args.need else 1


if __name__ == "__main__":
    raise SystemExit(main())
