"""make bench: the closed loop's speed and timing (issues 6 and 7).

    python -m exemplar.run.bench [--runs N]            over LCM (1. and 2. below)
    python -m exemplar.run.bench --can [--target T]    over CAN, inside tests/vcan/run.sh (3.)

1. Lockstep: wall time per simulated second of firmware + simulator over LCM
   (from the simulator's own count: steps and wall seconds over its whole run,
   which includes the vision wait, the approach and the settling), over
   --runs runs of the shipped demonstration onto box-30x52; the goal is 10
   simulated seconds in under 2 s of wall time (5000 steps/s). The same rate
   as a ratio of the simulator's own in-process lockstep rate (exemplar-bench-sim
   --lockstep-only: the same loop against a peer in the same thread over memq://),
   measured just before each closed-loop run, under the same load (goal >= 0.8,
   issue 12). And campaign throughput: closed-loop trials per minute per core,
   60 / (CPU s of one trial: user + sys of `python -m exemplar.run DEMO TARGET
   --no-plots` and every process under it; goal >= 30), as it is and with
   `--record truth` (no lcm-logger: what a campaign's runs should pass).
2. Real time: one run with the firmware on its 1 kHz timer (SCHED_FIFO when
   allowed) and the simulator in real time: the firmware's deadline misses and
   period error, and whether the task succeeded.
3. CAN: one closed loop over CAN inside tests/vcan/run.sh (five buses), its lockstep
   rate and wall time per simulated second, overall and while the plan runs.
Each run is a full `python -m exemplar.run --no-plots`; numbers are from this run
(the simulator's own count from its sim_timing_t, in result.json's timing["sim"]).
"""
from __future__ import annotations

import argparse
import json
import pathlib
import os
import subprocess
import sys
import tempfile
import time

from exemplar.paths import ROOT



def one_run(out: pathlib.Path, *extra) -> dict:
    """One closed loop; its result.json, with "cpu_s": user + sys of the whole process tree."""
    import resource

    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run([sys.executable, "-m", "exemplar.run", str(ROOT / "data/demonstration.json"),
                        str(ROOT / "data/targets/box-30x52.json"), "--out", str(out), "--no-plots", *extra],
                       capture_output=True, text=True, timeout=300)
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    result = json.loads((out / "result.json").read_text()) if (out / "result.json").exists() else {}
    result["cpu_s"] = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    return result


def in_process_rate(steps: int = 3000) -> float:
    """exemplar-bench-sim --lockstep-only: the simulator's own lockstep rate, steps per wall s."""
    from exemplar.paths import BIN

    r = subprocess.run([str(BIN / "exemplar-bench-sim"), "--lockstep-only", "--steps", str(steps)],
                       capture_output=True, text=True, timeout=120)
    words = r.stdout.split()
    return float(words[words.index("steps_per_wall_s") + 1]) if "steps_per_wall_s" in words else float("nan")


