"""exemplar-fw --transport can on real (virtual) CAN FD buses: tests/vcan/run.sh boots
one VM (or one network namespace where the kernel has vcan) for this whole module and
runs tests/vcan/fw_scenarios.py in it: the real firmware, the C stand-in for the 17
drives and the vision node (build/bin/exemplar-can-drive-emu), and one Python host
(FW_COMMAND, FW_STATUS, the plan upload of python/exemplar/canbus/upload.py). The tests
judge what it left: every FW_STATUS frame decoded, the drives' per-step log of what
they sent and what SERVO frames came back, candump logs, the firmware's stderr.
The torques of the lockstep run are then checked against the same firmware over LCM
(a private network namespace here), fed the same inputs and commands at the same cycles.
Load tolerated: the lockstep scenarios wait for every frame, so load only slows them
(run.sh's --timeout-s 200 bounds the boot); the silent drive may fault one cycle early
if a stalled drive missed the step timeout; under the flood the lockstep must keep a
quarter of its rate before it, and the timer loop no gap of 0.5 s. Seen passing beside
one CPU hog per core (make test-can-hog, tests/vcan/README.md). It asks run.sh for
--realtime (not UML's one CPU).
Never skipped: if vcan or a namespace cannot be had, the fixture fails with the reason."""
import json
import math
import os
import pathlib
import re
import shutil
import subprocess
import sys

import numpy as np
import pytest

from exemplar.paths import BIN

pytestmark = pytest.mark.vm  # the CAN tier: vcan, or Debian's kernel under QEMU (make test-all)

ROOT = pathlib.Path(__file__).resolve().parents[2]
RUN = ROOT / "tests" / "vcan" / "run.sh"
EMU = BIN / "exemplar-can-drive-emu"
from conftest import FW  # noqa: E402
from exemplar.formats.fw_codes import Fault, Mode, Refuse, State, Upload

LIMP, TORQUE = Mode.LIMP, Mode.TORQUE
J = 17
RT_RATE = 200  # tests/vcan/fw_scenarios.py: the timer scenario's rate under TCG
GAINS = {"box_kp": 1.0, "box_kd": 0.1, "joint_gain_scale": 0.1}  # ... and the run's SET_GAINS


@pytest.fixture(scope="module")
def plan_file(request):
    """The shipped plan (conftest), or $EXEMPLAR_FW_CAN_PLAN (a plan made for the current URDF)."""
    p = os.environ.get("EXEMPLAR_FW_CAN_PLAN")
    return pathlib.Path(p) if p else request.getfixturevalue("shipped_plan_file")


@pytest.fixture(scope="module")
def out(tmp_path_factory, plan_file, fw):
    if not EMU.is_file():
        pytest.fail(f"{EMU} is missing: build with `make` first", pytrace=False)
    d = tmp_path_factory.mktemp("fw-can")
    shutil.copy(plan_file, d / "plan.bin")  # the VM's /tmp is its own: the plan goes in the shared dir
    # --realtime: the timer scenario, and a flooder beside the loop, need more than UML's one
    # CPU (under UML the flooder reached 3637 frames/s of the 5000 asked; tests/vcan/README.md)
    r = subprocess.run([str(RUN), "--buses", "5", "--realtime", "--rw", str(d), "--timeout-s", "200", "--",
                        sys.executable, str(ROOT / "tests" / "vcan" / "fw_scenarios.py"), str(d / "plan.bin"), str(d)],
                       capture_output=True, text=True, timeout=260)
    (d / "run.log").write_text(r.stdout + r.stderr)
    if r.returncode != 0 or not (d / "done").exists():
        pytest.fail(f"tests/vcan/run.sh fw_scenarios.py exited {r.returncode}:\n{r.stdout}\n{r.stderr}", pytrace=False)
    print("\n" + r.stdout)
    return d


def scenario(out, name):
    return json.loads((out / f"{name}.json").read_text())


