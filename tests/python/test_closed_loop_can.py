"""The closed loop over CAN (issue 7): the success test of the LCM closed loop
(test_closed_loop.py) with the firmware and the simulator on SocketCAN, on the
example box and the 0.30 x 0.52 m box, with the same success criteria.

Under user-mode Linux (tests/vcan/run.sh's way here: one CPU per guest) each
target gets its own boot with five buses, both boots at once; under QEMU (two
vCPUs) or in a network namespace one boot with ten buses runs both at once. Each
run is `python -m exemplar.run DEMO TARGET --transport can` (python/exemplar/run/can_link.py)
on its own five buses: the real exemplar-fw --transport can --lockstep, the
real exemplar-sim --transport can --lockstep --brakes playing the 17 drives and
the vision node, the host measuring the box from BOX_STATE frames, uploading
the plan by the CAN block transfer and commanding by FW_COMMAND / FW_STATUS, a
candump log of the five buses. The tests judge result.json (the simulator's
truth, exemplar.run.success) and decode the candump logs on the host with
exemplar.canbus.decode (Python under TCG decodes ~1000 frames/s; a run has ~160 000).

Then, in the (first) boot, a short run twice at once, each on its own five buses, each
the other's load (REPEAT_ARGS: the box perceived from 3 samples, a 0.2 s approach, and a
drive error at 0.3 s that faults the firmware before START, so ~1.8 s of simulated time
instead of ~7.5): the host grants the simulated clock over LCM and acts at stated
simulated times, so the two give the same truth log byte for byte. Its truth_sha256 cannot
be checked against an LCM run's instead: over CAN the firmware sees quantised FEEDBACK and
the drives apply quantised SERVO torques, so the physics is not the LCM run's.

And in a boot of its own (run.sh --realtime), the closed loop in real time on box-30x52: the
firmware on its 1 kHz timer, the simulator on the wall clock; the task succeeds and at most
0.1 % of cycles miss their deadline, by the firmware's count and as measured on the bus
(result.json timing["cycle_periods"]). xfail under TCG without booting: measured, TCG cannot
hold 1 kHz (the numbers at RT_TCG_REASON below, docs/realtime.md).

Load tolerated: the lockstep waits for every frame, so a loaded host only
slows it; the limits are run.sh's --timeout-s (1200 s) and exemplar.run's
--lockstep-timeout-s 10 (a 10 s absence of a frame). Seen passing beside one
CPU hog per core (make test-can-hog, tests/vcan/README.md).
-cpu Nehalem (TCG only): QEMU 7.2's TCG emulates the AVX2/FMA code glibc picks under
-cpu max slowly; the loop runs ~1.6x faster without it (tests/vcan/README.md).
Never skipped: if the VM or the namespace cannot be had, the fixture fails with
run.sh's reason."""
from __future__ import annotations

import json
import os
import pathlib
import re
import shutil
import subprocess
import sys
import time
import types

import pytest

from exemplar.paths import BIN

pytestmark = pytest.mark.vm  # the CAN tier: vcan, or Debian's kernel under QEMU (make test-all)

ROOT = pathlib.Path(__file__).resolve().parents[2]
RUN = ROOT / "tests" / "vcan" / "run.sh"
TARGETS = ["box-example", "box-30x52"]
REPEATS = ["repeat-a", "repeat-b"]  # the same short run twice at once
REPEAT_ARGS = ["--perceive-samples", "3", "--approach-s", "0.2", "--settle-s", "1",
               "--sim-arg=--can-fault", "--sim-arg=drive_error:12:2@0.3"]
CHECKS = {"final angle", "at rest", "hand slip", "hand left surface", "force bound", "torque at limit",
          "firmware faults"}
JOINTS = ["waist_yaw", "waist_pitch", "waist_roll", "r_shoulder_pitch", "r_shoulder_roll", "r_shoulder_yaw",
          "r_elbow", "r_wrist_yaw", "r_wrist_pitch", "r_wrist_roll", "l_shoulder_pitch", "l_shoulder_roll",
          "l_shoulder_yaw", "l_elbow", "l_wrist_yaw", "l_wrist_pitch", "l_wrist_roll"]
