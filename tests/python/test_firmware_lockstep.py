"""The real exemplar-fw in lockstep with a Python peer standing in for the simulator, in a
private network namespace: upload and load the shipped plan, arm, start, feed joint and
box states, and check every torque it sends against the controller of firmware/README.md
re-computed here independently (float64, from the plan read by python/exemplar/formats/plan_table.py);
then the faults as a process sees them: joint states stop (safe mode within 3 cycles,
commands keep coming), box states stop (fault after 100 ms), a NaN, a torque beyond a
limit, a joint outside its limits."""
import math
import pathlib
import select
import time

import numpy as np
import pytest

from exemplar.formats.fw_codes import Mode, State
from exemplar.run.fw_upload import (CH_BOX_STATE, CH_JOINT_COMMAND, CH_JOINT_STATE, CH_TELEMETRY, FAULT_BITS,
                                FirmwareLink, FirmwareProcess, FirmwareTimeout)
from exemplar.formats.plan_table import read_plan

ROOT = pathlib.Path(__file__).resolve().parents[2]
from conftest import FW  # noqa: E402
MS = 1_000_000  # ns
LIMP, TORQUE, SAFE = Mode.LIMP, Mode.TORQUE, Mode.SAFE
f32 = np.float32


@pytest.fixture(scope="module")
def plan_file(shipped_plan_file):
    return shipped_plan_file


@pytest.fixture(scope="module")
def plan(plan_file):
    return read_plan(plan_file)




RAMP_NS = 300_000_000  # fw_config_t.contact_ramp_ns: ARMED's guarded close after the approach


class Reference:
    """The firmware's control law (firmware/README.md), written again from the README in float64."""

    def __init__(self, plan, approach_s, alpha=0.4, beta=0.1, scale_bounds=(0.0, 2.0), force_min=1e-3):
        self.p = plan
        self.n = plan.sample_count
        self.period = plan.period_us * 1000
        self.duration = (self.n - 1) * self.period
        self.approach = round(approach_s * 1e9)
        self.alpha, self.beta, self.smin, self.smax, self.fmin = alpha, beta, *scale_bounds, force_min
        self.kp, self.kd, self.effort = (plan.kp.astype(float), plan.kd.astype(float), plan.effort.astype(float))
        self.ch = {k: plan[k] for k in ("q", "qd", "tau_id", "tau_contact", "box_theta", "box_thetad", "hand_force",
                                        "box_torque", "force_torque_ratio")}
        self.box_n, self.theta, self.thetad, self.capture = 0, 0.0, 0.0, 0

    def box(self, theta, capture_ns):
        """The firmware's alpha-beta tracker (box_estimator.h), in float64."""
        theta = float(theta)
        if self.box_n == 0:
            self.box_n, self.theta, self.thetad, self.capture = 1, theta, 0.0, capture_ns
            return
        if capture_ns <= self.capture:
            return
        dt = (capture_ns - self.capture) * 1e-9
        if self.box_n == 1:
            self.box_n, self.thetad, self.theta = 2, (theta - self.theta) / dt, theta
        else:
            predicted = self.theta + self.thetad * dt
            r = theta - predicted
            self.theta, self.thetad = predicted + self.alpha * r, self.thetad + self.beta / dt * r
        self.capture = capture_ns

    def at(self, t_ns):
        if t_ns <= 0:
            i, a = 0, 0.0
        else:
            r = t_ns // self.period
            i, a = (self.n - 1, 0.0) if r >= self.n - 1 else (r, (t_ns - r * self.period) / self.period)
        return {k: (v[i] if a == 0 else v[i] + a * (v[i + 1] - v[i])).astype(float) for k, v in self.ch.items()}

    def scale(self, sp, box_kp, box_kd, run_start_ns):
        # the servo compares the vision sample with the plan at its capture time
        at_capture = self.running(self.capture - run_start_ns)
        f = sp["hand_force"]
        F = np.linalg.norm(f[:3]) + np.linalg.norm(f[3:])
        R = sum(max(r, 0.0) for r in sp["force_torque_ratio"])
        inv = R / F if F > self.fmin else 0.0
        u = min(1.0, max(-1.0, float(sp["box_torque"]) * inv))
        tau_servo = box_kp * (at_capture["box_theta"] - self.theta) + box_kd * (at_capture["box_thetad"] - self.thetad)
        return min(self.smax, max(self.smin, 1 + u * inv * tau_servo)), tau_servo

    def armed(self, since_ns, q_start):
        sp = self.at(0)
        s = 1.0 if self.approach == 0 else min(1.0, max(0.0, since_ns / self.approach))
        h = s * s * (3 - 2 * s)
        hd = 0.0 if self.approach == 0 else 6 * s * (1 - s) / (self.approach * 1e-9)
        d = sp["q"] - q_start
        sp["q"], sp["qd"] = q_start + d * h, d * hd
        # the guarded close: row 0's contact term, 0 during the move, then a smoothstep over RAMP_NS
        c = 0.0 if since_ns <= self.approach else min(1.0, (since_ns - self.approach) / RAMP_NS)
        sp["tau_contact"] = sp["tau_contact"] * (c * c * (3 - 2 * c))
        return sp

    def running(self, t_ns):
        sp = self.at(min(t_ns, self.duration))
        if t_ns >= self.duration:  # DONE: the last row, at rest
            sp["qd"] = np.zeros_like(sp["qd"])
            sp["box_thetad"] = 0.0
        return sp

    def torque(self, sp, scale, q, qd, gain=1.0):
        tau = gain * self.kp * (sp["q"] - q) + gain * self.kd * (sp["qd"] - qd) + sp["tau_id"] + scale * sp["tau_contact"]
        return np.clip(tau, -self.effort, self.effort), bool((np.abs(tau) > self.effort).any())


