"""The real exemplar-fw on its own 1 kHz timer, with a Python peer in a private network
namespace: status at 10 Hz and telemetry at 100 Hz, the loop's timing in the status; and
with the robot's joint states fed and then stopped while ARMED, the fault within 3
cycles, seen in the commands themselves (each quotes the joint state step it used)."""
import pathlib
import select
import time

import pytest

from exemplar.formats.fw_codes import Mode, State
from exemplar.run.fw_upload import CH_JOINT_COMMAND, CH_JOINT_STATE, CH_TELEMETRY, FAULT_BITS, FirmwareLink, FirmwareProcess
from exemplar.formats.plan_table import read_plan

ROOT = pathlib.Path(__file__).resolve().parents[2]
from conftest import FW  # noqa: E402
TORQUE, SAFE = Mode.TORQUE, Mode.SAFE


@pytest.fixture(scope="module")
def plan_file(shipped_plan_file):
    return shipped_plan_file




def pump(lc, seconds):
    end = time.monotonic() + seconds
    while (left := end - time.monotonic()) > 0:
        if select.select([lc.fileno()], [], [], left)[0]:
            lc.handle()


def test_status_10hz_telemetry_100hz_and_timing(ns):
    from exemplar_lcm.exemplar import telemetry_t

    fw = FirmwareProcess(FW, ["--transport", "lcm", "--lcm-url", ns.url], ns=ns)
    lc = ns.lcm()
    link = FirmwareLink(lc)
    tel, cmds = [], []
    lc.subscribe(CH_TELEMETRY, lambda c, d: tel.append(telemetry_t.decode(d)))
    lc.subscribe(CH_JOINT_COMMAND, lambda c, d: cmds.append(d))
    link.wait_alive(5.0)
    pump(lc, 0.2)
    n_status, n_tel, n_cmd, t0 = link.statuses, len(tel), len(cmds), time.monotonic()
    pump(lc, 1.0)
    dt = time.monotonic() - t0
    assert 8 <= (link.statuses - n_status) / dt <= 12
    assert 85 <= (len(tel) - n_tel) / dt <= 115
    assert 850 <= (len(cmds) - n_cmd) / dt <= 1150  # a (limp) command every cycle, even in IDLE
    s = link.status
    assert s.timing in (0, 1)  # own timer; 1 when SCHED_FIFO was granted
    assert abs(s.period_mean_us - 1000.0) < 50.0
    assert s.step_max_us < 1000.0
    assert s.state == State.IDLE and s.fault_bits == 0
    out = fw.output()
    assert ("SCHED_FIFO" in out) == (s.timing == 1)
    assert fw.stop() == 0


def test_stale_joint_state_faults_within_3_cycles(ns, plan_file):
    """At 50 Hz (20 ms cycles) so that the Python feeder, at about 500 Hz, is never late."""
    from exemplar_lcm.exemplar import joint_command_t, joint_state_t

    plan = read_plan(plan_file)
    J = plan.joint_count
    fw = FirmwareProcess(FW, ["--transport", "lcm", "--lcm-url", ns.url, "--rate-hz", 50, "--plan", plan_file,
                              "--approach-s", 0.2], ns=ns)
    lc = ns.lcm()
    link = FirmwareLink(lc)
    cmds = []
    lc.subscribe(CH_JOINT_COMMAND, lambda c, d: cmds.append(joint_command_t.decode(d)))
    link.wait_alive(5.0)
    link.wait_state("LOADED")
    m = joint_state_t()
    m.num_joints = J
    m.position = [float(x) for x in plan["q"][0]] + [0.0] * (24 - J)
    m.velocity = [0.0] * 24
    m.torque = [0.0] * 24

    def feed(seconds, k):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            m.step, m.utime = k, int(time.time() * 1e6)
            lc.publish(CH_JOINT_STATE, m.encode())
            k += 1
            pump(lc, 0.002)
        return k

    k = feed(0.2, 0)
    link.command("arm")
    k = feed(0.6, k)
    assert link.status.state == State.ARMED and link.status.fault_bits == 0, "the feeder was too slow for a 20 ms cycle"
    last = k - 1
    n = len(cmds)
    pump(lc, 0.3)  # no more joint states
    s = link.wait_status(lambda s: s.state == State.FAULT, 1.0, "FAULT after the joint states stopped")
    assert s.fault_bits == FAULT_BITS["joint_stale"]
    with_last = [c for c in cmds[n - 5:] if c.step == last]
    modes = [c.mode for c in with_last]
    # the cycle that took the last state (age 0), then ages 1 and 2, then the fault at age 3
    first_safe = modes.index(SAFE)
    assert first_safe == 3 and set(modes[:first_safe]) == {TORQUE}, modes
    assert with_last[first_safe].sequence - with_last[0].sequence <= 3
    assert len(cmds) - n >= 10 and all(c.mode == SAFE for c in cmds[-5:])  # commands keep coming
    assert all(abs(t) <= e for c in cmds[n:] for t, e in zip(c.torque[:J], plan.effort))
    assert s.stale_joint_states >= 3
    fw.stop()
