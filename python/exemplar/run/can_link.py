"""exemplar run --transport can: the closed loop of exemplar.run with the firmware on
SocketCAN (issue 7).

    tests/vcan/run.sh --buses 5 --rw OUT -- .venv/bin/python -m exemplar.run DEMO TARGET --transport can --out OUT

Needs the five CAN FD interfaces of can/README.md up (vcan0..vcan4, or the list in
$EXEMPLAR_CAN_IF, bus order torso, r_shoulder, r_forearm, l_shoulder, l_forearm):
tests/vcan/run.sh provides them (a namespace where the kernel has vcan, else a
QEMU VM). The steps are exemplar.run's, the links are CAN's:

1. plan for the expected box place (the simulator's first posture), as exemplar.run;
2. `candump -L` of all five buses into OUT/candump.log; exemplar-fw --transport can
   --lockstep; this process as the host on the torso bus (python-can + the DBC):
   FW_STATUS in, FW_COMMAND out; exemplar-sim --transport can --lockstep --brakes
   plays the 17 drives and the vision node; its truth goes to OUT/run.lcm
   (--log-truth, LCM memq: the truth is the test oracle, not a robot's bus);
3. the box measured from the vision node's BOX_STATE frames (as a real host on the
   torso bus would), the plan made for it and uploaded by the block transfer of
   exemplar.can_upload, LOAD, ARM, the approach, START, DONE, the settle time;
4. judged by exemplar.run.judge from the truth and the FW_STATUS frames (the
   firmware's clock in lockstep is the simulated time, step = cycles - 1, so a
   status's time is (cycles - 1) ms): result.json (plus a "can" section), run.npz;
   OUT/candump.txt: the log decoded by exemplar.can_decode (only outside the VM,
   or with EXEMPLAR_CAN_DECODE=1: under TCG Python decodes ~1000 frames/s and a
   run has ~150 000; the caller decodes OUT/candump.log on the host instead).

Waits are on progress, not on wall time: a part "did not answer" (exit 3) when the
firmware's cycle count stops moving for --timeout s or a process exits; under TCG
a simulated second takes ~12 s of wall time.

Exit status as exemplar.run: 0 success, 1 ran and failed, 2 no plan / bad input,
3 a part did not answer.
"""
from __future__ import annotations

import json
import math
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
import time
import types

from exemplar.netns import stop_process
from exemplar.run import BIN, RunError, judge, log, plan_before_start, plan_for, read_log

CAN_IF_DEFAULT = "vcan0,vcan1,vcan2,vcan3,vcan4"
PERIOD_S = 1e-3  # exemplar-fw's default --rate 1000: lockstep step k is at k ms of simulated time
APPROACH_S = 1.0  # exemplar-fw's default --approach
STATE_NAMES = {0: "IDLE", 1: "LOADED", 2: "ARMED", 3: "RUNNING", 4: "DONE", 5: "FAULT"}
COMMANDS = {"load": 1, "arm": 2, "start": 3, "abort": 4, "reset": 5, "set_gains": 6}
REFUSED_APPROACH = 107


class Refused(RunError):
    """A command the firmware refused: the run stops there (exit 1)."""

    def __init__(self, name, status):
        super().__init__(1, f"{name} refused: reason {status.last_refusal} (state {STATE_NAMES.get(status.state)})")
        self.status = status


def tail(path: pathlib.Path, n=15) -> str:
    try:
        return "\n".join(path.read_text(errors="replace").splitlines()[-n:])
    except OSError:
        return "(no log)"