class Peer:
    """The simulator's side of the lockstep: publish (box state and) joint state k, wait for command k."""

    def __init__(self, lc, joints):
        from exemplar_lcm.exemplar import box_state_t, joint_command_t, joint_state_t, telemetry_t

        self.lc, self.J = lc, joints
        self.js_t, self.box_t, self.cmd_t, self.tel_t = joint_state_t, box_state_t, joint_command_t, telemetry_t
        self.commands, self.telemetry = [], []
        lc.subscribe(CH_JOINT_COMMAND, lambda c, d: self.commands.append(joint_command_t.decode(d)))
        lc.subscribe(CH_TELEMETRY, lambda c, d: self.telemetry.append(telemetry_t.decode(d)))

    def send_box(self, k, theta, valid=True, latency_us=20000):
        m = self.box_t()
        m.utime, m.capture_utime, m.valid, m.theta = k * 1000, k * 1000 - latency_us, valid, float(theta)
        m.quaternion = [1.0, 0.0, 0.0, 0.0]
        self.lc.publish(CH_BOX_STATE, m.encode())

    def step(self, k, q, qd, tau=None, timeout=2.0, utime=None):
        m = self.js_t()
        m.utime, m.step, m.num_joints = k * 1000 if utime is None else utime, k, self.J
        m.position = [float(x) for x in q] + [0.0] * (24 - self.J)
        m.velocity = [float(x) for x in qd] + [0.0] * (24 - self.J)
        m.torque = [float(x) for x in (np.zeros(self.J) if tau is None else tau)] + [0.0] * (24 - self.J)
        n = len(self.commands)
        self.lc.publish(CH_JOINT_STATE, m.encode())
        end = time.monotonic() + timeout
        while True:
            for c in self.commands[n:]:
                if c.step == k:
                    return c
            left = end - time.monotonic()
            if left <= 0:
                raise FirmwareTimeout(f"waited {timeout} s for the joint_command_t answering joint_state_t step {k}")
            if select.select([self.lc.fileno()], [], [], left)[0]:
                self.lc.handle()


def start(ns, plan_file, *args):
    fw = FirmwareProcess(FW, ["--transport", "lcm", "--lcm-url", ns.url, "--lockstep", *args], ns=ns)
    lc = ns.lcm()
    link = FirmwareLink(lc)
    try:
        link.wait_alive(5.0)
    except FirmwareTimeout:
        print(fw.output())
        raise
    link.upload(pathlib.Path(plan_file).read_bytes())
    link.command("load")
    return fw, link, lc


def wiggle(k, J):
    j = np.arange(J)
    return 0.01 * np.sin(0.0137 * k + 0.7 * j), 0.03 * np.cos(0.011 * k + j)


