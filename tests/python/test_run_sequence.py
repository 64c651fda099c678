"""The closed loop's one sequence (exemplar.run.sequence) against a fake link:
no process starts, no planner runs. The fake firmware keeps simulated time in
10 ms ticks while the sequence waits, answers commands like exemplar-fw
(LOAD needs an upload, START is refused with APPROACH until the approach
ends) and ends its plan in DONE or FAULT, or stops answering.

Checked: the order of what the sequence does (plan, start, upload, LOAD,
SET_GAINS, ARM, START again while refused during the approach, DONE, settle,
stop, judge), perception planning for the box as seen, and the exit statuses
with their messages: 0 DONE and judged a success, 1 FAULT (judged a failure)
or a refused ARM, 2 no plan or a refused upload, 3 a part that never answers
(the message names what was awaited)."""
from __future__ import annotations

import pathlib
import types

import pytest

from exemplar.formats.fw_codes import Fault, Refuse, State
from exemplar.run import sequence
from exemplar.run.cli import parser
from exemplar.run.link import Link, NoAnswer, Refused, RunError

ROOT = pathlib.Path(__file__).resolve().parents[2]
TICK_US = 10_000
PLAN_S = 0.5


class FakeLink(Link):
    """A scripted firmware and simulator; `events` lists what the sequence did, in order."""

    name = "FAKE"
    box_wait_what = "valid box states from the fake vision node"
    retry_pause = 0.0
    start_timeout = 0.1

    def __init__(self, args, out, *, arm_refused=False, approach_ticks=30, outcome="DONE", hang=None,
                 upload_refused=False, box_samples=()):
        super().__init__(args, out)
        self.events: list = []
        self.arm_refused, self.approach_ticks, self.outcome, self.hang = arm_refused, approach_ticks, outcome, hang
        self.upload_refused = upload_refused
        self.fake_samples = list(box_samples)
        self.fw = types.SimpleNamespace(state=State.IDLE, fault_bits=0, last_refusal=0, last_command_sequence=0,
                                        cycles=0, utime=0, plan_time=0.0, approach_left=0, uploaded=None)
        self.statuses: list = []
        self.start_refusals = 0

    # -- the fake firmware ----------------------------------------------------------
    def _publish(self):
        f = self.fw
        self.statuses.append(types.SimpleNamespace(state=f.state, fault_bits=f.fault_bits, last_refusal=f.last_refusal,
                                                   last_command_sequence=f.last_command_sequence, cycles=f.cycles,
                                                   utime=f.utime, plan_time=f.plan_time))

    def _tick(self):
        f = self.fw
        if self.hang == f.state:
            return  # this part stopped answering: no more statuses
        f.utime += TICK_US
        f.cycles += TICK_US // 1000
        if f.state == State.ARMED and f.approach_left > 0:
            f.approach_left -= 1
        if f.state == State.RUNNING:
            f.plan_time += TICK_US * 1e-6
            if f.plan_time >= PLAN_S:
                f.state = State.DONE if self.outcome == "DONE" else State.FAULT
                f.fault_bits = 0 if self.outcome == "DONE" else int(Fault.TORQUE_LIMIT)
        if len(self.box_samples) < len(self.fake_samples):
            self.box_samples.append(self.fake_samples[len(self.box_samples)])
        self._publish()

    # -- Link -----------------------------------------------------------------------
    def start(self, first_posture):
        self.events.append(("start", pathlib.Path(first_posture).name))
        if self.hang == "start":
            raise NoAnswer("waited 5 s for the first joint state reaching the firmware")
        self._publish()

    def stop(self):
        self.events.append(("stop",))

    @property
    def status(self):
        return self.statuses[-1] if self.statuses else None

    def pump(self, seconds):
        self._tick()

    def wait(self, pred, what, timeout=None):
        timeout = self.args.timeout_s if timeout is None else timeout
        for _ in range(int(timeout * 1e6 / TICK_US) + 1):
            v = pred()
            if v:
                return v
            self._tick()
        raise NoAnswer(f"waited {timeout:g} s for {what}; last status {self.status}")

    def wait_status(self, pred, what, timeout=None):
        n = [len(self.statuses)]

        def seen():
            new, n[0] = self.statuses[n[0]:], len(self.statuses)
            return any(pred(s) for s in new)

        self.wait(seen, what, timeout)
        return self.status

    def command(self, name, timeout=None, **gains):
        f = self.fw
        self.events.append(("command", name, gains) if gains else ("command", name))
        f.last_command_sequence += 1
        f.last_refusal = 0
        if name == "load":
            if f.uploaded is None:
                f.last_refusal = Refuse.NO_UPLOAD
            else:
                f.state = State.LOADED
        elif name == "arm":
            if self.arm_refused:
                f.last_refusal = Refuse.OUTSIDE_LIMITS
            else:
                f.state, f.approach_left = State.ARMED, self.approach_ticks
        elif name == "start":
            if f.state != State.ARMED:
                f.last_refusal = Refuse.WRONG_STATE
            elif f.approach_left > 0:
                f.last_refusal = Refuse.APPROACH
                self.start_refusals += 1
            else:
                f.state = State.RUNNING
        self._publish()
        s = self.status
        if s.last_refusal:
            raise Refused(name.upper(), s, f"{name.upper()} refused: reason {s.last_refusal}")
        return s

    def upload(self, plan):
        self.events.append(("upload", len(plan)))
        if self.upload_refused:
            raise RunError(2, "the firmware refused the plan over FAKE: crc_mismatch")
        self.fw.uploaded = plan
        return {"bytes": len(plan)}

    def records(self):
        return [], self.statuses, None

    def report(self, out, run):
        self.events.append(("report", run["rc"]))


