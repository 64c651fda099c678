"""exemplar-sim --transport can on real (virtual) CAN FD buses (issue 7, simulator side).

tests/vcan/run.sh --buses 5 boots one VM (or one network namespace where the
kernel has vcan) for this module and runs tests/sim/can_vcan_runs.sh in it: the
simulator against a small C stand-in for the firmware (exemplar-sim-can-standin:
a PD hold of the first posture that answers every FEEDBACK round with the five
SERVO frames), each run under `candump -l`. The tests decode the candump logs
with the DBC and compare with the simulator's --log-truth file:
  lockstep  0.6 s: feedback seq = step, positions = truth within quantisation,
            heartbeats every 10 steps, BOX_STATE at 60 Hz, bus r_forearm muted
            by the stand-in for steps 300..329 (watchdog), drive_error:8:2@0.2
            cleared by REQUEST CLEAR_ERRORS, bad_frames@0.25, drive_silent:17@0.45,
            a bad SERVO_TORSO and an unknown id from the stand-in
  realtime  0.25 s at the simulator's own clock, bus r_shoulder muted at steps 80..139
Load tolerated: the lockstep run waits for frames (up to 3 steps late beside the 33 the
faults make); the real-time run needs 80 % of the heartbeats and 95 % of the steps in
the log, and the other buses limp for less than half the muted bus's steps; run.sh's
--timeout-s 200 bounds the boot. It asks run.sh for --realtime (not UML's one CPU).
Seen passing beside one CPU hog per core (make test-can-hog, tests/vcan/README.md).
Never skipped: if vcan cannot be had the fixture fails with run.sh's reason.
Under QEMU/TCG the simulator manages only ~70-100 steps/s (ODE's floating point
is emulated), so the real-time run checks the watchdog in steps, not in ms."""
import json
import math
import pathlib
import re
import subprocess
import sys

import pytest

from exemplar.paths import BIN

pytestmark = pytest.mark.vm  # the CAN tier: vcan, or Debian's kernel under QEMU (make test-all)

ROOT = pathlib.Path(__file__).resolve().parents[2]
RUN = ROOT / "tests" / "vcan" / "run.sh"
RUNS = ROOT / "tests" / "sim" / "can_vcan_runs.sh"
SIM = BIN / "exemplar-sim"
STANDIN = BIN / "exemplar-sim-can-standin"
sys.path.insert(0, str(ROOT / "python"))
from exemplar.canbus.decode import decode_file  # noqa: E402
from exemplar.canbus.layout import Layout  # noqa: E402

LAY = Layout.default()  # the id rule (node_of, cmd_of) and the command ids of can/exemplar.dbc

J = 17
ENC = 2 * math.pi / 65536  # the encoder model's position resolution
FORE, SHOULDER = [7, 8, 9, 10], [4, 5, 6]  # drive nodes of r_forearm, r_shoulder


@pytest.fixture(scope="module")
def out(tmp_path_factory):
    for b in (SIM, STANDIN):
        if not b.is_file():
            pytest.fail(f"{b} is missing: build with `make` first", pytrace=False)
    d = tmp_path_factory.mktemp("simcan")
    # --realtime: the real-time run needs more than UML's one CPU (tests/vcan/README.md)
    r = subprocess.run([str(RUN), "--buses", "5", "--realtime", "--rw", str(d), "--timeout-s", "200", "--", str(RUNS), str(d)],
                       capture_output=True, text=True, timeout=260)
    (d / "run.log").write_text(r.stdout + r.stderr)
    if r.returncode != 0:
        pytest.fail(f"tests/vcan/run.sh can_vcan_runs.sh exited {r.returncode}:\n{r.stdout}\n{r.stderr}", pytrace=False)
    return d


