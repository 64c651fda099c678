"""python -m exemplar.run: one demonstration (or a strategy library), one target, one scenario, the whole loop.

    python -m exemplar.run DEMO TARGET.json [--scenario S.json] [--out DIR] [--realtime] [--transport can]

DEMO is a demonstration JSON or a strategy library (a library.json or its
folder, docs/strategy-library.md): the planner plans with every strategy and
runs the one with the largest region margin.

The sequence (exemplar.run.sequence) plans, starts the firmware and the
simulator, perceives the box, uploads the plan, ARMs, STARTs, waits for DONE
and judges the run from the simulator's truth; over LCM (default: the parts isolated
from other runs, --isolation: a private network namespace where available,
else an LCM URL and port of the run's own; lcm-logger; the
firmware in lockstep, or on its own 1 kHz timer with --realtime) or over
SocketCAN (--transport can: five CAN FD buses, inside tests/vcan/run.sh; lockstep
with clock grants, or with --realtime the firmware's timer and the simulator's wall
clock, the firmware's cycle periods then measured from the candump log: use
run.sh --realtime, docs/realtime.md "Real time over CAN").

Exit status: 0 only when the task succeeded; 1 when it ran and failed; 2 when
no plan exists or the input is bad; 3 when a part did not answer in time.
"""
from __future__ import annotations

import argparse
import json
import os
import sys

from exemplar.paths import ROOT


def parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="python -m exemplar.run", allow_abbrev=False, description=__doc__.split("\n\n")[0])
    ap.add_argument("demo", help="demonstration JSON (docs/demonstration-format.md), or a strategy library: "
                                 "library.json or its folder (docs/strategy-library.md)")
    ap.add_argument("target", help="target object JSON")
    ap.add_argument("--scenario", help="simulator scenario JSON (sim/README.md)")
    ap.add_argument("--out", default=str(ROOT / "out" / "run"), help="output folder")
    ap.add_argument("--realtime", action="store_true",
                    help="firmware on its 1 kHz timer, simulator in real time (LCM or CAN; result.json timing: deadline "
                         "misses and period error, over CAN also p50/p99/max measured on the bus)")
    ap.add_argument("--rt-cpu", default="auto", metavar="{auto,none,N}",
                    help="--realtime: the one CPU the firmware and the simulator share (auto: the highest this "
                         "process may use, when it may use two or more; none: leave placement to the kernel; "
                         "docs/realtime.md says why)")
    ap.add_argument("--settle-s", type=float, default=1.0, help="s to wait after the plan before judging (>= 1)")
    ap.add_argument("--beta", type=float, default=0.5, help="the plan's quality parameter, dimensionless (force bound 1/beta)")
    ap.add_argument("--timeout-s", type=float, default=30.0, help="s to wait for each part before giving up")
    ap.add_argument("--box-kp", type=float, default=-1.0, help="box servo kp override, N m/rad (< 0: the plan's)")
    ap.add_argument("--box-kd", type=float, default=-1.0, help="box servo kd override, N m s/rad (< 0: the plan's)")
    ap.add_argument("--joint-gain-scale", type=float, default=-1.0, help="multiplies the plan's joint gains, dimensionless (< 0: 1)")
    ap.add_argument("--scene", default=str(ROOT / "data" / "scene.json"), help="the scene the box is expected in")
    ap.add_argument("--no-perceive", dest="perceive", action="store_false",
                    help="plan for the box where the scene expects it, not where the vision node sees it")
    ap.add_argument("--perceive-samples", type=int, default=20, help="how many box_state_t samples are averaged, a count (they come at 60 Hz)")
    ap.add_argument("--transport", choices=("lcm", "can"), default="lcm",
                    help="the firmware's link to the drives, vision and host: LCM, or SocketCAN (vcan0..4; "
                         "run it inside tests/vcan/run.sh where the kernel has no CAN)")
    ap.add_argument("--isolation", choices=("auto", "netns", "url"), default="auto",
                    help="how this run's LCM traffic is kept from other runs': netns, a private network "
                         "namespace (needs root); url, an LCM URL and multicast port of its own, ttl=0 (any user); "
                         "auto, netns where available, else url (docs/isolation.md). --transport can: url (the "
                         "simulator's clock channel; the CAN buses are in this namespace)")
    ap.add_argument("--record", choices=("all", "truth"), default="all",
                    help="LCM only: all, lcm-logger records every channel into OUT/run.lcm (replay with lcm-logplayer); "
                         "truth, the simulator writes only its sim_truth_t there and this process keeps the firmware's "
                         "statuses: no logger reading every packet (for batches of trials; about 0.7 CPU s less a trial)")
    ap.add_argument("--approach-s", type=float, default=2.0,
                    help="s the firmware's ARM approach takes from the simulator's first posture to the plan's "
                         "(exemplar-fw --approach-s). The plan for the box as seen starts in the first posture "
                         "(its lead-in, exemplar-plan --start-posture), so the approach only holds it; 2, not the "
                         "firmware's 1, from before the lead-in, when a 1 s joint-space sweep met boxes at up to "
                         "225 N. With the lead-in, 0.5 s gave 142 successes of 200 objects (seed 20261218), 2 s 141")
    ap.add_argument("--preroll-s", type=float, default=0.8,
                    help="s of the box at rest at the start of the plan, in which every hand lands on it from 6 cm "
                         "off (exemplar-plan --preroll-s): the ARM approach then ends clear of the box instead of "
                         "on it. 0: the plan starts with the demonstrated motion, the starting hands on the box")
    ap.add_argument("--lockstep-timeout-s", type=float, default=2.0,
                    help="s either side waits for the other in lockstep before stepping on its own (and faulting)")
    ap.add_argument("--no-plots", dest="plots", action="store_false",
                    help="no plots (the plan report's, planned vs measured, the filmstrip): for batches of trials")
    ap.add_argument("--sim-arg", action="append", help="extra argument passed to exemplar-sim (e.g. fault injection)")
    ap.add_argument("--fw-arg", action="append", help="extra argument passed to exemplar-fw")
    ap.add_argument("--plan-arg", action="append", help="extra argument passed to exemplar-plan plan")
    return ap


def make_link(args, out):
    """The bridge for --transport: LcmLink or CanLink."""
    if args.transport == "can":
        from exemplar.run.can_link import CanLink

        return CanLink(args, out)
    from exemplar.run.lcm_link import LcmLink

    return LcmLink(args, out)


def main(argv=None) -> int:
    import pathlib

    from exemplar.run import sequence

    argv = list(sys.argv[1:] if argv is None else argv)
    args = parser().parse_args(argv)
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    # What python -m exemplar.run.replay needs to run this again (with the plans it records).
    (out / "inputs.json").write_text(json.dumps({"argv": argv, "cwd": os.getcwd()}, indent=2))
    return sequence.exit_status(args, make_link(args, out))


if __name__ == "__main__":
    raise SystemExit(main())
