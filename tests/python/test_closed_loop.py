"""Hardware-in-the-loop style tests of the closed loop over LCM (issue 6): the
real planner, firmware and simulator as processes, LCM multicast on loopback
inside private network namespaces (exemplar.run makes one per run), success
judged from the simulator's ground truth (exemplar.run.success).

- success on the shipped targets (the example box, taller, wider, heavier, the
  pentagonal prism, mu_hand 0.35, and the 0.30 x 0.52 m box);
- robustness: 10 seeded trials per family (box offset and yaw, vision noise,
  friction 20 % low), at least 9 succeed;
- faults: joint states stop halfway, vision stops, a corrupt plan upload;
- one real-time run (firmware on its 1 kHz timer, simulator in real time).
(An infeasible target is refused before anything starts: test_run_orchestrator.py.)
"""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from exemplar.formats.fw_codes import Mode, Upload
from exemplar.paths import BIN
from exemplar.run.fw_upload import FAULT_BITS, FirmwareLink, FirmwareProcess, STATE_IDS

TARGETS = ["box-example", "box-30x52", "box-tall", "box-wide", "box-heavy", "prism-pentagon", "box-slippery-hands"]
SAFE, TORQUE = Mode.SAFE, Mode.TORQUE


def run(repo_root, target, out, *extra, timeout=240):
    r = subprocess.run([sys.executable, "-m", "exemplar.run", str(repo_root / "data/demonstration.json"),
                        str(repo_root / "data/targets" / f"{target}.json"), "--out", str(out), "--no-plots", *extra],
                       capture_output=True, text=True, timeout=timeout)
    result = json.loads((out / "result.json").read_text()) if (out / "result.json").exists() else None
    return r, result


def failed(result):
    return {k: c for k, c in result["checks"].items() if not c["ok"]}


def read_log(path):
    import lcm
    from exemplar_lcm.exemplar import fw_status_t, joint_command_t, joint_state_t, box_state_t

    types = {"EXEMPLAR_FW_STATUS": fw_status_t, "EXEMPLAR_JOINT_COMMAND": joint_command_t,
             "EXEMPLAR_JOINT_STATE": joint_state_t, "EXEMPLAR_BOX_STATE": box_state_t}
    out = {k: [] for k in types}
    for ev in lcm.EventLog(str(path), "r"):
        if ev.channel in types:
            out[ev.channel].append(types[ev.channel].decode(ev.data))
    return out


# A lockstep run reproduces (issue 13: clock grants, test_reproducibility.py), so one
# run per target says it all: no retries that would hide a failure that comes back.
@pytest.mark.parametrize("target", TARGETS)
def test_the_task_succeeds(repo_root, tmp_path, target):
    r, result = run(repo_root, target, tmp_path / target)
    assert r.returncode == 0 and result and result["success"], \
        f"{target}: exit {r.returncode}, failed {failed(result) if result else r.stderr[-800:]}"
    checks = result["checks"]
    assert checks["final angle"]["value"] <= 3.0 and checks["hand slip"]["value"] <= 0.01
    assert result["final_state"] == "DONE"


# offset and vision are in the slow tier: the fast tier's seeded campaign
# (test_campaign.py) runs 20 objects with up to 8 cm / 10 deg of placement error
# and vision noise; friction 20 % low is only here.
SLOW = pytest.mark.slow


@pytest.mark.parametrize("family", [pytest.param("offset", marks=SLOW), pytest.param("vision", marks=SLOW), "friction"])
def test_robustness_nine_of_ten_seeded_trials(repo_root, tmp_path, family):
    r = subprocess.run([sys.executable, "-m", "exemplar.run.trials", str(repo_root / "data/demonstration.json"),
                        str(repo_root / "data/targets/box-30x52.json"), "--family", family, "--trials", "10",
                        "--need", "9", "--jobs", "2", "--out", str(tmp_path)], capture_output=True, text=True, timeout=600)
    print(r.stdout)
    summary = json.loads((tmp_path / family / "trials.json").read_text())
    assert summary["trials"] == 10 and len(summary["results"]) == 10
    assert r.returncode == 0 and summary["succeeded"] >= 9, r.stdout + r.stderr[-500:]
    if family == "offset":  # the perturbations really were there: up to 2 cm and 3 deg
        boxes = [json.loads((tmp_path / family / f"trial-{i:02d}" / "scenario.json").read_text())["box"] for i in range(10)]
        assert max(abs(b["offset_along"]) for b in boxes) > 0.01 and max(abs(b["yaw"]) for b in boxes) > 0.02