def median(xs) -> float:
    xs = sorted(xs)
    return xs[len(xs) // 2] if len(xs) % 2 else 0.5 * (xs[len(xs) // 2 - 1] + xs[len(xs) // 2])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m exemplar.run.bench", allow_abbrev=False, description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=3, help="lockstep runs over LCM")
    ap.add_argument("--no-realtime", dest="realtime", action="store_false", help="leave out the real-time run (2.)")
    ap.add_argument("--can", action="store_true", help="the closed loop over CAN instead (tests/vcan/run.sh)")
    ap.add_argument("--target", default=str(ROOT / "data" / "targets" / "box-example.json"), help="--can: the target")
    args = ap.parse_args(argv)
    if args.can:
        return bench_can(args.target)
    with tempfile.TemporaryDirectory() as tmp:
        rates, inproc, cpus = [], [], []
        for i in range(args.runs):
            inproc.append(in_process_rate())
            result = one_run(pathlib.Path(tmp) / f"lockstep-{i}")
            cpus.append(result["cpu_s"])
            sim = result.get("timing", {}).get("sim")
            if not sim:
                print(f"closed loop (lockstep): run {i} did not report its steps; {result.get('success')}")
                continue
            steps, sim_s, wall_s = sim["steps"], sim["simulated_s"], sim["wall_s"]
            rates.append(steps / wall_s)
            print(f"closed loop (lockstep) run {i}: {steps} steps = {sim_s:.2f} s simulated in {wall_s:.2f} s wall: "
                  f"{wall_s / sim_s:.3f} s wall per simulated s ({steps / wall_s:.0f} steps/s); "
                  f"simulator alone in-process {inproc[-1]:.0f} steps/s: ratio {steps / wall_s / inproc[-1]:.2f}; "
                  f"CPU {result['cpu_s']:.2f} s; task {'succeeded' if result.get('success') else 'FAILED'}")
        if rates:
            best, worst = max(rates), min(rates)
            print(f"closed loop (lockstep): 10 simulated s take {10000 / best:.2f} s wall at best, {10000 / worst:.2f} s "
                  f"at worst over {len(rates)} runs (goal < 2 s: {'met' if 10000 / best < 2 else 'NOT met'})")
            ratio = median(rates) / median(inproc)
            print(f"closed loop (lockstep): {median(rates):.0f} steps/s = {ratio:.2f} of the simulator's own in-process "
                  f"lockstep rate ({median(inproc):.0f} steps/s), medians over {len(rates)} runs "
                  f"(goal >= 0.8: {'met' if ratio >= 0.8 else 'NOT met'})")
        lean, lean_ratios = [], []
        for i in range(args.runs):
            alone = in_process_rate()
            r = one_run(pathlib.Path(tmp) / f"truth-only-{i}", "--record", "truth")
            sim = r.get("timing", {}).get("sim")
            if r.get("success") and sim:
                lean.append(r["cpu_s"])
                lean_ratios.append(sim["steps"] / sim["wall_s"] / alone)
        if lean_ratios:
            print(f"closed loop (lockstep, --record truth: no lcm-logger): {median(lean_ratios):.2f} of the simulator's own "
                  f"in-process lockstep rate, median over {len(lean_ratios)} runs")
        for what, xs in (("--no-plots", cpus), ("--no-plots --record truth", lean)):
            if xs:
                cpu = median(xs)
                print(f"campaign throughput ({what}): {cpu:.2f} CPU s per closed-loop trial (user + sys of the process "
                      f"tree, median of {len(xs)}) = {60 / cpu:.1f} trials per minute per core (goal >= 30: "
                      f"{'met' if 60 / cpu >= 30 else 'NOT met'})")
        if not args.realtime:
            return 0
        # the default stale limit (3 cycles), as tests/python/test_closed_loop.py
        result = one_run(pathlib.Path(tmp) / "realtime", "--realtime")
        t = result.get("timing", {})
        print(f"closed loop (real time): {t.get('cycles', 0)} firmware cycles at 1 kHz, {t.get('overruns', 0)} deadline "
              f"misses, period error per 100 ms: median of maxima {t.get('period_max_error_us_median', float('nan')):.0f} us, "
              f"worst {t.get('period_max_error_us_max', float('nan')):.0f} us; task "
              f"{'succeeded' if result.get('success') else 'FAILED'}")
    return 0


def bench_can(target) -> int:
    """One closed loop over CAN inside tests/vcan/run.sh (five buses), its lockstep
    rate and wall time per simulated second, overall and while the plan runs."""
    cpu = os.environ.get("EXEMPLAR_VCAN_CPU", "Nehalem")
    with tempfile.TemporaryDirectory(prefix="run-can-bench-") as d:
        t0 = time.monotonic()
        r = subprocess.run([str(ROOT / "tests" / "vcan" / "run.sh"), "--buses", "5", "--rw", d, "--timeout-s", "600", "--",
                            sys.executable, "-m", "exemplar.run", str(ROOT / "data" / "demonstration.json"), target,
                            "--transport", "can", "--no-plots", "--lockstep-timeout-s", "10", "--out", f"{d}/run"],
                           capture_output=True, text=True, timeout=700,
                           env={**os.environ, "EXEMPLAR_VCAN_CPU": cpu, "EXEMPLAR_VCAN_TIMES": "1"})
        wall = time.monotonic() - t0
        p = pathlib.Path(d) / "run" / "result.json"
        res = json.loads(p.read_text()) if p.exists() else None
    if res is None or "can" not in res:
        print(f"closed loop over CAN: NOT MEASURED (tests/vcan/run.sh exit {r.returncode}):\n{r.stdout[-2000:]}{r.stderr[-2000:]}")
        return 1
    c, ph = res["can"], res["can"]["phases_wall_s"]
    import re
    m = re.search(r"vcan: way (\w+)", r.stderr)  # run.sh's EXEMPLAR_VCAN_TIMES line
    w = m.group(1) if m else "?"
    where = {"tcg": f"QEMU/TCG VM, -cpu {cpu}", "kvm": "QEMU/KVM VM", "uml": "user-mode Linux",
             "netns": "network namespace"}.get(w, w)
    plan_s = ph["done"] - ph["started"]
    print(f"Closed loop over CAN ({where}; {pathlib.Path(target).stem}, {'SUCCESS' if res['success'] else 'FAILED'}): "
          f"{c['lockstep_steps']} lockstep steps at {c['steps_per_s']:.0f} steps/s = {c['wall_s_per_sim_s']:.1f} s of "
          f"wall time per simulated s; while the plan runs (contacts) {plan_s / c['plan_duration_s']:.1f} s per simulated s; "
          f"whole run {wall:.0f} s; CPU s {c['cpu_s']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
