"""python -m exemplar.campaign: N seeded random objects, each planned and run in closed loop.

    python -m exemplar.campaign [DEMO] [-n 20] [--seed 1] [--jobs 2 | --ray [--ray-address ADDR]] [--out DIR]

Object i of seed S is distribution.draw(S, i) (docs/campaign.md states the
distribution); its run is `python -m exemplar.run DEMO TARGET --scenario S
--no-plots --out DIR/runs/obj-i` in a subprocess. Prints one line per finished
run with the counts so far and an ETA; writes DIR/runs/obj-i/run.json per run,
DIR/summary.json and DIR/summary.txt, and the plots DIR/campaign-*.png. A run
whose run.json exists is skipped, so rerunning the same command resumes.

Exit status: 0 every run has a verdict (success, refused or failed) and the
--min-* thresholds hold; 1 a run ended in error (timeout, crash, a part not
answering) or a threshold failed; 2 bad input.
"""
from __future__ import annotations

import argparse
import json
import os
import pathlib
import subprocess
import sys
import time

from exemplar.campaign import distribution, runner, summary
from exemplar.paths import ROOT

DEFAULT_DEMO = ROOT / "data" / "demonstration.json"
CAMPAIGN_FORMAT = "exemplar-campaign"
SAME = ("seed", "demo", "ranges")  # what a resumed campaign must share with the one in its folder


def parser() -> argparse.ArgumentParser:
    R = distribution.Ranges()
    ap = argparse.ArgumentParser(prog="python -m exemplar.campaign", allow_abbrev=False,
                                 description=__doc__.split("\n\n")[0])
    ap.add_argument("demo", nargs="?", default=str(DEFAULT_DEMO),
                    help=f"demonstration or strategy library, passed to exemplar.run as is (default {DEFAULT_DEMO.relative_to(ROOT)})")
    ap.add_argument("-n", "--objects", type=int, default=20, help="how many objects, a count")
    ap.add_argument("--seed", type=int, default=1, help="the campaign's seed; object i draws from (seed, i)")
    ap.add_argument("--out", default=str(ROOT / "out" / "campaign"), help="output folder (resumed if it holds runs)")
    ap.add_argument("--jobs", type=int, default=2, help="runs at once, a count (with --ray and no address: the local instance's CPUs)")
    ap.add_argument("--ray", action="store_true", help="run on Ray (a local instance unless --ray-address)")
    ap.add_argument("--ray-address", help="a running Ray cluster to use (implies --ray): auto, or HEAD:6379 (docs/campaign.md)")
    ap.add_argument("--timeout-s", type=float, default=300.0, help="s per run before its processes are killed")
    ap.add_argument("--isolation", choices=("auto", "netns", "url"),
                    help="passed to exemplar.run when it has that flag (else an error); default: exemplar.run's own")
    ap.add_argument("--run-arg", action="append", default=[], help="extra argument for every exemplar.run (repeat)")
    ap.add_argument("--only", help="comma-separated object indices: (re)run only these")
    ap.add_argument("--retry-errors", action="store_true", help="also rerun the runs whose verdict was error")
    ap.add_argument("--no-plots", dest="plots", action="store_false", help="no campaign plots")
    ap.add_argument("--min-planned", type=float, default=0.0, help="exit 1 below this fraction of objects planned")
    ap.add_argument("--min-success-of-planned", type=float, default=0.0,
                    help="exit 1 below this fraction of planned runs succeeding")
    g = ap.add_argument_group("the distribution (docs/campaign.md)")
    g.add_argument("--width-m", type=float, nargs=2, metavar=("MIN", "MAX"), default=R.width_m,
                   help=f"m, the profile's x extent, uniform (default {R.width_m[0]} {R.width_m[1]})")
    g.add_argument("--height-m", type=float, nargs=2, metavar=("MIN", "MAX"), default=R.height_m,
                   help=f"m, the profile's y extent, uniform (default {R.height_m[0]} {R.height_m[1]})")
    g.add_argument("--mass-kg", type=float, nargs=2, metavar=("MIN", "MAX"), default=R.mass_kg,
                   help=f"kg, uniform (default {R.mass_kg[0]} {R.mass_kg[1]})")
    g.add_argument("--depth-m", type=float, default=R.depth_m, help=f"m, every object's depth (default {R.depth_m})")
    g.add_argument("--box-fraction", type=float, default=R.box_fraction,
                   help="fraction of boxes; the rest are convex polygons with a flat bottom")
    g.add_argument("--mu-hand", type=float, nargs=2, metavar=("MIN", "MAX"), default=R.mu_hand,
                   help=f"hand friction, dimensionless, uniform (default {R.mu_hand[0]} {R.mu_hand[1]})")
    g.add_argument("--default-mu-fraction", type=float, default=R.default_mu_fraction,
                   help="fraction of objects without mu_hand (the demonstration's applies)")
    g.add_argument("--offset-along-m", type=float, default=R.offset_along_m,
                   help=f"m, placement error along the tumble, uniform in +- this (default {R.offset_along_m})")
    g.add_argument("--offset-across-m", type=float, default=R.offset_across_m,
                   help=f"m, placement error across it, uniform in +- this (default {R.offset_across_m})")
    g.add_argument("--yaw-deg", type=float, default=R.yaw_deg,
                   help=f"deg, placement yaw error, uniform in +- this (default {R.yaw_deg})")
    g.add_argument("--vision-rate-hz", type=float, default=R.vision_rate_hz, help=f"Hz, vision rate (default {R.vision_rate_hz})")
    g.add_argument("--vision-latency-s", type=float, default=R.vision_latency_s,
                   help=f"s, vision latency, uniform in [0, this] (default {R.vision_latency_s})")
    g.add_argument("--vision-position-noise-m", type=float, default=R.vision_position_noise_m,
                   help=f"m, vision position noise's standard deviation, uniform in [0, this] (default {R.vision_position_noise_m})")
    g.add_argument("--vision-angle-noise-deg", type=float, default=R.vision_angle_noise_deg,
                   help=f"deg, vision angle noise's standard deviation, uniform in [0, this] (default {R.vision_angle_noise_deg})")
    return ap


