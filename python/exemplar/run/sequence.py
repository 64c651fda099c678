"""The closed loop's one sequence, whatever carries it (exemplar.run.link):

1. plan before anything starts (exit 2 and the planner's reason if no plan
   exists: the firmware is never started); with perception, only the
   simulator's first posture;
2. start the parts (the link's processes) and wait for the firmware's first
   joint state;
3. perceive: average the vision node's box samples, plan for the box as seen;
4. upload the plan, LOAD, SET_GAINS if asked, ARM; wait for the approach to
   the plan's first posture; START, again while the firmware refuses it
   because the approach is still going;
5. wait for DONE (or FAULT), let the box settle, stop every part;
6. judge from the simulator's truth (exemplar.run.judge).

Exit status: 0 only when the task succeeded; 1 when it ran and failed; 2 when
no plan exists or the input is bad; 3 when a part did not answer in time.
The planner and the judge are parameters so that the sequence can be tested
against a fake link without starting any process (tests/python/test_run_sequence.py).
"""
from __future__ import annotations

import math
import pathlib
import sys
import time
import types

from exemplar.formats.fw_codes import Refuse, State
from exemplar.run import judge as judging
from exemplar.run import planning
from exemplar.run.link import CONTACT_RAMP_S, Link, Refused, RunError, log
from exemplar.run.perceive import write_measured_scene

STATE_NAMES = {s.value: s.name for s in State}
START_TRIES = 50  # START refused for the approach this often: the approach did not end

PLANNER = types.SimpleNamespace(before_start=planning.plan_before_start, plan_for=planning.plan_for)


class FaultedBeforeStart(Exception):
    """The firmware faulted during the ARM approach, so START was refused: a run that failed (judged,
    exit 1), not a part that did not answer."""

    def __init__(self, status):
        super().__init__(f"fault bits 0x{status.fault_bits:x}")
        self.status = status


class SimClock:
    """Where the simulated clock holds (s), for a link with clock grants (Link.clocked): the
    sequence's moments are stated simulated times; without grants every call is a no-op."""

    def __init__(self, link: Link):
        self.link, self.t_s = link, 0.0

    def to(self, t_s: float, what: str) -> None:
        self.t_s = max(self.t_s, t_s)
        self.link.clock(self.t_s, what)

    def advance(self, dt_s: float, what: str) -> None:
        self.to(self.t_s + dt_s, what)


PERCEIVE_STEP_S = 0.1   # clock grants while the host waits for the vision samples
PERCEIVE_LIMIT_S = 5.0  # simulated s of vision before a run without enough samples gives up
START_RETRY_S = 0.01    # simulated s between START tries while the approach goes on


def start_when_approached(link: Link, timeout: float, clock: SimClock | None = None):
    """START, again every link.retry_pause s (with clock grants: every START_RETRY_S of simulated
    time) while the firmware refuses it with APPROACH (or its answer is lost), for at most `timeout`
    s and START_TRIES tries; RunError(3) otherwise; FaultedBeforeStart when the firmware faulted in
    the approach."""
    clock = clock or SimClock(link)
    deadline = time.monotonic() + timeout
    for tries in range(1, START_TRIES + 1):
        try:
            return link.command("start", timeout=link.start_timeout)
        except Refused as e:
            if e.reason == Refuse.WRONG_STATE and e.status.state == State.FAULT:
                raise FaultedBeforeStart(e.status)
            if e.reason != Refuse.APPROACH:
                raise RunError(3, str(e))
            last = e
        except TimeoutError as e:  # the answer was lost: ask again
            last = e
        if time.monotonic() > deadline:
            break
        if link.clocked:  # held: only simulated time ends the approach
            clock.advance(START_RETRY_S, "the simulator holding for START again")
        else:
            link.pump(link.retry_pause)
    raise RunError(3, f"START was not accepted within {timeout:g} s ({tries} tries; the approach did not end): {last}")