class FakePlanner:
    def __init__(self, feasible=True):
        self.feasible, self.calls = feasible, []

    def _planned(self, out):
        (out / "plan.bin").write_bytes(b"PLAN" * 8)
        summary = {"contacts": [], "psi": 0.0, "phi": 0.0}
        return summary, b"PLAN" * 8, types.SimpleNamespace(name="fake plan"), PLAN_S

    def before_start(self, args, out, plan_args):
        self.calls.append("before_start")
        if not self.feasible:
            raise RunError(2, "no plan: the target needs the ground role")
        if args.perceive:
            return out / "first-posture.bin", None
        return out / "plan.bin", self._planned(out)

    def plan_for(self, args, out, plan_args):
        self.calls.append(("plan_for", plan_args))
        return self._planned(out)


class FakeJudge:
    def __init__(self):
        self.calls = []

    def __call__(self, args, out, summary, plan, duration, truth, statuses, t_start, final_state, wall0, timing, cycle_periods=None):
        self.calls.append({"final_state": final_state, "statuses": len(statuses), "t_start": t_start,
                           "duration": duration})
        return 0 if final_state == "DONE" else 1


def make_args(tmp_path, *extra):
    return parser().parse_args([str(ROOT / "data/demonstration.json"), str(ROOT / "data/targets/box-30x52.json"),
                                "--out", str(tmp_path / "run"), "--no-plots", "--no-perceive", "--timeout-s", "2",
                                *extra])


def go(tmp_path, *extra, planner=None, **link_kw):
    args = make_args(tmp_path, *extra)
    link = FakeLink(args, pathlib.Path(args.out), **link_kw)
    planner, judge = planner or FakePlanner(), FakeJudge()
    rc = sequence.exit_status(args, link, planner=planner, judge=judge)
    return rc, link, planner, judge


def commands(link):
    return [e[1] for e in link.events if e[0] == "command"]


def test_done_is_a_success_in_the_right_order(tmp_path):
    rc, link, planner, judge = go(tmp_path)
    assert rc == 0
    kinds = [e[0] for e in link.events]
    assert kinds[0] == "start" and ("upload", 32) in link.events
    assert kinds.index("upload") < [i for i, e in enumerate(link.events) if e[:2] == ("command", "load")][0]
    assert commands(link)[:2] == ["load", "arm"] and commands(link)[-1] == "start"
    assert link.events[-2:] == [("stop",), ("report", 0)]
    assert planner.calls == ["before_start"]
    (j,) = judge.calls
    assert j["final_state"] == "DONE" and j["duration"] == PLAN_S
    # judged after the settle time: 1.2 s of simulated time after DONE
    assert link.status.utime - next(s.utime for s in link.statuses if s.state == State.DONE) >= 1.2e6
    assert set(link.phases) >= {"planned_first_posture", "planned", "uploaded", "armed", "started", "done", "settled"}


def test_start_is_sent_again_while_the_approach_goes_on(tmp_path):
    rc, link, _, _ = go(tmp_path, approach_ticks=5)
    assert rc == 0
    assert link.start_refusals >= 3 and commands(link).count("start") == link.start_refusals + 1


def test_gains_are_set_between_load_and_arm(tmp_path):
    rc, link, _, _ = go(tmp_path, "--box-kp", "2.5", "--joint-gain-scale", "0.5")
    assert rc == 0
    gains = next(e for e in link.events if e[:2] == ("command", "set_gains"))
    assert gains[2] == {"box_kp": 2.5, "box_kd": -1.0, "joint_gain_scale": 0.5}
    assert commands(link)[:3] == ["load", "set_gains", "arm"]


def test_a_refused_arm_fails_the_run_and_stops_the_parts(tmp_path, capsys):
    rc, link, _, judge = go(tmp_path, arm_refused=True)
    assert rc == 1
    assert "ARM refused" in capsys.readouterr().err
    assert "start" not in commands(link) and link.events[-1] == ("stop",) and not judge.calls


def test_arm_accepted_after_a_refusal_on_a_second_run(tmp_path):
    """A refused ARM ends that run (exit 1); the same firmware state accepts ARM once the refusal's
    cause is gone: a new run goes through."""
    rc, _, _, _ = go(tmp_path, arm_refused=True)
    assert rc == 1
    rc, link, _, _ = go(tmp_path, arm_refused=False)
    assert rc == 0 and "arm" in commands(link)