class Run:
    """One run's frames (decoded), per node FEEDBACK by step, heartbeats, truth."""

    def __init__(self, d):
        self.dir = d
        logs = sorted(d.glob("candump-*.log"))
        assert len(logs) == 1, logs
        self.log = logs[0]
        self.frames, self.counts = decode_file(self.log)
        self.err = (d / "sim.err").read_text()
        self.standin = json.loads((d / "standin.json").read_text())
        self.run = json.loads((d / "run.json").read_text())
        self.feedback = {n: {} for n in range(1, J + 1)}  # node -> step -> signals (first time seen)
        self.hb = {n: [] for n in range(1, J + 1)}        # node -> [(step of the next FEEDBACK, signals, ts)]
        self.order = []                                   # (kind, node, step, signals, frame)
        last_step = {n: -1 for n in range(1, J + 1)}
        pending_hb = {n: [] for n in range(1, J + 1)}
        for fr in self.frames:
            name = fr.get("name", "")
            node = LAY.node_of(fr["id"])
            if name.endswith("_FEEDBACK") and "signals" in fr:
                s = fr["signals"]
                prev = last_step[node]
                step = prev + ((s["seq"] - prev) % 256) if prev >= 0 else s["seq"]
                if step == prev:  # a republish while waiting for the first command
                    continue
                last_step[node] = step
                self.feedback[node][step] = {**s, "ts": fr["ts"]}
                for h in pending_hb[node]:
                    self.hb[node].append((step, h["signals"], h["ts"]))
                pending_hb[node] = []
            elif name.endswith("_HEARTBEAT") and name not in ("VISION_HEARTBEAT", "FW_HEARTBEAT") and "signals" in fr:
                pending_hb[node].append(fr)

    def truth(self):
        import lcm
        from exemplar_lcm.exemplar import sim_truth_t
        out = {}
        for ev in lcm.EventLog(str(self.dir / "truth.lcm"), "r"):
            m = sim_truth_t.decode(ev.data)
            out[m.step] = m
        return out

    def named(self, name):
        return [f for f in self.frames if f.get("name") == name]


@pytest.fixture(scope="module")
def lock(out):
    return Run(out / "lockstep")


@pytest.fixture(scope="module")
def rt(out):
    return Run(out / "realtime")


def test_both_runs_end_cleanly(lock, rt):
    for r in (lock, rt):
        assert r.run["sim_rc"] == 0 and r.run["standin_rc"] == 0, r.err
        assert r.counts["error_frames"] == 0 and r.counts["wrong_bus"] == 0
    assert "done: 600 steps (0.600 s simulated, 600 under command)" in lock.err, lock.err
    assert "0 limp episodes" in lock.err
    assert "done: 250 steps (0.250 s simulated, 250 under command)" in rt.err, rt.err
    print(f"\nwall: lockstep {lock.run['wall']:.1f} s for 0.6 s simulated, real time {rt.run['wall']:.1f} s for 0.25 s")


def test_lockstep_feedback_counts_steps_and_matches_the_truth(lock):
    truth = lock.truth()
    assert sorted(truth) == list(range(601))
    for node in range(1, J + 1):
        steps = sorted(lock.feedback[node])
        want = list(range(450)) if node == 17 else list(range(601))  # node 17 silent from step 450
        assert steps == want, (node, steps[:5], steps[-5:])
        j = node - 1
        worst = max(abs(lock.feedback[node][k]["position"] - truth[k].joint_position[j]) for k in steps)
        assert worst <= ENC / 2 + 1.5e-6, (node, worst)
        worst_v = max(abs(lock.feedback[node][k]["velocity"] - truth[k].joint_velocity[j]) for k in steps)
        assert worst_v <= 1.0e-3 + 1e-6, (node, worst_v)
        # measured torque = the torque applied in the step that ended there
        worst_t = max(abs(lock.feedback[node][k]["torque"] - truth[k].joint_torque[j]) for k in steps)
        assert worst_t <= 0.0025 + 1e-4, (node, worst_t)


def test_lockstep_every_step_waits_for_the_five_servo_frames(lock):
    m = re.search(r"can: (\d+) SERVO frames, (\d+) stale, (\d+) late-bus steps", lock.err)
    assert m, lock.err
    # 600 steps x 5 buses, less bus r_forearm's 30 muted rounds and bus l_forearm's 3 rounds the
    # stand-in waited for the silent node 17 (then dead to it); those 33 steps went on after the
    # bus grace (40 ms in this run) without that bus. Under TCG a stalled process could make a frame
    # late (then stale).
    late, stale = int(m.group(3)), int(m.group(2))
    assert 33 <= late <= 36 and int(m.group(1)) + stale == 600 * 5 - 33, m.group(0)
    servo = [f for f in lock.frames if f.get("name", "").startswith("SERVO_") and "signals" in f]
    assert all(f["signals"]["mode"] == "TORQUE" for f in servo)