def test_lockstep_torques_match_the_reference_controller(ns, plan, plan_file):
    approach = 0.2
    fw, link, lc = start(ns, plan_file, "--approach-s", approach, "--lockstep-timeout-s", 0.1)
    J = plan.joint_count
    peer = Peer(lc, J)
    ref = Reference(plan, approach)
    q0 = plan["q"][0].astype(float)
    rest = f32(q0 + 0.05)  # the robot rests 0.05 rad from the plan's first pose

    expected, got, scales = [], [], {}
    k = 0
    phase, k_arm, k_run = "loaded", None, None
    box_err = 0.02  # the vision sees the box 0.02 rad ahead of the plan: the servo has work to do
    q_start = None
    worst = 0.0
    while True:
        # the box, every 16 ms, 20 ms old
        if k % 16 == 0:
            t_plan = 0 if k_run is None else (k - k_run) * MS
            theta = f32(ref.at(t_plan - 20 * MS)["box_theta"] + box_err)
            peer.send_box(k, theta)
            ref.box(theta, (k * 1000 - 20000) * 1000)
        # the setpoint the firmware will use at this step, and a measured state near it
        if phase == "loaded":
            q, qd = rest, f32(np.zeros(J))
        else:
            if phase == "armed":
                if q_start is None:
                    q_start = rest.astype(float)  # the first ARMED step captures where the robot is
                sp = ref.armed((k - k_arm) * MS, q_start)
                scale, tau_servo = 1.0, 0.0
            else:
                sp = ref.running((k - k_run) * MS)
                scale, tau_servo = ref.scale(sp, plan.box_kp, plan.box_kd, k_run * MS)
            wq, wqd = wiggle(k, J)
            q, qd = (rest, f32(np.zeros(J))) if (phase == "armed" and k == k_arm) else (f32(sp["q"] + wq),
                                                                                         f32(sp["qd"] + wqd))
            tau, over = ref.torque(sp, scale, q.astype(float), qd.astype(float))
            assert not over, f"step {k}: the test's own state would exceed a limit"
            scales[k + 1] = (scale, tau_servo)
        cmd = peer.step(k, q, qd)
        assert cmd.step == k and cmd.num_joints == J
        if phase == "loaded":
            assert cmd.mode == LIMP and not any(cmd.torque)
        else:
            assert cmd.mode == TORQUE, f"step {k} ({phase}): mode {cmd.mode}; {fw.output()[-500:]}"
            err = np.abs(np.array(cmd.torque[:J]) - tau)
            worst = max(worst, float(err.max()))
            assert (err <= 5e-4 + 1e-5 * np.abs(tau)).all(), \
                f"step {k} ({phase}): firmware {np.array(cmd.torque[:J])}\n reference {tau}\n error {err}"
            assert not any(cmd.torque[J:])
        k += 1
        # the script of the run
        if phase == "loaded" and k == 20:
            assert link.command("arm").state == State.ARMED
            phase, k_arm = "armed", k
        elif phase == "armed" and k == k_arm + 3:
            with pytest.raises(Exception, match="approach"):
                link.command("start")  # the approach to q(0) takes 0.2 s
        elif phase == "armed" and k == k_arm + round(approach * 1000) + 10:
            with pytest.raises(Exception, match="approach"):
                link.command("start")  # the guarded close takes RAMP_NS more
        elif phase == "armed" and k == k_arm + round(approach * 1000) + RAMP_NS // 1_000_000 + 10:
            assert link.command("start").state == State.RUNNING
            phase, k_run = "running", k
        elif phase == "running" and k == k_run + ref.duration // 1_000_000 + 40:
            break
    assert worst < 5e-4
    print(f'worst torque error {worst:.3g} N m over {k} steps; force scale range', min(v[0] for v in scales.values()), max(v[0] for v in scales.values()))
    link.pump(0.05)
    assert link.status.state == State.DONE  # DONE
    assert abs(link.status.plan_time - ref.duration * 1e-9) < 1e-6
    assert link.status.fault_bits == 0 and link.status.rx_errors == 0
    assert link.status.timing == 2  # lockstep
    seqs = [c.sequence for c in peer.commands]
    assert seqs == list(range(seqs[0], seqs[0] + len(seqs)))  # one command per step, none lost
    # telemetry: every 10th cycle, with the controller's terms
    running_tel = [t for t in peer.telemetry if t.state in (State.RUNNING, State.DONE)]
    assert len(running_tel) >= 300 and all(t.cycle % 10 == 0 for t in peer.telemetry)
    for t in running_tel:
        scale, tau_servo = scales[t.cycle]
        assert abs(t.force_scale - scale) < 1e-4 and abs(t.box_tau_servo - tau_servo) < 1e-3
    assert max(abs(t.force_scale - 1.0) for t in running_tel) > 0.05  # the box servo did act

    # the simulator stops: after 0.1 s the firmware steps on its own timer, the stale joint
    # state faults on the 3rd such cycle, and safe-mode commands keep coming
    last = k - 1
    n = len(peer.commands)
    link.pump(0.4)
    after = [c for c in peer.commands[n:]]
    assert len(after) > 100, "the firmware stopped sending commands"
    assert all(c.step == last for c in after)
    modes = [c.mode for c in after]
    assert modes[:2] == [TORQUE, TORQUE] and set(modes[2:]) == {SAFE}, modes[:10]
    s = link.wait_status(lambda s: True, 1.0)
    assert s.state == State.FAULT and s.fault_bits == FAULT_BITS["joint_stale"]
    assert s.fault_cycle - (k) == 3  # 3 cycles after the last joint state (cycle k)
    assert "stepping on the timer" in fw.output()
    assert link.command("reset").state == State.IDLE
    assert fw.stop() == 0


