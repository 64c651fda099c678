"""python -m exemplar.run.replay RUN: run a finished closed loop again from its recorded inputs and
check that it reproduces.

A lockstep run (the default of exemplar.run) is a function of its inputs: the command line
(RUN/inputs.json), the plan tables it executed (RUN/first-posture.bin, RUN/plan.bin and RUN/plan/)
and the simulated times at which the host acted (the clock grants, result.json "reproducibility").
The replay takes the recorded plans instead of planning again (so a changed planner does not hide
or cause a difference), starts the firmware and the simulator afresh, and compares:

- the simulator's truth log, byte for byte (RUN/truth.lcm, over CAN RUN/run.lcm: result.json
  "reproducibility" names it; every physics step, in simulated time);
- the clock grants (where the host acted);
- the verdict and every check's value.

A CAN run (--transport can) replays where it ran: inside tests/vcan/run.sh, with the same
EXEMPLAR_CAN_IF buses. Exit 0 when all are identical, 1 when any differs (each difference is
printed), 2 when RUN cannot be replayed: a real-time run (its physics follows the wall clock, so it
reproduces only statistically), a run without clock grants (the host acted at wall-clock moments),
or a run whose link cannot start here (a CAN run outside its buses).
"""
from __future__ import annotations

import argparse
import json
import pathlib
import shutil
import sys

from exemplar.formats.plan_table import read_plan
from exemplar.run import planning
from exemplar.run.link import RunError


class RecordedPlanner:
    """The planner of exemplar.run.sequence, answering with a finished run's plan files."""

    def __init__(self, run: pathlib.Path):
        self.run = run

    def _copy(self, name: str, out: pathlib.Path) -> pathlib.Path:
        src, dst = self.run / name, out / name
        if not src.exists():
            raise FileNotFoundError(f"{src}: the recorded run has no {name} to replay")
        if src.is_dir():
            shutil.copytree(src, dst, dirs_exist_ok=True)
        else:
            shutil.copyfile(src, dst)
        return dst

    def before_start(self, args, out: pathlib.Path, plan_args):
        planning.resolve_target_friction(args, out)
        if args.perceive:
            return self._copy("first-posture.bin", out), None
        return out / "plan.bin", self.plan_for(args, out, plan_args)

    def plan_for(self, args, out: pathlib.Path, plan_args):
        plan_bytes = self._copy("plan.bin", out).read_bytes()
        self._copy("plan", out)
        summary = json.loads((out / "plan" / "summary.json").read_text())
        plan = read_plan(plan_bytes)
        duration = plan.sample_count * plan.period_us * 1e-6 - plan.period_us * 1e-6
        return summary, plan_bytes, plan, duration


def differences(a: dict, b: dict, truth_a: bytes, truth_b: bytes) -> list[str]:
    """What differs between two runs' result.json and truth logs ([] when they reproduce)."""
    out = []
    if truth_a != truth_b:
        n = min(len(truth_a), len(truth_b))
        first = next((i for i in range(n) if truth_a[i] != truth_b[i]), n)
        out.append(f"truth log: {len(truth_a)} vs {len(truth_b)} bytes, first difference at byte {first}")
    ra, rb = a.get("reproducibility", {}), b.get("reproducibility", {})
    if ra.get("clock_grants_ms") != rb.get("clock_grants_ms"):
        out.append(f"clock grants (ms): {ra.get('clock_grants_ms')} vs {rb.get('clock_grants_ms')}")
    if a.get("success") != b.get("success"):
        out.append(f"verdict: {a.get('success')} vs {b.get('success')}")
    for name, ca in a.get("checks", {}).items():
        cb = b.get("checks", {}).get(name)
        if cb is None or ca.get("value") != cb.get("value") or ca.get("ok") != cb.get("ok"):
            out.append(f"check {name}: {ca.get('value')} vs {cb.get('value') if cb else 'missing'}")
    return out


def parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="python -m exemplar.run.replay", allow_abbrev=False,
                                 description=__doc__.split("\n\n")[0])
    ap.add_argument("run", type=pathlib.Path, help="a finished run's output folder (python -m exemplar.run --out)")
    ap.add_argument("--out", type=pathlib.Path, help="where the replay's outputs go (default: RUN/replay)")
    return ap


def main(argv=None) -> int:
    from exemplar.run import cli, sequence

    a = parser().parse_args(argv)
    run = a.run
    try:
        recorded = json.loads((run / "inputs.json").read_text())
        result = json.loads((run / "result.json").read_text())
        truth_name = result.get("reproducibility", {}).get("truth_log") or "truth.lcm"
        truth = (run / truth_name).read_bytes()
    except (OSError, ValueError) as e:
        print(f"exemplar replay: {run} is not a finished run that can be replayed: {e}", file=sys.stderr)
        return 2
    out = a.out or run / "replay"
    args = cli.parser().parse_args(list(recorded["argv"]) + ["--out", str(out), "--no-plots"])
    if args.realtime:
        print(f"exemplar replay: {run} ran in real time: its physics followed the wall clock, so it does not "
              f"reproduce step for step (lockstep runs do)", file=sys.stderr)
        return 2
    if result.get("reproducibility", {}).get("clocked") is False:
        print(f"exemplar replay: {run} ran without clock grants: the host acted at wall-clock moments, so it does "
              f"not reproduce step for step", file=sys.stderr)
        return 2
    link = cli.make_link(args, out)
    try:
        link.check()
    except RunError as e:
        print(f"exemplar replay: {run} cannot be replayed here: {e}", file=sys.stderr)
        return 2
    rc = sequence.exit_status(args, link, planner=RecordedPlanner(run))
    try:
        again = json.loads((out / "result.json").read_text())
        truth_again = (out / truth_name).read_bytes()
    except (OSError, ValueError) as e:
        print(f"exemplar replay: the replay in {out} did not finish (exit {rc}): {e}", file=sys.stderr)
        return 1
    diff = differences(result, again, truth, truth_again)
    for d in diff:
        print(f"DIFFERS {d}")
    if not diff:
        print(f"REPRODUCED: truth log identical ({len(truth)} bytes, sha256 "
              f"{result.get('reproducibility', {}).get('truth_sha256', '?')[:16]}), same clock grants, "
              f"same verdict and check values; replay in {out}")
    return 0 if not diff else 1


if __name__ == "__main__":
    raise SystemExit(main())