def test_lockstep_drive_watchdog_trips_in_5_steps_and_clears(lock):
    assert "bus r_forearm (vcan2): no SERVO frame for 5 steps at step 304" in lock.err, lock.err
    assert "bus r_forearm: SERVO frames again at step 330: watchdog cleared" in lock.err
    for node in (7, 9, 10):  # node 8 is in error at the time (drive_error)
        fb = lock.feedback[node]
        limp = [k for k in range(290, 345) if fb[k]["limp"]]
        # steps 300..304 held the last torque; the step from 304 to 305 was limp
        assert limp == list(range(305, 331)), (node, limp)
        hbs = {step: s for step, s, _ in lock.hb[node]}
        for k in (310, 320, 330):
            assert hbs[k]["watchdog"] == 1 and hbs[k]["state"] == "LIMP", (node, k, hbs[k])
        for k in (300, 340):
            assert hbs[k]["watchdog"] == 0 and hbs[k]["state"] == "ACTIVE", (node, k, hbs[k])
    for node in SHOULDER:  # another bus: untouched
        assert not any(lock.feedback[node][k]["limp"] for k in range(1, 601))


def test_lockstep_heartbeats_every_10_steps(lock):
    for node in range(1, J + 1):
        hb = lock.hb[node]
        steps = [s for s, _, _ in hb if s > 0]
        last = 440 if node == 17 else 600
        assert steps == list(range(10, last + 1, 10)), (node, steps[:5], steps[-3:])
        counters = [sig["counter"] for _, sig, _ in hb]
        assert all((b - a) % 256 == 1 for a, b in zip(counters, counters[1:])), node
        # last_seq: the SERVO seq applied in the step before (held at 299 while r_forearm was muted)
        held = {(n, k): 299 % 256 for n in FORE for k in (310, 320, 330)}
        ok = [sig["last_seq"] == held.get((node, s), (s - 1) % 256) for s, sig, _ in hb if s > 0]
        assert sum(ok) >= len(ok) - 1, (node, ok)  # one late step under TCG allowed
    vis = lock.named("VISION_HEARTBEAT")
    assert len(vis) >= 60 and all(f["signals"]["state"] == "TRACKING" for f in vis)


# In real time under TCG candump itself can miss frames (its process is
# descheduled while the simulator sends; measured: a FEEDBACK of one step, the
# heartbeats of steps 70-100, in 2 of 5 full-suite runs), so the real-time
# checks below judge what the log holds, and require most of it to be there.
def test_realtime_heartbeats_every_10_steps(rt):
    for node in range(1, J + 1):
        steps = [s for s, _, _ in rt.hb[node] if s > 0]
        assert steps and all(s % 10 == 0 for s in steps), (node, steps)  # never off the 10-step beat
        assert len(steps) >= 0.8 * 25, (node, steps)  # of the 25 beats in 250 steps
    ts = [t for _, _, t in rt.hb[1]]
    gaps = [b - a for a, b in zip(ts[1:], ts[2:])]
    print(f"\nreal-time heartbeat interval (wall, this machine): mean {1e3 * sum(gaps) / len(gaps):.1f} ms "
          f"= 10 simulated steps at the simulator's speed here")


def test_vision_box_state_at_60_hz_with_20_ms_capture_age(lock):
    boxes = lock.named("BOX_STATE")
    # captures at n/60 s, sent 20 ms later, up to step 600: n/60 + 0.020 <= 0.600
    assert len(boxes) == math.floor((0.600 - 0.020) * 60 + 1e-9) + 1
    assert [f["signals"]["seq"] for f in boxes] == list(range(len(boxes)))
    for f in boxes:
        s = f["signals"]
        assert s["valid"] == 1 and s["capture_age"] == pytest.approx(0.020, abs=1e-6)
    truth = lock.truth()
    # the step each BOX_STATE went out in: the next FEEDBACK of node 1 after it in the log
    idx = {id(f): i for i, f in enumerate(lock.frames)}
    steps = []
    for f in boxes:
        i = idx[id(f)]
        nxt = next(g for g in lock.frames[i:] if g.get("name") == "WAIST_YAW_FEEDBACK")
        steps.append([k for k, v in lock.feedback[1].items() if v["ts"] == nxt["ts"]][0])
    assert [b - a for a, b in zip(steps, steps[1:])] and all(d in (16, 17) for d in (b - a for a, b in zip(steps, steps[1:])))
    for f, k in zip(boxes, steps):
        p = truth[k - 20].box_pivot
        s = f["signals"]
        assert math.dist((s["position_x"], s["position_y"], s["position_z"]), p) < 0.006  # 1 mm noise per axis


