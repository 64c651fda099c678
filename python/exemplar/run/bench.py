"""make bench: the closed loop's speed and timing (issue 6).

1. Lockstep: wall time per simulated second of firmware + simulator over LCM
   (from the simulator's own count: steps and wall seconds over its whole run,
   which includes the vision wait, the approach and the settling), over
   --runs runs of the shipped demonstration onto box-30x52; the goal is 10
   simulated seconds in under 2 s of wall time (5000 steps/s).
2. Real time: one run with the firmware on its 1 kHz timer (SCHED_FIFO when
   allowed) and the simulator in real time: the firmware's deadline misses and
   period error, and whether the task succeeded.
Each run is a full `python -m exemplar.run --no-plots`; numbers are from this run.
"""
from __future__ import annotations

import argparse
import json
import pathlib
import re
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[2]
DONE = re.compile(r"done: (\d+) steps \(([\d.]+) s simulated.*?in ([\d.]+) s wall")


def one_run(out: pathlib.Path, *extra) -> tuple[dict, str]:
    r = subprocess.run([sys.executable, "-m", "exemplar.run", str(ROOT / "data/demonstration.json"),
                        str(ROOT / "data/targets/box-30x52.json"), "--out", str(out), "--no-plots", *extra],
                       capture_output=True, text=True, timeout=300)
    result = json.loads((out / "result.json").read_text()) if (out / "result.json").exists() else {}
    return result, (out / "sim.log").read_text() if (out / "sim.log").exists() else ""


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m exemplar.bench_closed_loop", description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=3)
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        rates = []
        for i in range(args.runs):
            result, simlog = one_run(pathlib.Path(tmp) / f"lockstep-{i}")
            m = DONE.search(simlog)
            if not m:
                print(f"closed loop (lockstep): run {i} did not report its steps; {result.get('success')}")
                continue
            steps, sim_s, wall_s = int(m[1]), float(m[2]), float(m[3])
            rates.append(steps / wall_s)
            print(f"closed loop (lockstep) run {i}: {steps} steps = {sim_s:.2f} s simulated in {wall_s:.2f} s wall: "
                  f"{wall_s / sim_s:.3f} s wall per simulated s ({steps / wall_s:.0f} steps/s); "
                  f"task {'succeeded' if result.get('success') else 'FAILED'}")
        if rates:
            best, worst = max(rates), min(rates)
            print(f"closed loop (lockstep): 10 simulated s take {10000 / best:.2f} s wall at best, {10000 / worst:.2f} s "
                  f"at worst over {len(rates)} runs (goal < 2 s: {'met' if 10000 / best < 2 else 'NOT met'})")
        # 10 stale cycles allowed, as in tests/python/test_closed_loop.py (host stalls of 2-5 ms)
        result, _ = one_run(pathlib.Path(tmp) / "realtime", "--realtime", "--fw-arg=--joint-stale-cycles", "--fw-arg=10")
        t = result.get("timing", {})
        print(f"closed loop (real time): {t.get('cycles', 0)} firmware cycles at 1 kHz, {t.get('overruns', 0)} deadline "
              f"misses, period error per 100 ms: median of maxima {t.get('period_max_error_us_median', float('nan')):.0f} us, "
              f"worst {t.get('period_max_error_us_max', float('nan')):.0f} us; task "
              f"{'succeeded' if result.get('success') else 'FAILED'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