BUSES = ["TORSO", "R_SHOULDER", "R_FOREARM", "L_SHOULDER", "L_FOREARM"]


def way() -> str:
    r = subprocess.run([str(RUN), "--print-way"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return r.stdout.strip()


def boots(w: str) -> list[list[tuple[list[str], str | None, list[str]]]]:
    """Per boot, its phases (runs at once, their target, extra arguments), one after the
    other: one boot per target under UML (one CPU each; the repeats in the first), else
    one boot for all."""
    repeats = (REPEATS, "box-example", REPEAT_ARGS)
    if w == "uml":
        return [[([TARGETS[0]], None, []), repeats], [([TARGETS[1]], None, [])]]
    return [[(TARGETS, None, []), repeats]]


def interfaces(target: str, w: str) -> list[str]:
    i = next(names.index(target) for boot in boots(w) for names, _, _ in boot if target in names)
    return [f"vcan{5 * i + b}" for b in range(5)]


def guest_script(d: pathlib.Path, phases) -> str:
    lines = [f"cd {ROOT}"]
    for names, target, extra in phases:
        for i, t in enumerate(names):
            ifs = ",".join(f"vcan{5 * i + b}" for b in range(5))
            lines.append(f"EXEMPLAR_CAN_IF={ifs} {sys.executable} -m exemplar.run {ROOT}/data/demonstration.json "
                         f"{ROOT}/data/targets/{target or t}.json --transport can --no-plots --lockstep-timeout-s 10 "
                         f"{' '.join(extra)} --out {d}/{t} > {d}/{t}.out 2>&1 &")
            lines.append(f"p{i}=$!")
        for i, t in enumerate(names):
            lines.append(f"wait $p{i}; echo $? > {d}/{t}.rc")
    return "\n".join(lines) + "\n"


@pytest.fixture(scope="module")
def out(tmp_path_factory):
    for exe in ("exemplar-fw", "exemplar-sim", "exemplar-plan"):
        if not (BIN / exe).is_file():
            pytest.fail(f"{BIN / exe} is missing: build with `make` first", pytrace=False)
    if not shutil.which("candump"):
        pytest.fail("candump not found: install can-utils (tools/apt-packages.txt)", pytrace=False)
    d = tmp_path_factory.mktemp("closed-loop-can")
    w = way()
    t0 = time.monotonic()
    # Quiet 2-core host: ~8 min for both runs under TCG, ~2 min under UML. With a second
    # closed loop beside it, TCG ran past 10 min; 20 min holds that load with room.
    procs = []
    for k, phases in enumerate(boots(w)):
        (d / f"guest{k}.sh").write_text(guest_script(d, phases))
        buses = 5 * max(len(names) for names, _, _ in phases)
        procs.append(subprocess.Popen(
            [str(RUN), "--buses", str(buses), "--rw", str(d), "--timeout-s", "1200", "--", "bash", str(d / f"guest{k}.sh")],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
            env={**os.environ, "EXEMPLAR_VCAN_CPU": os.environ.get("EXEMPLAR_VCAN_CPU", "Nehalem"),
                 "EXEMPLAR_VCAN_TIMES": "1"}))
    ran = [(p, *p.communicate(timeout=1260)) for p in procs]
    wall = time.monotonic() - t0
    outs = {t: (d / f"{t}.out").read_text() if (d / f"{t}.out").exists() else "(no output)" for t in TARGETS}
    if any(p.returncode != 0 for p, _, _ in ran) or not all((d / f"{t}.rc").exists() for t in TARGETS):
        pytest.fail("tests/vcan/run.sh (closed loop over CAN) exited "
                    + ", ".join(f"{p.returncode}:\n{o}\n{e}" for p, o, e in ran) + "\n"
                    + "\n".join(f"--- {t}:\n{o[-3000:]}" for t, o in outs.items()), pytrace=False)
    # decode both candump logs on the host, at once; a run on buses vcan5..9 has them
    # renamed vcan0..4 first, so can_decode checks every frame is on its DBC bus
    decs = {}
    for t in TARGETS:
        log = d / t / "candump.log"
        shift = int(interfaces(t, w)[0][4:])
        if shift:
            text = log.read_text()
            log = d / t / "candump-vcan0-4.log"
            log.write_text(re.sub(r" vcan(\d+) ", lambda m: f" vcan{int(m.group(1)) - shift} ", text))
        decs[t] = subprocess.Popen([sys.executable, "-m", "exemplar.canbus.decode", str(log)],
                                   stdout=open(d / t / "candump.txt", "w"), stderr=subprocess.PIPE, text=True)
    for t, p in decs.items():
        _, err = p.communicate(timeout=120)
        (d / t / "candump.decode.txt").write_text(f"exit {p.returncode}\n{err}")
    print(f"\nclosed loop over CAN, {', '.join(TARGETS)} in {len(ran)} boot(s) ({w}): {wall:.0f} s wall\n"
          + "".join(e[-400:] for _, _, e in ran))
    for t in TARGETS:
        print(f"--- {t}\n" + "\n".join(outs[t].splitlines()[-14:]))
    (d / "way").write_text(w)
    return d


def result(out, target):
    p = out / target / "result.json"
    assert p.exists(), f"{target}: no result.json; exit {(out / f'{target}.rc').read_text().strip()}:\n" \
                       + (out / f"{target}.out").read_text()[-3000:]
    return json.loads(p.read_text())


@pytest.mark.parametrize("target", TARGETS)
def test_the_task_succeeds_over_can(out, target):
    rc = int((out / f"{target}.rc").read_text())
    res = result(out, target)
    failed = {k: c for k, c in res["checks"].items() if not c["ok"]}
    assert rc == 0 and res["success"], f"{target}: exit {rc}, failed {failed}\n" + (out / f"{target}.out").read_text()[-2000:]
    assert set(res["checks"]) == CHECKS  # the same criteria as over LCM (exemplar.run.success)
    assert all(c["ok"] for c in res["checks"].values())
    assert res["checks"]["final angle"]["value"] <= 3.0 and res["checks"]["hand slip"]["value"] <= 0.01
    assert res["checks"]["firmware faults"]["value"] == 0
    assert res["final_state"] == "DONE"
    can = res["can"]
    assert can["interfaces"] == interfaces(target, (out / "way").read_text())
    assert can["rx_errors"] == 0 and can["can_tx_dropped"] == 0 and can["fault_node"] == 0
    # the box was measured from BOX_STATE frames and the plan went over CAN in 60-byte frames
    assert can["box_state_frames"] >= 20
    assert can["upload"]["frames"] == -(-(out / target / "plan.bin").stat().st_size // 60)
    print(f"\n{target}: {can['lockstep_steps']} steps at {can['steps_per_s']:.0f} steps/s "
          f"({can['wall_s_per_sim_s']:.1f} s wall per simulated s); phases {can['phases_wall_s']}")


def frames(out, target):
    return (out / target / "candump.txt").read_text().splitlines()


@pytest.mark.parametrize("target", TARGETS)
def test_the_candump_log_decodes_with_the_dbc(out, target):
    dec = (out / target / "candump.decode.txt").read_text()
    assert dec.startswith("exit 0\n"), dec
    m = re.search(r"(\d+) frames: (\d+) decoded, 0 unknown id, 0 bad length, 0 on a wrong bus, 0 error frames", dec)
    assert m and m.group(1) == m.group(2), dec
    assert int(m.group(1)) > 50_000, dec


@pytest.mark.parametrize("target", TARGETS)
def test_servo_frames_drive_torque_and_every_drive_answers(out, target):
    from exemplar.formats.plan_table import read_plan

    plan = read_plan((out / target / "plan.bin").read_bytes())
    lines = frames(out, target)
    # under command: the approach (1 s), the plan, the settle time (1 s and more), all in TORQUE
    torque_steps = int(1000 * (1.0 + (plan.sample_count - 1) * plan.period_us * 1e-6 + 1.0))
    for bus in BUSES:
        servo = [ln for ln in lines if f" SERVO_{bus} " in ln]
        torque = sum("mode=TORQUE" in ln for ln in servo)
        limp = sum("mode=LIMP" in ln for ln in servo)
        assert torque >= 0.95 * torque_steps, (bus, torque, torque_steps)
        assert limp > 0, bus  # IDLE before ARM: limp
    counts = {j: sum(f" {j.upper()}_FEEDBACK " in ln for ln in lines) for j in JOINTS}
    assert all(n >= torque_steps for n in counts.values()), counts
    # every drive, every step (candump under TCG may lose a few frames: 1 %)
    assert max(counts.values()) - min(counts.values()) <= 0.01 * max(counts.values()), counts
    # the host's side: UPLOAD_ACK COMPLETE, the commands, the firmware reaching DONE
    assert any(" UPLOAD_ACK " in ln and "status=COMPLETE" in ln for ln in lines)
    assert sum(" FW_COMMAND " in ln for ln in lines) >= 3
    assert any(" FW_STATUS " in ln and "state=DONE" in ln for ln in lines)


@pytest.mark.parametrize("target", TARGETS)
def test_the_run_records_its_clock_grants(out, target):
    r = result(out, target)["reproducibility"]
    assert r["clocked"] and r["truth_log"] == "run.lcm" and len(r["truth_sha256"]) == 64
    assert len(r["clock_grants_ms"]) >= 5  # perceiving, ARM, START, the plan's end, the settling


def test_the_same_can_run_twice_at_once_gives_the_same_truth(out):
    a, b = (result(out, t) for t in REPEATS)
    ra, rb = a["reproducibility"], b["reproducibility"]
    assert ra["clocked"] and len(ra["clock_grants_ms"]) >= 3, (out / "repeat-a.out").read_text()[-2000:]
    assert a["final_state"] == "FAULT" and a["checks"]["firmware faults"]["value"] > 0  # the drive error, before START
    truth_a, truth_b = ((out / t / "run.lcm").read_bytes() for t in REPEATS)
    assert len(truth_a) > 100_000 and truth_a == truth_b, "the two runs' truth logs differ"
    assert ra == rb and a["checks"] == b["checks"]
    print(f"\nthe short CAN run twice at once: truth {len(truth_a)} bytes, sha256 {ra['truth_sha256'][:16]} both; "
          f"clock grants (ms) {ra['clock_grants_ms']}; wall {a['can']['phases_wall_s']} / {b['can']['phases_wall_s']}")


# -- real time over CAN (issue 13 item 5) ------------------------------------------------
# `python -m exemplar.run DEMO box-30x52 --transport can --realtime` in its own boot (run.sh
# --realtime: netns where the kernel has vcan, else kvm, else TCG; never UML's one CPU): the
# firmware on its 1 kHz timer (SCHED_FIFO 80) and the simulator on the wall clock (--fifo),
# both on one CPU (--rt-cpu auto), the host and candump beside them. result.json's timing
# has the firmware's deadline misses (overruns) and its periods measured on the bus
# (timing["cycle_periods"]: SERVO_TORSO receive times in candump.log).
# Load tolerated (netns, kvm): that of the LCM real-time run (test_closed_loop.py: both parts
# on one CPU at SCHED_FIFO, 10 of 10 beside one CPU hog per core), not measured over CAN here:
# this machine's kernel has no vcan and no usable KVM. Its cost: a boot and one ~7.5 s run.
RT_MISS_BOUND = 0.001  # deadline misses per cycle (the 0.1 %)
# Measured under TCG (-cpu max, 2 vCPUs on this 2-core host, load ~3, 2026-12-18), 3 runs of
# box-30x52 under the lock: each refused ARM (no fresh joint state: the simulator stepped
# 39-53 steps/s on the wall clock, its longest step 197-331 ms, 56-61 s of wall time slipped);
# the firmware missed 11.9-14.5 % of its deadlines (on the bus 14.5-17.7 % of cycles more
# than a period late; period error p50 56-70 us, p99 7.8-11.8 ms, max 40-52 ms). Alone on
# its timer there (no simulator, no host) the firmware missed 1.4-2.0 % without candump and
# 17-20 % with candump logging its torso bus; with --rt-cpu none (the simulator on a vCPU of
# its own) the simulator made 80 steps/s and the firmware missed 36 %. So TCG can never hold
# 1 kHz here: the simulator is 12-25x too slow under emulation, and the firmware's own timer
# misses more than ten times the bound even alone. EXEMPLAR_CAN_RT_TCG=1 runs it under TCG anyway (to measure).
RT_TCG_REASON = ("TCG cannot hold 1 kHz: measured, the real-time simulator steps 39-53 steps/s (longest step "
                 "0.2-0.33 s; 80 on a vCPU of its own, the firmware then missing 36 %), so the firmware refuses ARM "
                 "for lack of a fresh joint state; the firmware misses 11.9-14.5 % of deadlines in the loop and "
                 "1.4-2.0 % alone, against the 0.1 % bound")


def rt_way() -> str:
    r = subprocess.run([str(RUN), "--realtime", "--print-way"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return r.stdout.strip()


@pytest.fixture(scope="module")
def rt(tmp_path_factory):
    w = rt_way()
    if w == "tcg" and os.environ.get("EXEMPLAR_CAN_RT_TCG") != "1":
        pytest.xfail(RT_TCG_REASON)
    d = tmp_path_factory.mktemp("closed-loop-can-rt")
    t0 = time.monotonic()
    r = subprocess.run([str(RUN), "--realtime", "--buses", "5", "--rw", str(d), "--timeout-s", "900", "--",
                        sys.executable, "-m", "exemplar.run", str(ROOT / "data" / "demonstration.json"),
                        str(ROOT / "data" / "targets" / "box-30x52.json"), "--transport", "can", "--realtime",
                        "--no-plots", "--out", str(d / "rt")], capture_output=True, text=True, timeout=960)
    wall = time.monotonic() - t0
    (d / "rt.out").write_text(r.stdout + r.stderr)
    print(f"\nreal-time closed loop over CAN ({w}): exit {r.returncode}, {wall:.0f} s wall\n" + r.stdout[-1500:]
          + "\n".join(ln for ln in r.stderr.splitlines() if "real time over CAN" in ln))
    return types.SimpleNamespace(dir=d / "rt", way=w, rc=r.returncode, out=r.stdout + r.stderr)


def test_the_task_succeeds_over_can_in_real_time_within_the_deadline_bound(rt):
    p = rt.dir / "result.json"
    assert p.exists(), f"exit {rt.rc}, no result.json:\n{rt.out[-3000:]}"
    res = json.loads(p.read_text())
    failed = {k: c for k, c in res["checks"].items() if not c["ok"]}
    assert rt.rc == 0 and res["success"] and res["final_state"] == "DONE", f"exit {rt.rc}, failed {failed}\n{rt.out[-3000:]}"
    assert set(res["checks"]) == CHECKS and res["checks"]["firmware faults"]["value"] == 0
    t, cp = res["timing"], res["timing"]["cycle_periods"]
    assert res["can"]["mode"] == "realtime" and not res["reproducibility"]["clocked"]
    # the run lasted ~8 s of wall time at ~1 kHz: the bus saw nearly every cycle
    assert cp["periods"] >= 5000 and cp["lost_intervals"] <= 0.01 * cp["periods"], cp
    assert 990 <= cp["period_mean_us"] <= 1010, cp
    for k in ("period_error_us_p50", "period_error_us_p99", "period_error_us_max"):
        assert cp[k] >= 0, (k, cp)
    assert cp["period_error_us_p50"] <= cp["period_error_us_p99"] <= cp["period_error_us_max"]
    assert t["overrun_fraction"] <= RT_MISS_BOUND, t  # the firmware's own count
    assert cp["late_fraction"] <= RT_MISS_BOUND, cp   # as measured on the bus
    assert "deadline misses" in rt.out and "measured on the bus" in rt.out  # the printed summary