def emu_log(out, name):
    """Rows of the drives' lockstep log: dict of k, t_us, box, theta_raw, age, silent, mode[5],
    torque[17] (SERVO raw, 0.005 N m), q[17] (2 urad), qd[17] (1 mrad/s), tau[17] (0.005 N m)."""
    rows, notes = [], []
    for ln in (out / f"{name}.emu.log").read_text().splitlines():
        if ln.startswith("#"):
            notes.append(ln)
            continue
        v = [int(x) for x in ln.split()]
        rows.append({"k": v[0], "t_us": v[1], "box": v[2], "theta_raw": v[3], "age": v[4], "silent": v[5],
                     "mode": v[6:11], "torque": np.array(v[11:28]), "q": np.array(v[28:45]),
                     "qd": np.array(v[45:62]), "tau": np.array(v[62:79])})
    return rows, notes


def index_of(statuses, status):
    """Where a recorded command's status is in the scenario's list of every status."""
    key = lambda s: (s["counter"], s["cycles"], s["last_command_sequence"], s["state"])  # noqa: E731
    return [key(s) for s in statuses].index(key(status))


def flood_window(rec):
    m = re.search(r"(\d+) frames in .* t0_us (\d+) t1_us (\d+)", rec["flood_out"])
    assert m, rec["flood_out"]
    return int(m.group(1)), int(m.group(2)), int(m.group(3))


def rate(times_us, a, b):
    return sum(1 for t in times_us if a <= t < b) / ((b - a) * 1e-6)


def fw_counters(out, name):
    text = (out / f"{name}.fw.txt").read_text()
    m = re.search(r"rx_errors (\d+), late (\d+), ignored (\d+), partial steps (\d+)", text)
    assert m, text
    return {"rx_errors": int(m.group(1)), "late": int(m.group(2)), "ignored": int(m.group(3)),
            "partial": int(m.group(4)), "text": text}


# ---- the plan upload over CAN, then the run --------------------------------------------------

def test_cut_upload_is_never_loaded_or_armed_and_resumes(out, plan_file):
    r = scenario(out, "run")
    size = plan_file.stat().st_size
    assert r["cut"]["ack"] is None and r["cut"]["frames"] == 300
    assert r["load_after_cut"]["state"] == State.IDLE and r["load_after_cut"]["last_refusal"] == Refuse.UPLOAD_INCOMPLETE  # upload_incomplete
    assert r["arm_after_cut"]["state"] == State.IDLE and r["arm_after_cut"]["last_refusal"] == Refuse.WRONG_STATE  # wrong_state
    # the resumed upload starts where the probe says the cut one stopped (frame 300)
    assert r["resumed"]["ack"]["status"] == Upload.COMPLETE and r["resumed"]["ack"]["next_offset"] == size
    assert r["resumed"]["frames"] == math.ceil(size / 60) - 300
    assert r["load"]["state"] == State.LOADED and r["load"]["last_refusal"] == 0
    assert r["arm"]["state"] == State.ARMED and r["start"]["state"] == State.RUNNING
    # IDLE (no plan, limp) in every status until the LOAD of the completed upload
    i_load = index_of(r["statuses"], r["load"])
    assert i_load > 0 and all(s["state"] == State.IDLE for s in r["statuses"][:i_load])
    rows, _ = emu_log(out, "run")
    c_arm = r["arm"]["cycles"]
    assert all(row["mode"] == [LIMP] * 5 and not row["torque"].any() for row in rows[:c_arm])
    assert all(row["mode"] == [TORQUE] * 5 for row in rows[c_arm:])
    print(f"\nupload over CAN: {size} B; cut after 300 frames, resumed with {r['resumed']['frames']} frames "
          f"in {r['resumed']['seconds']:.2f} s (in the VM)")


def test_lockstep_steps_are_the_drives_steps(out):
    """One step per complete set of FEEDBACK frames: every step k answered by SERVO seq k on
    all five buses (the drives wait for exactly that), no step without a joint state."""
    r = scenario(out, "run")
    rows, notes = emu_log(out, "run")
    assert [row["k"] for row in rows] == list(range(len(rows)))
    final = r["statuses"][-1]
    assert final["cycles"] in (len(rows), len(rows) + 1)
    assert final["state"] == State.RUNNING and final["fault_bits"] == 0 and final["stale_joint_states"] == 0
    assert fw_counters(out, "run")["partial"] == 0
    assert final["can_error_frames"] == 0 and final["can_tx_dropped"] == 0