def run_to_running(ns, plan, plan_file, *args):
    """LOADED -> ARMED (no approach, no guarded close) -> RUNNING; returns (fw, link, peer, ref, k)."""
    fw, link, lc = start(ns, plan_file, "--approach-s", 0, "--contact-ramp-s", 0, "--lockstep-timeout-s", 5, *args)
    J = plan.joint_count
    peer = Peer(lc, J)
    q0 = f32(plan["q"][0])
    zero = f32(np.zeros(J))
    peer.send_box(0, plan["box_theta"][0])
    peer.step(0, q0, zero)
    link.command("arm")
    peer.step(1, q0, zero)
    link.command("start")
    return fw, link, peer, q0, zero, 2


def test_box_state_older_than_100_ms_faults(ns, plan, plan_file):
    fw, link, peer, q0, zero, k = run_to_running(ns, plan, plan_file)
    ref = Reference(plan, 0.0)
    last_capture = -20 * MS  # the box sample of step 0 (run_to_running)
    for k in range(2, 400):
        if k % 16 == 0 and k < 200:
            peer.send_box(k, ref.at((k - 2) * MS - 20 * MS)["box_theta"])
            last_capture = (k * 1000 - 20000) * 1000
        sp = ref.running((k - 2) * MS)
        cmd = peer.step(k, f32(sp["q"]), f32(sp["qd"]))
        age = k * MS - last_capture
        if age <= 100 * MS:
            assert cmd.mode == TORQUE, f"step {k}: box {age / MS} ms old"
        else:
            assert cmd.mode == SAFE, f"step {k}: box {age / MS} ms old, still {cmd.mode}"
            break
    else:
        pytest.fail("no box-state fault")
    assert age == 101 * MS
    s = link.wait_status(lambda s: s.state == State.FAULT, 1.0, "FAULT")
    assert s.fault_bits == FAULT_BITS["box_stale"] and s.stale_box_states == 1
    fw.stop()