def test_fault_drive_error_latches_until_clear_errors(lock):
    fb = lock.feedback[8]
    err = [k for k in range(601) if fb[k]["error"]]
    assert err[0] == 200 and err == list(range(200, err[-1] + 1)) and 350 <= err[-1] <= 352, (err[:3], err[-3:])
    assert all(fb[k]["limp"] for k in err)
    hbs = {s: sig for s, sig, _ in lock.hb[8]}
    assert hbs[200]["state"] == "ERROR" and hbs[200]["error_bits"] == 4 and hbs[340]["error_bits"] == 4
    assert hbs[360]["state"] == "ACTIVE" and hbs[360]["error_bits"] == 0
    assert "REQUEST CLEAR_ERRORS: r_wrist_yaw (node 8) errors cleared" in lock.err
    truth = lock.truth()
    assert all(truth[k].joint_torque[7] == 0 for k in range(201, 350))


def test_fault_bad_frames_are_counted_and_ignored(lock):
    # the simulator's bad_frames@0.25: per bus a 5-byte FEEDBACK and an id of the unused cmd (all cmd bits);
    # the stand-in's: a 5-byte SERVO_TORSO and the unknown id 0x006
    assert lock.counts["bad_length"] == 5 + 1 and lock.counts["unknown"] == 5 + 1, lock.counts
    bad = [f for f in lock.frames
           if f.get("problem", "").startswith("bad length") and LAY.cmd_of(f["id"]) == LAY.cmds["FEEDBACK"]]
    assert sorted(LAY.node_of(f["id"]) for f in bad) == [1, 4, 7, 11, 14]
    assert "1 bad length, 1 unknown id, 0 wrong bus, 0 bad value" in lock.err
    assert "ignoring a CAN frame with a bad length (id 0x1, 5 bytes) on vcan0" in lock.err


def test_fault_drive_silent_stops_the_node(lock):
    assert max(lock.feedback[17]) == 449
    assert all(s < 450 for s, _, _ in lock.hb[17])
    events = [e for e in lock.standin["events"] if e["node"] == 17]
    assert events == [{"node": 17, "round": 452, "alive": 0}], lock.standin  # missed 450, 451, 452: dead
    truth = lock.truth()
    assert all(truth[k].joint_torque[16] == 0 for k in range(451, 601))


def test_realtime_watchdog_on_a_muted_bus(rt):
    assert re.search(r"bus r_shoulder \(vcan1\): no SERVO frame for 5 steps at step \d+", rt.err), rt.err
    assert "bus r_shoulder: SERVO frames again at step" in rt.err
    servo = [f["ts"] for f in rt.named("SERVO_R_SHOULDER")]
    gap = max(range(1, len(servo)), key=lambda i: servo[i] - servo[i - 1])
    t_stop, t_resume = servo[gap - 1], servo[gap]
    for node in SHOULDER:
        fb = rt.feedback[node]
        after = [k for k in sorted(fb) if fb[k]["ts"] > t_stop]
        first_limp = next(k for k in after if fb[k]["limp"])
        # the last frame is applied in the step after after[0]; 5 steps without one trip the watchdog
        assert first_limp - after[0] <= 6, (node, after[0], first_limp)
        back = [k for k in sorted(fb) if fb[k]["ts"] > t_resume]
        assert not fb[back[1]]["limp"], node
        assert any(sig["watchdog"] == 1 and sig["state"] == "LIMP" for _, sig, t in rt.hb[node] if t_stop < t < t_resume)
    fb0 = rt.feedback[SHOULDER[0]]
    muted = [k for k in range(1, 251) if k in fb0 and fb0[k]["limp"]]
    for node in FORE:  # another bus: limp only if the whole loop stalled (real time under TCG), far less
        assert sum(rt.feedback[node][k]["limp"] for k in range(1, 251) if k in rt.feedback[node]) < len(muted) / 2, node
    seqs = sorted(rt.feedback[1])
    assert set(seqs) <= set(range(251)) and len(seqs) >= 0.95 * 251, len(seqs)  # (candump may miss a few)


def test_candump_log_decodes_with_can_decode(lock):
    r = subprocess.run([sys.executable, "-m", "exemplar.canbus.decode", str(lock.log)], capture_output=True, text=True,
                       cwd=ROOT / "python")
    assert r.returncode == 0, r.stderr
    m = re.search(r"(\d+) frames: (\d+) decoded, 6 unknown id, 6 bad length, 0 on a wrong bus, 0 error frames", r.stderr)
    assert m and int(m.group(1)) == int(m.group(2)) + 12, r.stderr
    assert sum(" WAIST_YAW_FEEDBACK " in ln for ln in r.stdout.splitlines()) >= 601