def ranges_of(args) -> distribution.Ranges:
    return distribution.Ranges(**{f: tuple(getattr(args, f)) if isinstance(getattr(args, f), (list, tuple))
                                  else getattr(args, f) for f in distribution.Ranges.__dataclass_fields__})


def default_mu_hand(demo: str):
    """The demonstration's mu_hand (objects without one get it); for a library, its first strategy's."""
    p = pathlib.Path(demo)
    try:
        if p.is_dir():
            p = p / "library.json" if (p / "library.json").exists() else min(p.glob("*.json"))
        doc = json.loads(p.read_text())
        if doc.get("format") == "exemplar-library" and doc.get("strategies"):
            doc = json.loads((p.parent / doc["strategies"][0]["demonstration"]).read_text())
        return doc.get("mu_hand")
    except (OSError, ValueError, KeyError, TypeError):
        return None


def run_has_isolation() -> bool:
    r = subprocess.run([sys.executable, "-m", "exemplar.run", "--help"], capture_output=True, text=True, timeout=60)
    return "--isolation" in r.stdout


def duration(s: float) -> str:
    s = max(0, int(round(s)))
    return f"{s // 3600} h {s // 60 % 60:02d} min" if s >= 3600 else f"{s // 60} min {s % 60:02d} s" if s >= 60 else f"{s} s"


def write_json(path: pathlib.Path, doc) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(doc, indent=1) + "\n")
    os.replace(tmp, path)


def error_record(spec, e: BaseException) -> dict:
    return {"format": runner.RUN_FORMAT, "version": 1, "id": spec["id"], "index": spec["index"], "seed": spec["seed"],
            "features": spec["features"], "exit": None, "wall_s": None, "cpu_s": None, "verdict": "error",
            "reason": f"{type(e).__name__}: {e}", "reason_class": "worker died", "failed_checks": [], "checks": {},
            "strategy": None, "spec": {k: spec[k] for k in ("target", "scenario")}}


def line(rec: dict, k: int, total: int, counts: dict, eta: str) -> str:
    f = rec["features"]
    what = (f"{f['kind']:7s} {f['width_m']:.2f} x {f['height_m']:.2f} m {f['mass_kg']:4.1f} kg "
            f"mu {'dflt' if f['mu_hand'] is None else format(f['mu_hand'], '.2f')} {f['pivot_com_deg']:4.1f} deg")
    v = rec["verdict"]
    detail = (f" ({', '.join(rec['failed_checks'])})" if v == "failed" else
              f" ({rec['reason_class']})" if v in ("refused", "error") else "")
    wall = f" {rec['wall_s']:.0f} s" if rec.get("wall_s") is not None else ""
    tally = " ".join(f"{counts[x]} {x}" for x in runner.VERDICTS)
    return f"[{k:{len(str(total))}d}/{total}] {rec['id']} {what}: {v}{detail}{wall} | {tally} | ETA {eta}"