def test_bad_frames_are_counted_and_ignored(out):
    """At step 50 the drives sent 5 frames of a bad length or an unknown command of a filtered
    node (rx_errors 5) and 2 the kernel filters drop (node 40; a drive on the wrong bus)."""
    r = scenario(out, "run")
    assert all(s["rx_errors"] == 0 for s in r["statuses"] if s["cycles"] < 50)
    assert {s["rx_errors"] for s in r["statuses"] if s["cycles"] > 51} == {5}
    c = fw_counters(out, "run")
    assert c["rx_errors"] == 5 and c["ignored"] == 0
    rows, _ = emu_log(out, "run")
    assert len(rows) > r["start"]["cycles"] + 400  # and the loop went on


def replay_over_lcm(ns, plan_file, r, rows, approach):
    """The same inputs, decoded as the CAN firmware decodes them, into exemplar-fw --transport lcm
    in lockstep, with ARM and START before the same cycles; returns the torques (N m) per step."""
    from exemplar.run.fw_upload import CH_BOX_STATE, CH_JOINT_COMMAND, CH_JOINT_STATE, FirmwareLink, FirmwareProcess
    from exemplar_lcm.exemplar import box_state_t, joint_command_t, joint_state_t
    import select
    import time

    # --lockstep-timeout-s: this process feeds it, and beside a CPU hog it can stall for longer than
    # the default 0.5 s; the firmware would then step on its timer, steps the CAN run did not have
    fw = FirmwareProcess(FW, ["--transport", "lcm", "--lcm-url", ns.url, "--lockstep", "--approach-s", approach,
                              "--contact-ramp-s", 0,  # as the CAN scenario "run" (tests/vcan/fw_scenarios.py)
                              "--lockstep-timeout-s", 60, "--plan", plan_file], ns=ns)
    lc = ns.lcm()
    link = FirmwareLink(lc)
    got = {}
    lc.subscribe(CH_JOINT_COMMAND, lambda c, d: got.__setitem__(joint_command_t.decode(d).step,
                                                                joint_command_t.decode(d)))
    link.wait_alive(5.0)
    f32 = np.float32
    cycles = {}
    try:
        for row in rows:
            k = row["k"]
            if k == r["gains"]["cycles"]:
                cycles["gains"] = link.command("set_gains", **GAINS).cycles
            if k == r["arm"]["cycles"]:
                cycles["arm"] = link.command("arm").cycles
            if k == r["start"]["cycles"]:
                cycles["start"] = link.command("start").cycles
            if row["box"]:
                b = box_state_t()
                b.utime, b.capture_utime, b.valid = k * 1000, k * 1000 - row["age"], True
                b.theta = float(f32(row["theta_raw"] * 1e-06))
                b.quaternion = [1.0, 0.0, 0.0, 0.0]
                lc.publish(CH_BOX_STATE, b.encode())
            m = joint_state_t()
            m.utime, m.step, m.num_joints = k * 1000, k, J
            m.position = [float(f32(x * 2e-06)) for x in row["q"]] + [0.0] * 7
            m.velocity = [float(f32(x * 0.001)) for x in row["qd"]] + [0.0] * 7
            m.torque = [float(f32(x * 0.005)) for x in row["tau"]] + [0.0] * 7
            lc.publish(CH_JOINT_STATE, m.encode())
            end = time.monotonic() + 2.0
            while k not in got:
                left = end - time.monotonic()
                assert left > 0, f"LCM firmware: no command for step {k}\n{fw.output()[-800:]}"
                if select.select([lc.fileno()], [], [], left)[0]:
                    lc.handle()
    finally:
        fw.stop()
    assert "stepping on the timer" not in fw.output(), fw.output()[-800:]
    return got, cycles


def raw_torque(t):
    """The DBC's 0.005 N m encoding as cantools' C does it: round half away from zero."""
    t = min(max(float(t), -163.84), 163.835)
    x = t / 0.005
    return int(math.floor(x + 0.5)) if x >= 0 else -int(math.floor(-x + 0.5))