def test_times_beyond_2_to_53_us_are_rx_errors_and_wall_clock_stamps_are_taken(ns, plan, plan_file):
    """Found by fuzz/fw_lcm.c: a state stamped near int64's range overflowed the
    firmware's ns and latency arithmetic (UB). Beyond +-2^53 us such a state is
    counted as an rx error and dropped: never stepped on, never a box sample. A
    state stamped with today's wall clock (real time; 2^50 us was passed in 2005,
    and a first bound there dropped every real-time joint state) is taken."""
    fw, link, lc = start(ns, plan_file)
    J = plan.joint_count
    peer = Peer(lc, J)
    for utime, capture in ((1000, -(2 ** 62)), (2 ** 62, 1000), (2 ** 53 + 1, 1000)):
        m = peer.box_t()
        m.utime, m.capture_utime, m.valid, m.theta = utime, capture, True, 0.0
        m.quaternion = [1.0, 0.0, 0.0, 0.0]
        lc.publish(CH_BOX_STATE, m.encode())
    js = peer.js_t()
    js.utime, js.step, js.num_joints = 2 ** 62, 0, J
    js.position, js.velocity, js.torque = [0.0] * 24, [0.0] * 24, [0.0] * 24
    lc.publish(CH_JOINT_STATE, js.encode())
    s = link.wait_status(lambda s: s.rx_errors >= 4, 2.0, "4 rx errors")
    assert s.rx_errors == 4 and s.fault_bits == 0
    assert not [c for c in peer.commands if c.step == 0]  # the dropped state was not answered
    # the same state stamped with the wall clock is taken: step 0 is answered
    cmd = peer.step(0, f32(plan["q"][0]), f32(np.zeros(J)), utime=int(time.time() * 1e6))
    assert cmd.step == 0
    fw.stop()


@pytest.mark.parametrize("defect,bit", [("nan", "non_finite"), ("outside", "position_limit"),
                                        ("torque", "torque_limit"), ("speed", "velocity_limit")])
def test_faults_put_the_loop_in_safe_mode(ns, plan, plan_file, defect, bit):
    fw, link, peer, q0, zero, k = run_to_running(ns, plan, plan_file)
    ref = Reference(plan, 0.0)
    J = plan.joint_count
    for k in range(2, 60):
        sp = ref.running((k - 2) * MS)
        q, qd = f32(sp["q"]), f32(sp["qd"])
        if k % 16 == 0:
            peer.send_box(k, sp["box_theta"])
        if k == 50:
            if defect == "nan":
                q[3] = math.nan
            elif defect == "outside":
                q[5] = plan.upper[5] + 0.03
            elif defect == "speed":
                qd[2] = -1.6 * plan.velocity[2]
            else:
                link.command("set_gains", joint_gain_scale=4.0)
                q[1] = q[1] - f32(0.05)  # 4 * kp * 0.05 rad > 150 N m (kp = plan.kp[1])
                assert 4 * plan.kp[1] * 0.05 > 2 * plan.effort[1]
        cmd = peer.step(k, q, qd)
        assert cmd.mode == (TORQUE if k < 50 else SAFE), f"step {k}: mode {cmd.mode}"
        assert all(abs(t) <= e + 1e-6 for t, e in zip(cmd.torque[:J], plan.effort))
        assert all(math.isfinite(t) for t in cmd.torque)
    s = link.wait_status(lambda s: s.state == State.FAULT, 1.0, "FAULT")
    assert s.fault_bits == FAULT_BITS[bit]
    # latched: good states do not clear it, RESET does
    cmd = peer.step(60, q0, zero)
    assert cmd.mode == SAFE
    link.pump(0.02)
    assert link.status.fault_bits == FAULT_BITS[bit]
    s = link.command("reset")
    assert s.state == State.IDLE and s.fault_bits == 0
    assert peer.step(61, q0, zero).mode == LIMP
    fw.stop()


def test_commands_refused_with_reasons(ns, plan, plan_file):
    fw, link, lc = start(ns, plan_file, "--approach-s", 0, "--contact-ramp-s", 0)
    peer = Peer(lc, plan.joint_count)
    from exemplar.run.fw_upload import CommandRefused

    with pytest.raises(CommandRefused, match="no_joint_state"):
        link.command("arm")
    with pytest.raises(CommandRefused, match="wrong_state"):
        link.command("start")
    q = f32(plan["q"][0])
    q[0] = plan.upper[0] + 0.5
    peer.step(0, q, f32(np.zeros(plan.joint_count)))
    with pytest.raises(CommandRefused, match="outside_limits"):
        link.command("arm")
    peer.step(1, f32(plan["q"][0]), f32(np.zeros(plan.joint_count)))
    link.command("arm")
    peer.step(2, f32(plan["q"][0]), f32(np.zeros(plan.joint_count)))
    with pytest.raises(CommandRefused, match="no_box_state"):
        link.command("start")
    with pytest.raises(CommandRefused, match="bad_gains"):
        link.command("set_gains", box_kp=math.nan)
    assert link.command("abort").state == State.FAULT
    fw.stop()