def test_joint_states_stopping_halfway_put_the_firmware_in_safe_mode_within_3_cycles(repo_root, tmp_path):
    # The simulator cuts its joint_state_t at 4.2 s of simulated time: START
    # comes at 2-3.5 s (vision, planning, the 1 s approach), so mid-plan. The
    # firmware, in lockstep, steps on its own timer 50 ms after the last one.
    # Load it tolerates: one busy process per core (--cpu-hog: 3 of 3 passed,
    # 2026-12-18). Beside that and a 2-job closed-loop campaign as well it once
    # faulted on torque_limit (0x4) instead; a 50 ms wall-clock stall before the
    # cut (the firmware then steps on its timer early, on a stale state) would
    # explain it, but it did not recur, so that is not confirmed.
    out = tmp_path / "cut"
    r, result = run(repo_root, "box-30x52", out, "--lockstep-timeout-s", "0.05", "--sim-arg=--stop-joint-state-at-s",
                    "--sim-arg=4.2", "--settle-s", "1.0")
    log = read_log(out / "run.lcm")
    states = log["EXEMPLAR_JOINT_STATE"]
    last = max(m.step for m in states)
    statuses = log["EXEMPLAR_FW_STATUS"]
    fault = next(s for s in statuses if s.state == STATE_IDS["FAULT"])
    assert fault.fault_bits == FAULT_BITS["joint_stale"], f"fault bits 0x{fault.fault_bits:x}"
    assert 0 < fault.plan_time < 3.0, "the cut should come while the plan runs"
    # Commands after the last joint state: the timer-stepped cycles; SAFE from the 3rd stale one at the latest.
    after = [c for c in log["EXEMPLAR_JOINT_COMMAND"] if c.utime > states[-1].utime]
    first_safe = next(i for i, c in enumerate(after) if c.mode == SAFE)
    assert first_safe <= 3, f"{first_safe} non-safe commands after the last joint state (step {last})"
    assert all(c.mode == SAFE for c in after[first_safe:]), "safe mode must latch"
    assert "joint_stale" in (out / next(p.name for p in out.glob("exemplar-fw-*.log"))).read_text() or \
        fault.fault_bits == FAULT_BITS["joint_stale"]
    assert r.returncode == 1 and not result["success"] and "firmware faults" in failed(result)


def test_vision_stopping_makes_the_firmware_hold(repo_root, tmp_path):
    out = tmp_path / "blind"
    r, result = run(repo_root, "box-30x52", out, "--sim-arg=--stop-vision-at-s", "--sim-arg=4.2", "--settle-s", "1.0")
    log = read_log(out / "run.lcm")
    last_box = max(m.utime for m in log["EXEMPLAR_BOX_STATE"])
    assert last_box <= 4.2e6 + 20_000, "vision went on after the cut"
    fault = next(s for s in log["EXEMPLAR_FW_STATUS"] if s.state == STATE_IDS["FAULT"])
    assert fault.fault_bits == FAULT_BITS["box_stale"]
    cmds = log["EXEMPLAR_JOINT_COMMAND"]
    first_safe = next(c for c in cmds if c.mode == SAFE)
    # box_stale: the newest sample older than 100 ms (its capture, 20 ms before its publication)
    assert 0.080e6 <= first_safe.utime - last_box <= 0.130e6, first_safe.utime - last_box
    # the firmware holds: every later command is SAFE (position hold with damping, ramping down)
    assert all(c.mode == SAFE for c in cmds if c.utime >= first_safe.utime)
    assert r.returncode == 1 and "firmware faults" in failed(result)