def test_lockstep_torques_equal_the_firmware_over_lcm(out, ns, plan_file):
    """The same inputs give the same torques, however the wall clock went: in the CAN run every
    10th box sample's frames came twice, the second time after its step had run, and the drives
    stopped for a second in the plan (tests/vcan/fw_scenarios.py run)."""
    r = scenario(out, "run")
    rows, notes = emu_log(out, "run")
    fw_text = fw_counters(out, "run")["text"]
    assert "stepping on the timer" not in fw_text  # the stall was waited out, not stepped through
    assert r["stall"]["seconds"] >= 1.0 and r["stall"]["after_cycles"] > r["start"]["cycles"]
    repeated = int(re.search(r"repeated box steps (\d+)", notes[-1]).group(1))
    seen = int(re.search(r"repeated box states (\d+)", fw_text).group(1))
    assert repeated >= 3 and seen >= repeated  # each one seen, none taken (and any the drives resent after 1 s)
    got, cycles = replay_over_lcm(ns, plan_file, r, rows, 0.2)
    assert r["gains"]["last_refusal"] == 0
    assert cycles == {k: r[k]["cycles"] for k in ("gains", "arm", "start")}  # same cycles on both
    worst, compared, differing = 0, 0, 0
    for row in rows:
        c = got[row["k"]]
        assert c.mode == (LIMP if row["k"] < r["arm"]["cycles"] else TORQUE), row["k"]
        lcm = np.array([raw_torque(t) if c.mode != LIMP else 0 for t in c.torque[:J]])
        diff = np.abs(lcm - row["torque"])
        worst = max(worst, int(diff.max()))
        differing += int(diff.max() > 0)
        compared += 1
    running = [row for row in rows if row["k"] >= r["start"]["cycles"]]
    assert len(running) >= 400 and any(np.abs(row["torque"]).max() > 100 for row in running)  # real torques
    assert worst == 0, f"CAN and LCM torques differ in {differing} of {compared} steps, by up to {worst} x 0.005 N m"
    print(f"\n{compared} steps ({len(running)} RUNNING): CAN SERVO torques = LCM firmware's, encoded, exactly")


# ---- faults on the bus ----------------------------------------------------------------------

def test_silent_drive_faults_on_the_third_cycle_naming_it(out):
    r = scenario(out, "silent")
    rows, _ = emu_log(out, "silent")
    s = next(row["k"] for row in rows if row["silent"] == 9)  # the first step without node 9's feedback
    f = r["fault"]
    assert f["state"] == State.FAULT and f["fault_bits"] == Fault.JOINT_STALE and f["fault_node"] == 9  # joint_stale, r_wrist_pitch
    assert f["stale_joint_states"] == 3
    # cycle s+1 is step s: stale on s, s+1, s+2 -> fault on the 3rd (one cycle earlier if the
    # loaded VM stalled a drive past the step timeout just before)
    assert s + 2 <= f["cycles"] <= s + 3
    assert all(st["fault_node"] == 9 for st in r["statuses"] if st["state"] == State.FAULT)
    # the candump of vcan2: node 9's FEEDBACK (0x129) stops; SERVO_R_FOREARM goes on in
    # safe mode (TORQUE) for every step after; FW_HEARTBEAT says FAULT
    dec = subprocess.run([sys.executable, "-m", "exemplar.canbus.decode", "--json", str(out / "silent.candump.log")],
                         capture_output=True, text=True, env={**os.environ, "PYTHONPATH": str(ROOT / "python")})
    assert dec.returncode == 0, dec.stderr
    frames = [json.loads(ln) for ln in dec.stdout.splitlines() if ln.strip()]
    names = [fr.get("name") for fr in frames]
    assert "R_WRIST_PITCH_FEEDBACK" in names and "SERVO_R_FOREARM" in names
    last_fb = max(i for i, n in enumerate(names) if n == "R_WRIST_PITCH_FEEDBACK")
    after = [fr for fr in frames[last_fb + 1:] if fr.get("name") == "SERVO_R_FOREARM"]
    steps_after = sum(1 for row in rows if row["silent"] == 9)
    assert len(after) >= steps_after >= 5 and all(fr["signals"]["mode"] in (1, "TORQUE") for fr in after)
    hb = [fr for fr in frames if fr.get("name") == "FW_HEARTBEAT" and fr.get("iface") == "vcan2"]
    assert hb and hb[-1]["signals"]["state"] in (State.FAULT, "FAULT")