def run(args, link: Link, planner=PLANNER, judge=judging.judge) -> int:
    """The closed loop over `link`; its exit status (RunError and TimeoutError propagate)."""
    wall0 = link.wall0
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    link.check()
    plan_args = ["--preroll-s", f"{getattr(args, 'preroll_s', 0.0):g}"] + list(args.plan_arg or ())
    first_posture, planned = planner.before_start(args, out, plan_args)
    if planned:
        summary, plan_bytes, plan, duration = planned
    link.mark("planned_first_posture")
    try:
        link.start(first_posture)
        clock = SimClock(link)
        if args.perceive:
            what = f"{args.perceive_samples} {link.box_wait_what}"
            if link.clocked:
                while len(link.box_samples) < args.perceive_samples:
                    if clock.t_s >= PERCEIVE_LIMIT_S:
                        raise RunError(3, f"{what}: {len(link.box_samples)} in {clock.t_s:g} s of simulated time")
                    clock.advance(PERCEIVE_STEP_S, what)
            else:
                link.wait(lambda: len(link.box_samples) >= args.perceive_samples, what, timeout=args.timeout_s)
            link.mark("box_seen")
            offsets = write_measured_scene(args.scene, link.box_samples, out / "scene-measured.json")
            log(f"box seen{link.box_seen_where} {offsets['along'] * 100:+.1f} cm along, "
                f"{offsets['across'] * 100:+.1f} cm across, yaw {math.degrees(offsets['yaw']):+.1f} deg from where "
                f"the scene expects it ({offsets['samples']} {link.box_samples_noun}): planning for it")
            # from where the simulator holds the robot: the plan's lead-in brings the joints to the
            # plan's first posture for the box as seen, clear of it, and the ARM approach has nothing
            # left to do
            summary, plan_bytes, plan, duration = planner.plan_for(
                args, out, plan_args + ["--scene", str(out / "scene-measured.json"), "--start-posture", str(first_posture)])
        link.mark("planned")
        log(f"uploading the plan ({len(plan_bytes)} bytes) over {link.name}")
        link.upload(plan_bytes)
        link.mark("uploaded")
        link.command("load", timeout=args.timeout_s)
        if args.box_kp >= 0 or args.box_kd >= 0 or args.joint_gain_scale >= 0:
            link.command("set_gains", timeout=args.timeout_s, box_kp=args.box_kp, box_kd=args.box_kd,
                         joint_gain_scale=args.joint_gain_scale)
            log(f"gains: box kp {args.box_kp}, kd {args.box_kd}, joint gain scale {args.joint_gain_scale} (< 0: the plan's)")
        armed = link.command("arm", timeout=args.timeout_s)
        log("armed: approaching the plan's first posture")
        link.mark("armed")
        if link.clocked:  # ARM took effect at the hold; the approach and the guarded close follow
            clock.advance(args.approach_s + CONTACT_RAMP_S + START_RETRY_S, "the simulator holding at the approach's end")
        else:
            link.wait_approach(armed)
        try:
            start_when_approached(link, args.timeout_s, clock)
            log(f"running the {duration:.2f} s plan" + (f" from {clock.t_s:.3f} s simulated" if link.clocked else ""))
            link.mark("started")
            t_start_status = link.status.utime
            if link.clocked:
                clock.advance(duration + START_RETRY_S, "the simulator holding at the plan's end")
            link.wait_status(lambda s: s.state in (State.DONE, State.FAULT), "the firmware reaching DONE (or FAULT)",
                             timeout=args.timeout_s + duration * 20)
        except FaultedBeforeStart as e:
            log("the firmware faulted in the ARM approach: START refused, judging the run as it stands")
            t_start_status = e.status.utime
        if link.status.state == State.FAULT:
            log(f"firmware FAULT: bits 0x{link.status.fault_bits:x}{link.fault_detail(link.status)}")
        link.mark("done")
        # Let the box settle: watch simulated time through the status utime.
        t_done = link.status.utime
        clock.to(t_done * 1e-6 + args.settle_s + 0.2, "the simulator holding after the box settled")
        link.wait_status(lambda s: s.utime - t_done >= (args.settle_s + 0.2) * 1e6,
                         f"{args.settle_s + 0.2} s of simulated time after the plan ended", timeout=args.timeout_s + 60)
        final_state = STATE_NAMES.get(link.status.state, "?")
        t_settled_status = link.status.utime
        link.mark("settled")
    finally:
        link.stop()

    truth_msgs, statuses, timing = link.records()
    # The run ends where it settled. Stopping the parts comes after: in real time the
    # firmware's own timer goes on for a few cycles once the simulator has exited, and
    # faults joint_stale (3 of 3 real-time runs here, each after DONE); that is the
    # shutdown, not the run, so it is not judged.
    if t_settled_status is not None:
        statuses = [s for s in statuses if s.utime <= t_settled_status]
    periods = link.cycle_periods(statuses) if args.realtime else None
    rc = judge(args, out, summary, plan, duration, truth_msgs, statuses, t_start_status * 1e-6, final_state, wall0,
               timing, cycle_periods=periods)
    link.report(out, {"duration": duration, "statuses": statuses, "rc": rc})
    record_reproducibility(out, link)
    return rc


def record_reproducibility(out: pathlib.Path, link: Link) -> None:
    """result.json's "reproducibility": whether the host acted at stated simulated times (clock
    grants) and where, and the SHA-256 of the simulator's truth log: two lockstep runs of one
    command line give the same (python -m exemplar.run.replay checks it)."""
    import hashlib
    import json

    path = out / "result.json"
    if not path.exists():
        return
    result = json.loads(path.read_text())
    truth = getattr(link, "truth_path", None)
    result["reproducibility"] = {
        "clocked": bool(link.clocked),
        "clock_grants_ms": [g // 1000 for g in getattr(link, "grants", [])],
        "truth_log": truth.name if truth is not None and truth.exists() else None,
        "truth_sha256": hashlib.sha256(truth.read_bytes()).hexdigest() if truth is not None and truth.exists() else None,
    }
    path.write_text(json.dumps(result, indent=2))


def exit_status(args, link: Link, **kw) -> int:
    """run(), with its failures as the exit status and one line on stderr (python -m exemplar.run)."""
    try:
        return run(args, link, **kw)
    except RunError as e:
        print(f"exemplar run: {e}", file=sys.stderr)
        return e.code
    except TimeoutError as e:
        print(f"exemplar run: timed out: {e}", file=sys.stderr)
        return 3