class CanHost:
    """The host on the torso bus: FW_STATUS (as objects shaped like fw_status_t, with the
    simulated utime of their step), FW_COMMAND, BOX_STATE samples, the plan upload."""

    def __init__(self, torso: str, stall_s: float, procs: dict):
        import can
        import cantools

        from exemplar.can_upload import DBC

        self.can = can
        self.db = cantools.database.load_file(str(DBC))
        self.st = self.db.get_message_by_name("FW_STATUS")
        self.cmd = self.db.get_message_by_name("FW_COMMAND")
        self.box = self.db.get_message_by_name("BOX_STATE")
        ack = self.db.get_message_by_name("UPLOAD_ACK")
        flt = lambda m: {"can_id": m.frame_id, "can_mask": 0x7FF, "extended": False}  # noqa: E731
        self.bus = can.Bus(interface="socketcan", channel=torso, fd=True, can_filters=[flt(self.st), flt(self.box)])
        self.up_bus = can.Bus(interface="socketcan", channel=torso, fd=True, can_filters=[flt(ack)])
        self.statuses: list = []
        self.box_samples: list = []
        self.box_frames = 0
        self.seq = 0
        self.stall_s = stall_s
        self.procs = procs  # name -> (Popen, log path): a process that exits is a part that stopped answering
        self._progress = (time.monotonic(), -1)

    @property
    def status(self):
        return self.statuses[-1] if self.statuses else None

    def close(self):
        self.bus.shutdown()
        self.up_bus.shutdown()

    def _on_status(self, data):
        d = self.st.decode(data, decode_choices=False)
        s = types.SimpleNamespace(**d)
        s.t_wall = time.monotonic()
        # lockstep: fw_step k runs at k ms of simulated time (the drives' seq from 0), cycles = k + 1 after it
        s.utime = (d["cycles"] - 1) * PERIOD_S * 1e6
        s.period_mean_us, s.period_max_error_us, s.step_max_us = d["period_mean"], d["period_max_error"], d["step_max"]
        self.statuses.append(s)
        if d["cycles"] != self._progress[1]:
            self._progress = (s.t_wall, d["cycles"])

    def pump(self, timeout=0.0):
        end = time.monotonic() + timeout
        while True:
            m = self.bus.recv(timeout=max(0.0, end - time.monotonic()))
            if m is None:
                return
            if m.arbitration_id == self.st.frame_id:
                self._on_status(m.data)
            elif m.arbitration_id == self.box.frame_id:
                self.box_frames += 1
                b = self.box.decode(m.data, decode_choices=False)
                if b["valid"]:
                    self.box_samples.append(types.SimpleNamespace(
                        valid=True, theta=b["theta"], capture_age=b["capture_age"],
                        position=[b["position_x"], b["position_y"], b["position_z"]],
                        quaternion=[b["quat_w"], b["quat_x"], b["quat_y"], b["quat_z"]]))
            if time.monotonic() >= end:
                return

    def check_alive(self, what):
        for name, (p, path) in self.procs.items():
            if p.poll() is not None:
                raise RunError(3, f"{name} exited ({p.returncode}) while waiting for {what}; {path}:\n{tail(path)}")

    def wait(self, pred, what, timeout=None):
        """Until pred() holds; RunError(3) if the firmware's cycles do not move for stall_s (or
        `timeout` s of wall time pass, when given) or a process exits."""
        t0 = time.monotonic()
        self._progress = (t0, self.status.cycles if self.status else -1)
        while not pred():
            self.pump(0.05)
            self.check_alive(what)
            now = time.monotonic()
            if timeout is not None and now - t0 > timeout:
                raise RunError(3, f"waited {timeout:.0f} s for {what}; last FW_STATUS {self.status}")
            if timeout is None and now - self._progress[0] > self.stall_s:
                raise RunError(3, f"the firmware's cycles stopped at {self._progress[1]} for {self.stall_s:.0f} s "
                                  f"while waiting for {what}; last FW_STATUS {self.status}")

    def wait_status(self, pred, what, timeout=None):
        n = [len(self.statuses)]

        def seen():
            for s in self.statuses[n[0]:]:
                if pred(s):
                    return True
            n[0] = len(self.statuses)
            return False

        self.wait(seen, what, timeout)
        return self.status

    def command(self, name, timeout, **gains):
        self.seq = (self.seq + 1) & 0xFFFF
        seq = self.seq
        sig = {"command": COMMANDS[name], "sequence": seq, "box_kp": gains.get("box_kp", -1.0),
               "box_kd": gains.get("box_kd", -1.0), "joint_gain_scale": gains.get("joint_gain_scale", -1.0)}
        self.bus.send(self.can.Message(arbitration_id=self.cmd.frame_id, data=self.cmd.encode(sig),
                                       is_extended_id=False, is_fd=True, bitrate_switch=True))
        s = self.wait_status(lambda s: s.last_command_sequence == seq, f"the FW_STATUS after {name.upper()}", timeout)
        s = next(x for x in reversed(self.statuses) if x.last_command_sequence == seq)
        if s.last_refusal != 0:
            raise Refused(name.upper(), s)
        return s

    def upload(self, plan: bytes):
        from exemplar.can_upload import CanUploader, UploadRefused, UploadTimeout

        up = CanUploader(self.up_bus, db=self.db, timeout_s=1.0)
        t0 = time.monotonic()
        try:
            up.upload(plan)
        except UploadRefused as e:
            raise RunError(2, f"the firmware refused the plan over CAN: {e}")
        except UploadTimeout as e:
            raise RunError(3, f"plan upload over CAN: {e}")
        return {"frames": up.sent_frames, "resends": up.resends, "seconds": time.monotonic() - t0}