def test_a_corrupt_plan_upload_is_never_armed(repo_root, tmp_path, ns):
    """The real firmware and simulator and lcm-logger; one byte of the plan flipped in flight."""
    from exemplar.procs.netns import lcm_tool
    from exemplar.procs.process import stop_processes

    out = tmp_path / "corrupt"
    out.mkdir()
    plan = out / "plan.bin"
    subprocess.run([str(BIN / "exemplar-plan"), "plan", str(repo_root / "data/demonstration.json"),
                    str(repo_root / "data/targets/box-30x52.json"), "-o", str(plan)], check=True, capture_output=True)
    good = plan.read_bytes()
    bad = bytearray(good)
    bad[len(bad) // 2] ^= 0x10
    logger = ns.popen([lcm_tool("lcm-logger"), "--lcm-url", ns.url, "-f", str(out / "run.lcm")],
                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    fw = FirmwareProcess(BIN / "exemplar-fw", ["--transport", "lcm", "--lcm-url", ns.url, "--lockstep",
                                                              "--quiet"], ns=ns, log_dir=out)
    lc = ns.lcm()
    with ns.entered():
        link = FirmwareLink(lc)
    link.wait_alive(5)
    sim = ns.popen([str(BIN / "exemplar-sim"), "--lcm-url", ns.url, "--plan", str(plan), "--lockstep",
                    "--brakes", "--duration-s", "1.0"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        link.wait_status(lambda s: s.joint_state_step >= 0, 5, "the first joint state")
        ack = link.upload(bytes(bad), check=False)
        assert ack.status != Upload.COMPLETE, "a corrupt plan was accepted as COMPLETE"
        load = link.command("load", check=False)
        arm = link.command("arm", check=False)
        assert load.state != STATE_IDS["LOADED"] and arm.state not in (STATE_IDS["ARMED"], STATE_IDS["RUNNING"])
        sim.wait(timeout=60)
    finally:
        stop_processes([sim, logger])
        fw.stop()
    log = read_log(out / "run.lcm")
    assert log["EXEMPLAR_JOINT_COMMAND"], "the loop ran"
    assert all(c.mode != TORQUE for c in log["EXEMPLAR_JOINT_COMMAND"]), "a drive was given torque"
    assert all(s.state not in (STATE_IDS["ARMED"], STATE_IDS["RUNNING"]) for s in log["EXEMPLAR_FW_STATUS"])
    assert any(s.last_refusal != 0 for s in log["EXEMPLAR_FW_STATUS"]), "the refusals show in the status"


# Real time with the firmware's default stale limit (3 cycles), as a user runs it: the
# firmware and the simulator share one CPU (exemplar.run --rt-cpu auto; docs/realtime.md).
# Load tolerated: measured beside one spinning process per core plus compile jobs (load
# average 8 on 2 vCPUs): 10 of 10 runs succeeded. Not tolerated: another process pinned to the
# real-time CPU (4 of 50 runs faulted joint_stale, docs/realtime.md); since the host leaves that
# CPU to the pair (2026-12-25), 16 of 16 runs beside one spinning process per core and 5 of 5
# of this test beside a 2-job campaign succeeded.


def test_real_time_run_succeeds_and_reports_its_timing(repo_root, tmp_path):
    r, result = run(repo_root, "box-30x52", tmp_path / "rt", "--realtime")
    timing = result["timing"] if result else {}
    print(f"real-time run: {timing}")  # the numbers go to make bench too
    # A failure here says what the run saw: its log's tail, and the simulator's own account.
    sim_log = (tmp_path / "rt" / "sim.log").read_text()[-600:] if (tmp_path / "rt" / "sim.log").exists() else ""
    assert r.returncode == 0 and result["success"], \
        f"{failed(result) if result else ''}\n--- exemplar.run:\n{r.stderr[-1500:]}\n--- sim.log:\n{sim_log}"
    assert timing["cycles"] > 3000 and np.isfinite(timing["period_max_error_us_median"])