def test_a_fault_is_judged_a_failure(tmp_path, capsys):
    rc, link, _, judge = go(tmp_path, outcome="FAULT")
    assert rc == 1 and judge.calls[0]["final_state"] == "FAULT"
    assert f"firmware FAULT: bits 0x{int(Fault.TORQUE_LIMIT):x}" in capsys.readouterr().err


def test_start_refused_for_another_reason_is_a_part_not_answering(tmp_path, capsys):
    args = make_args(tmp_path)
    link = FakeLink(args, pathlib.Path(args.out))
    link.command = lambda name, timeout=None, **g: (_ for _ in ()).throw(
        Refused(name.upper(), types.SimpleNamespace(last_refusal=Refuse.NO_BOX_STATE), "START refused: reason 108")) \
        if name == "start" else FakeLink.command(link, name, timeout, **g)
    assert sequence.exit_status(args, link, planner=FakePlanner(), judge=FakeJudge()) == 3
    assert "START refused" in capsys.readouterr().err


def test_a_fault_in_the_approach_is_judged_a_failure_not_a_silent_part(tmp_path, capsys):
    """The firmware faults while ARMED (e.g. a hand sweeping into the box trips the velocity limit):
    START is refused with WRONG_STATE; the run is judged (exit 1, final state FAULT), not exit 3."""
    args = make_args(tmp_path)
    link = FakeLink(args, pathlib.Path(args.out))

    def command(name, timeout=None, **g):
        if name == "start":
            link.fw.state, link.fw.fault_bits = State.FAULT, int(Fault.VELOCITY_LIMIT)
        return FakeLink.command(link, name, timeout, **g)

    link.command = command
    judge = FakeJudge()
    assert sequence.exit_status(args, link, planner=FakePlanner(), judge=judge) == 1
    assert judge.calls and judge.calls[0]["final_state"] == "FAULT"
    err = capsys.readouterr().err
    assert "faulted in the ARM approach" in err and f"bits 0x{int(Fault.VELOCITY_LIMIT):x}" in err


@pytest.mark.parametrize("hang, what", [
    ("start", "the first joint state reaching the firmware"),
    (State.RUNNING, "the firmware reaching DONE (or FAULT)"),
    (State.DONE, "s of simulated time after the plan ended"),
])
def test_a_part_that_never_answers_is_exit_3_naming_what_was_awaited(tmp_path, capsys, hang, what):
    rc, link, _, judge = go(tmp_path, hang=hang)
    assert rc == 3
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert err.startswith("exemplar run: ") and what in err, err
    assert link.events[-1] == ("stop",) and not judge.calls


def test_no_plan_is_exit_2_and_nothing_starts(tmp_path, capsys):
    rc, link, _, _ = go(tmp_path, planner=FakePlanner(feasible=False))
    assert rc == 2 and "ground role" in capsys.readouterr().err
    assert link.events == []


def test_a_refused_upload_is_exit_2(tmp_path):
    rc, link, _, _ = go(tmp_path, upload_refused=True)
    assert rc == 2 and "load" not in commands(link) and link.events[-1] == ("stop",)


def box_sample(x):
    return types.SimpleNamespace(position=[x, 0.0, 0.8], quaternion=[1.0, 0.0, 0.0, 0.0], valid=True)


def test_perception_plans_for_the_box_as_seen(tmp_path, capsys):
    samples = [box_sample(0.6) for _ in range(5)]
    args = make_args(tmp_path, "--perceive-samples", "5")
    args.perceive = True
    link = FakeLink(args, pathlib.Path(args.out), box_samples=samples)
    planner = FakePlanner()
    assert sequence.exit_status(args, link, planner=planner, judge=FakeJudge()) == 0
    assert link.events[0] == ("start", "first-posture.bin")
    # every plan of the run gets the run's pre-roll (exemplar.run --preroll-s, 0.8 s by default); the
    # plan for the box as seen starts where the simulator holds the robot
    out = pathlib.Path(args.out)
    assert planner.calls[1] == ("plan_for", ["--preroll-s", "0.8", "--scene", str(out / "scene-measured.json"),
                                             "--start-posture", str(out / "first-posture.bin")])
    assert (pathlib.Path(args.out) / "scene-measured.json").exists()
    assert "box seen" in capsys.readouterr().err


def test_no_box_samples_is_exit_3_naming_them(tmp_path, capsys):
    args = make_args(tmp_path, "--perceive-samples", "5")
    args.perceive = True
    link = FakeLink(args, pathlib.Path(args.out), box_samples=[box_sample(0.6)])
    assert sequence.exit_status(args, link, planner=FakePlanner(), judge=FakeJudge()) == 3
    assert "5 valid box states from the fake vision node" in capsys.readouterr().err