def cpu_seconds(p) -> float | None:
    """User + system CPU time of a running child (from /proc), s."""
    try:
        f = pathlib.Path(f"/proc/{p.pid}/stat").read_text().rsplit(")", 1)[1].split()
        return (int(f[11]) + int(f[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, IndexError, ValueError):
        return None


def wait_quiet(path: pathlib.Path, quiet_s=1.0, cap_s=120.0):
    """Until the file stops growing for quiet_s (candump under TCG lags the buses by seconds)."""
    end, size, t_size = time.monotonic() + cap_s, -1, time.monotonic()
    while time.monotonic() < end:
        n = path.stat().st_size if path.exists() else 0
        if n != size:
            size, t_size = n, time.monotonic()
        elif time.monotonic() - t_size >= quiet_s:
            return
        time.sleep(0.2)


def decode_candump(out: pathlib.Path) -> dict:
    """OUT/candump.txt from OUT/candump.log by exemplar.can_decode; its summary line."""
    with open(out / "candump.txt", "w") as f:
        r = subprocess.run([sys.executable, "-m", "exemplar.can_decode", str(out / "candump.log")],
                           stdout=f, stderr=subprocess.PIPE, text=True)
    return {"rc": r.returncode, "summary": r.stderr.strip().splitlines()[-1] if r.stderr.strip() else ""}


def run(args) -> int:
    wall0 = time.monotonic()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    if args.realtime:
        raise RunError(2, "--transport can runs in lockstep only (under TCG the simulator makes ~80 steps/s)")
    ifaces = os.environ.get("EXEMPLAR_CAN_IF", CAN_IF_DEFAULT).split(",")
    if len(ifaces) != 5:
        raise RunError(2, f"EXEMPLAR_CAN_IF must name the five buses in order, got {ifaces}")
    missing = [i for i in ifaces if not pathlib.Path("/sys/class/net", i).exists()]
    if missing:
        raise RunError(2, f"CAN interface(s) {', '.join(missing)} not found: run inside "
                          f"`tests/vcan/run.sh --buses 5 -- ...` (vcan0..vcan4)")
    plan_args = list(args.plan_arg or ())
    first_posture, planned = plan_before_start(args, out, plan_args)
    if planned:
        summary, plan_bytes, plan, duration = planned

    phases = {"planned_first_posture": round(time.monotonic() - wall0, 2)}
    mark = lambda name: phases.__setitem__(name, round(time.monotonic() - wall0, 2))  # noqa: E731
    stall = float(args.timeout)
    can_if = ",".join(ifaces)
    # candump -L and the truth log go to a local scratch folder and are moved into OUT at the
    # end: in the VM OUT is a 9p share, and candump, which flushes every frame, spent ~285 us
    # of CPU per frame writing there (as much CPU as the simulator) against ~1 us on tmpfs
    scratch = pathlib.Path(tempfile.mkdtemp(prefix="exemplar-run-can-"))
    truth_log, dump_log = scratch / "run.lcm", scratch / "candump.log"
    for f in ("run.lcm", "candump.log"):
        (out / f).unlink(missing_ok=True)
    procs, logs, host = {}, [], None
    try:
        dump_f = open(dump_log, "w")
        logs.append(dump_f)
        # -r: a big receive buffer, and a higher priority where allowed (root, as in the VM):
        # under TCG candump falls behind the buses by thousands of frames otherwise
        nice = ["nice", "-n", "-5"] if os.geteuid() == 0 else []
        procs["candump"] = (subprocess.Popen([*nice, "candump", "-L", "-r", "33554432", *ifaces], stdout=dump_f,
                                             stderr=subprocess.DEVNULL), dump_log)
        fw_log = open(out / "fw.log", "w")
        logs.append(fw_log)
        # Lockstep waits long for the other side (a stalled vCPU under TCG, a loaded host);
        # a step whose 17 FEEDBACK frames are split by a stall waits for the rest.
        fw_args = [str(BIN / "exemplar-fw"), "--transport", "can", "--can-if", can_if, "--lockstep",
                   "--lockstep-timeout", str(args.lockstep_timeout), "--can-step-timeout", str(args.lockstep_timeout)]
        procs["exemplar-fw"] = (subprocess.Popen(fw_args, stdout=fw_log, stderr=subprocess.STDOUT), out / "fw.log")
        host = CanHost(ifaces[0], stall, procs)
        host.wait_status(lambda s: True, "the firmware's first FW_STATUS", timeout=args.timeout)
        mark("firmware_up")
        sim_log = open(out / "sim.log", "w")
        logs.append(sim_log)
        ms = str(int(args.lockstep_timeout * 1000))
        sim_args = [str(BIN / "exemplar-sim"), "--transport", "can", "--can-if", can_if, "--lockstep", "--brakes",
                    "--plan", str(first_posture), "--target", str(args.target), "--scene", str(args.scene),
                    "--lcm-url", "memq://", "--log-truth", str(truth_log),
                    "--command-timeout-ms", ms, "--can-bus-grace-ms", ms]
        if args.scenario:
            sim_args += ["--scenario", str(args.scenario)]
        sim_args += list(getattr(args, "sim_arg", None) or ())
        procs["exemplar-sim"] = (subprocess.Popen(sim_args, stdout=sim_log, stderr=subprocess.STDOUT), out / "sim.log")
        host.wait_status(lambda s: s.cycles >= 1, "the first FEEDBACK set reaching the firmware",
                         timeout=args.timeout * 3)
        t_steps0, c_steps0 = host.status.t_wall, host.status.cycles
        mark("simulator_up")
        if args.perceive:
            host.wait(lambda: len(host.box_samples) >= args.perceive_samples,
                      f"{args.perceive_samples} valid BOX_STATE frames from the vision node")
            from exemplar.perceive import write_measured_scene

            mark("box_seen")
            offsets = write_measured_scene(args.scene, host.box_samples, out / "scene-measured.json")
            log(f"box seen on CAN {offsets['along'] * 100:+.1f} cm along, {offsets['across'] * 100:+.1f} cm across, "
                f"yaw {math.degrees(offsets['yaw']):+.1f} deg from where the scene expects it "
                f"({offsets['samples']} BOX_STATE samples): planning for it")
            summary, plan_bytes, plan, duration = plan_for(args, out,
                                                           plan_args + ["--scene", str(out / "scene-measured.json")])
        mark("planned")
        host.bus.set_filters([{"can_id": host.st.frame_id, "can_mask": 0x7FF, "extended": False}])
        log(f"uploading the plan ({len(plan_bytes)} bytes) over CAN")
        upload = host.upload(plan_bytes)
        log(f"  {upload['frames']} UPLOAD_DATA frames, {upload['resends']} resends, {upload['seconds']:.1f} s")
        mark("uploaded")
        host.command("load", args.timeout)
        if args.box_kp >= 0 or args.box_kd >= 0 or args.joint_gain_scale >= 0:
            host.command("set_gains", args.timeout, box_kp=args.box_kp, box_kd=args.box_kd,
                         joint_gain_scale=args.joint_gain_scale)
            log(f"gains: box kp {args.box_kp}, kd {args.box_kd}, joint gain scale {args.joint_gain_scale} (< 0: the plan's)")
        c_arm = host.command("arm", args.timeout).cycles
        log("armed: approaching the plan's first posture")
        mark("armed")
        host.wait_status(lambda s: s.cycles >= c_arm + APPROACH_S / PERIOD_S + 2, "the approach")
        for _ in range(50):
            try:
                host.command("start", args.timeout)
                break
            except Refused as e:  # the approach is still going: try again
                if e.status.last_refusal != REFUSED_APPROACH:
                    raise RunError(3, str(e))
                host.pump(0.1)
        else:
            raise RunError(3, "START was refused 50 times (the approach did not end)")
        log(f"running the {duration:.2f} s plan")
        mark("started")
        host.wait_status(lambda s: s.state in (4, 5), "the firmware reaching DONE (or FAULT)")
        if host.status.state == 5:
            log(f"firmware FAULT: bits 0x{host.status.fault_bits:x}, fault_node {host.status.fault_node}")
        c_done = host.status.cycles
        mark("done")
        host.wait_status(lambda s: s.cycles - c_done >= (args.settle + 0.2) / PERIOD_S,
                         f"{args.settle + 0.2} s of simulated time after the plan ended")
        t_steps1, c_steps1 = host.status.t_wall, host.status.cycles
        final_state = STATE_NAMES.get(host.status.state, "?")
        mark("settled")
    finally:
        rcs, cpu = {}, {}
        for name in ("exemplar-sim", "exemplar-fw", "candump"):
            if name in procs:
                cpu[name] = cpu_seconds(procs[name][0])
        for name in ("exemplar-sim", "exemplar-fw"):
            if name in procs:
                rcs[name] = stop_process(procs[name][0], 10.0)
        if host is not None:
            host.pump(0.1)
            host.close()
        if "candump" in procs:
            dump_f.flush()
            wait_quiet(dump_log)  # candump writes what is still queued in its sockets
            rcs["candump"] = stop_process(procs["candump"][0], 10.0)
        for f in logs:
            f.close()
        for f in (truth_log, dump_log):
            if f.exists():
                shutil.move(str(f), str(out / f.name))
        shutil.rmtree(scratch, ignore_errors=True)
    truth_log = out / "run.lcm"

    truth_msgs, _ = read_log(truth_log)
    statuses = host.statuses
    running = [s for s in statuses if s.state == 3]
    rc = judge(args, out, summary, plan, duration, truth_msgs, statuses,
               running[0].utime * 1e-6 if running else 0.0, final_state, wall0)

    steps_per_s = (c_steps1 - c_steps0) / max(t_steps1 - t_steps0, 1e-9)
    can = {"interfaces": ifaces, "upload": upload, "plan_duration_s": duration, "statuses": len(statuses),
           "box_state_frames": host.box_frames, "lockstep_steps": c_steps1 - c_steps0,
           "steps_per_s": steps_per_s, "wall_s_per_sim_s": 1.0 / (steps_per_s * PERIOD_S),
           "fault_node": statuses[-1].fault_node if statuses else None,
           "rx_errors": statuses[-1].rx_errors if statuses else None,
           "can_tx_dropped": statuses[-1].can_tx_dropped if statuses else None,
           "phases_wall_s": phases, "cpu_s": {**cpu, "host (python)": round(sum(os.times()[:2]), 2)}, "exit_codes": rcs, "vm": os.environ.get("EXEMPLAR_VCAN_VM") == "1"}
    if not can["vm"] or os.environ.get("EXEMPLAR_CAN_DECODE") == "1":
        can["decode"] = decode_candump(out)
    result = json.loads((out / "result.json").read_text())
    result["can"] = can
    (out / "result.json").write_text(json.dumps(result, indent=2))
    print(f"CAN: {can['lockstep_steps']} lockstep steps at {steps_per_s:.0f} steps/s "
          f"({can['wall_s_per_sim_s']:.1f} s of wall time per simulated s); upload {upload['frames']} frames "
          f"in {upload['seconds']:.1f} s; candump in {out / 'candump.log'}"
          + (f" (decoded: {can['decode']['summary']})" if "decode" in can else
             " (decode it on the host: python -m exemplar.can_decode)"))
    return rc


def bench(argv=None) -> int:
    """`make bench`: one closed loop over CAN inside tests/vcan/run.sh (five buses), its lockstep
    rate and wall time per simulated second, overall and while the plan runs."""
    import argparse

    from exemplar.run import ROOT

    ap = argparse.ArgumentParser(prog="python -m exemplar.run_can", description=bench.__doc__.split("\n")[0])
    ap.add_argument("--bench", action="store_true", required=True)
    ap.add_argument("--target", default=str(ROOT / "data" / "targets" / "box-example.json"))
    a = ap.parse_args(argv)
    cpu = os.environ.get("EXEMPLAR_VCAN_CPU", "Nehalem")
    with tempfile.TemporaryDirectory(prefix="run-can-bench-") as d:
        t0 = time.monotonic()
        r = subprocess.run([str(ROOT / "tests" / "vcan" / "run.sh"), "--buses", "5", "--rw", d, "--timeout", "600", "--",
                            sys.executable, "-m", "exemplar.run", str(ROOT / "data" / "demonstration.json"), a.target,
                            "--transport", "can", "--no-plots", "--lockstep-timeout", "10", "--out", f"{d}/run"],
                           capture_output=True, text=True, timeout=700,
                           env={**os.environ, "EXEMPLAR_VCAN_CPU": cpu, "EXEMPLAR_VCAN_TIMES": "1"})
        wall = time.monotonic() - t0
        p = pathlib.Path(d) / "run" / "result.json"
        res = json.loads(p.read_text()) if p.exists() else None
    if res is None or "can" not in res:
        print(f"closed loop over CAN: NOT MEASURED (tests/vcan/run.sh exit {r.returncode}):\n{r.stdout[-2000:]}{r.stderr[-2000:]}")
        return 1
    c, ph = res["can"], res["can"]["phases_wall_s"]
    where = f"QEMU/TCG VM, -cpu {cpu}" if c["vm"] else "network namespace"
    plan_s = ph["done"] - ph["started"]
    print(f"Closed loop over CAN ({where}; {pathlib.Path(a.target).stem}, {'SUCCESS' if res['success'] else 'FAILED'}): "
          f"{c['lockstep_steps']} lockstep steps at {c['steps_per_s']:.0f} steps/s = {c['wall_s_per_sim_s']:.1f} s of "
          f"wall time per simulated s; while the plan runs (contacts) {plan_s / c['plan_duration_s']:.1f} s per simulated s; "
          f"whole run {wall:.0f} s; CPU s {c['cpu_s']}")
    return 0


if __name__ == "__main__":
    sys.exit(bench())