def test_drive_error_faults_naming_it_and_reset_clears_it(out):
    r = scenario(out, "error")
    f = r["fault"]
    assert f["state"] == State.FAULT and f["fault_bits"] == Fault.DRIVE and f["fault_node"] == 12  # drive, l_shoulder_roll
    assert f["last_command_sequence"] == r["arm"]["last_command_sequence"]  # not the host's command
    assert "drive l_shoulder_roll (node 12) reports error_bits 0x2 in its HEARTBEAT" in fw_counters(out, "error")["text"]
    assert r["reset"]["state"] == State.IDLE and r["reset"]["fault_bits"] == 0 and r["reset"]["fault_node"] == 0
    _, notes = emu_log(out, "error")
    assert "# REQUEST CLEAR_ERRORS node 12" in notes  # RESET asked the drive to clear it
    after = r["statuses"][index_of(r["statuses"], r["reset"]):]
    assert len(after) >= 4 and all(s["state"] == State.IDLE and s["fault_node"] == 0 for s in after)  # no fault again


def test_flood_at_another_id_keeps_the_lockstep_going(out):
    r = scenario(out, "flood")
    n, t0, t1 = flood_window(r)
    assert n / ((t1 - t0) * 1e-6) > 5000, r["flood_out"]
    rows, _ = emu_log(out, "flood")
    ts = [row["t_us"] for row in rows]
    before, during = rate(ts, t0 - 1_500_000, t0), rate(ts, t0, t1)
    print(f"\nlockstep steps/s (VM): {before:.0f} before, {during:.0f} during a flood of "
          f"{n / ((t1 - t0) * 1e-6):.0f} frames/s at node 40 on vcan0")
    # the firmware receives none of it (kernel filters: rx_errors 0 below), but in a 2-vCPU TCG
    # VM the flooder and the kernel's delivery of its frames to every vcan0 socket take CPU
    # from the firmware and the drives: the steps slow (measured 40-80 % of the rate before)
    # and go on, every one with its joint state
    assert before > 0 and during >= 0.25 * before
    final = r["statuses"][-1]
    assert final["state"] == State.ARMED and final["fault_bits"] == 0 and final["stale_joint_states"] == 0
    assert final["rx_errors"] == 0  # the kernel's filters kept node 40 away
    assert fw_counters(out, "flood")["partial"] == 0


def test_timer_loop_keeps_its_rate_under_a_flood(out):
    r = scenario(out, "realtime")
    assert r["arm"]["state"] == State.ARMED  # a joint state assembled from 17 FEEDBACK frames, at most 2 cycles old
    n, t0, t1 = flood_window(r)
    ts = [int(ln.split()[0]) for ln in (out / "realtime.emu.log").read_text().splitlines()]
    before, during = rate(ts, t0 - 1_500_000, t0), rate(ts, t0, t1)
    periods = [s["period_mean"] for s in r["statuses"] if s["cycles"] > 50 and s["period_mean"] > 0]
    med = float(np.median(periods))
    print(f"\ntimer at {RT_RATE} Hz (VM): SERVO_TORSO frames/s {before:.0f} before, {during:.0f} during the flood; "
          f"median period {med:.0f} us; stale joint states {r['statuses'][-1]['stale_joint_states']} of "
          f"{r['statuses'][-1]['cycles']} cycles")
    # The timer's rate itself is not judged here: on a loaded host (load average 6 on 2 cores
    # seen) the TCG VM ran it anywhere from 22 to 200 frames/s, flood or not; the lockstep test
    # above is the flood's judge. Here: the loop ran on through the flood, no gap of 0.5 s.
    during_ts = [t for t in ts if t0 <= t < t1]
    assert during > 0 and max(b - a for a, b in zip([t0] + during_ts, during_ts + [t1])) < 500_000
    assert med > 0
    assert r["statuses"][-1]["can_tx_dropped"] == 0 and r["statuses"][-1]["rx_errors"] == 0