def main(argv=None) -> int:
    ap = parser()
    args = ap.parse_args(argv)
    if args.objects < 1 or args.jobs < 1 or args.timeout_s <= 0:
        ap.error("need --objects >= 1, --jobs >= 1, --timeout-s > 0")
    ranges = ranges_of(args)
    try:
        ranges.check()
    except ValueError as e:
        ap.error(f"--{str(e).split(':')[0].replace('_', '-')}: {str(e).split(': ', 1)[1]}")
    only = None
    if args.only:
        try:
            only = {int(x) for x in args.only.split(",") if x.strip()}
        except ValueError:
            ap.error(f"--only: expected comma-separated indices, got {args.only!r}")
        if not only or not all(0 <= i < args.objects for i in only):
            ap.error(f"--only: indices must be in 0..{args.objects - 1}")
    if not pathlib.Path(args.demo).exists():
        print(f"exemplar.campaign: {args.demo}: no such file or folder", file=sys.stderr)
        return 2
    run_args = list(args.run_arg)
    if args.isolation:
        if not run_has_isolation():
            print("exemplar.campaign: --isolation: this exemplar.run has no --isolation flag", file=sys.stderr)
            return 2
        run_args += ["--isolation", args.isolation]

    out = pathlib.Path(args.out)
    (out / "runs").mkdir(parents=True, exist_ok=True)
    demo = str(pathlib.Path(args.demo).resolve())
    meta = {"format": CAMPAIGN_FORMAT, "version": 1, "seed": args.seed, "demo": demo, "ranges": ranges.to_dict(),
            "objects": args.objects, "default_mu_hand": default_mu_hand(demo)}
    cfile = out / "campaign.json"
    if cfile.exists():
        old = json.loads(cfile.read_text())
        for k in SAME:
            if old.get(k) != meta[k]:
                print(f"exemplar.campaign: {cfile}: its {k} differs from this command's ({old.get(k)!r} there): "
                      "use another --out, or the same settings to resume", file=sys.stderr)
                return 2
        meta["objects"] = max(args.objects, old.get("objects", 0))
    write_json(cfile, meta)

    specs, records, skipped = [], {}, 0
    for i in range(args.objects):
        spec = distribution.draw(ranges, args.seed, i)
        d = out / "runs" / spec["id"]
        spec["run"] = {"demo": demo, "dir": str(d.resolve()), "timeout_s": args.timeout_s, "args": run_args}
        done = d / "run.json"
        old = json.loads(done.read_text()) if done.exists() else None
        redo = only is not None and i in only or (args.retry_errors and old is not None and old["verdict"] == "error")
        if old is not None and not redo:
            records[i] = old
            skipped += 1
        elif only is None or i in only:
            specs.append(spec)

    backend = "ray" if args.ray or args.ray_address else "process pool"
    print(f"campaign: {args.objects} objects, seed {args.seed}, {demo}; {len(specs)} to run "
          f"({skipped} already done), {backend}" + ("" if args.ray_address else f", {args.jobs} jobs"), flush=True)
    session = {"backend": backend, "jobs": args.jobs, "ran": 0, "skipped": skipped, "wall_s": 0.0}
    t0 = time.monotonic()
    pool = None
    interrupted = False
    runner.interrupt_on_sigterm()
    try:
        if specs:
            if backend == "ray":
                pool = runner.RayPool(args.jobs, args.ray_address)
                session["ray_startup_s"] = round(pool.startup_s, 2)
                print(f"Ray started in {pool.startup_s:.1f} s", flush=True)
            else:
                pool = runner.ProcessPool(min(args.jobs, len(specs)))
            t_runs = time.monotonic()
            counts = {v: 0 for v in runner.VERDICTS}
            for r in records.values():
                counts[r["verdict"]] += 1
            for k, (spec, rec) in enumerate(pool.run(specs), 1):
                if isinstance(rec, BaseException):
                    rec = error_record(spec, rec)
                write_json(pathlib.Path(spec["run"]["dir"]) / "run.json", rec)
                records[spec["index"]] = rec
                counts[rec["verdict"]] += 1
                session["ran"] = k
                left = len(specs) - k
                eta = duration((time.monotonic() - t_runs) / k * left) if left else "done"
                print(line(rec, len(records), args.objects, counts, eta),
                      flush=True)
    except KeyboardInterrupt:
        interrupted = True
        print("interrupted: rerun the same command to resume", file=sys.stderr)
    finally:
        if pool is not None:
            pool.close()
    session["wall_s"] = round(time.monotonic() - t0, 2)
    meta["session"] = session
    recs = [r for i, r in sorted(records.items()) if i < args.objects]
    s = summary.summarise(recs, meta)
    write_json(out / "summary.json", s)
    txt = summary.text(s)
    (out / "summary.txt").write_text(txt)
    print(txt, end="")
    if args.plots and recs:
        from exemplar.plots import campaign as plots

        for p in plots.plot_all(recs, out, meta["default_mu_hand"], f"campaign seed {args.seed}, {len(recs)} objects"):
            print(f"wrote {p}")
    if interrupted:
        return 130
    ok = s["counts"]["error"] == 0 and len(recs) == args.objects
    ok &= (s["planned_fraction"] or 0) >= args.min_planned
    ok &= s["success_of_planned"] is None or s["success_of_planned"] >= args.min_success_of_planned
    if args.min_success_of_planned > 0 and s["success_of_planned"] is None:
        ok = False
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
