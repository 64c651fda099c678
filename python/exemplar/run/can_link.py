"""The closed loop's CAN bridge (exemplar.run.link; issue 7): the firmware on
SocketCAN, the one sequence of exemplar.run.sequence.

    tests/vcan/run.sh --buses 5 --rw OUT -- .venv/bin/python -m exemplar.run DEMO TARGET --transport can --out OUT
    tests/vcan/run.sh --realtime --buses 5 --rw OUT -- .venv/bin/python -m exemplar.run DEMO TARGET --transport can --realtime --out OUT

Needs the five CAN FD interfaces of can/README.md up (vcan0..vcan4, or the list in
$EXEMPLAR_CAN_IF, bus order torso, r_shoulder, r_forearm, l_shoulder, l_forearm):
tests/vcan/run.sh provides them (a namespace where the kernel has vcan, else a
QEMU VM). The parts:

- `candump -L` of all five buses into OUT/candump.log; exemplar-fw --transport can
  --lockstep (--realtime: on its 1 kHz timer, --cpu the --rt-cpu CPU); this process
  as the host on the torso bus (python-can + the DBC): FW_STATUS in, FW_COMMAND out; exemplar-sim --transport can --lockstep --clock-grants
  --brakes (--realtime: --fifo on the wall clock, on the firmware's CPU; no clock grants)
  plays the 17 drives and the vision node; its truth goes to OUT/run.lcm
  (--log-truth: the truth is the test oracle, not a robot's bus);
- the simulator's control channel on LCM, not CAN (the buses carry only what a robot's
  would): an LCM URL of the run's own (exemplar.procs.isolation, url: a multicast port
  of its own, ttl=0, on the VM's or namespace's loopback) where the host grants the
  simulated clock (sim_clock_t) and hears the simulator hold (sim_status_t STATE_HELD)
  and its final sim_timing_t, as over LCM (exemplar.run.link.SimControl). So the host
  perceives, uploads, ARMs and STARTs at stated simulated times and the run reproduces
  whatever the machine's load (result.json "reproducibility", exemplar.run.replay).
  In real time the channel carries only the simulator's final sim_timing_t;
- the box measured from the vision node's BOX_STATE frames (as a real host on the
  torso bus would), the plan uploaded by the block transfer of exemplar.canbus.upload;
- judged by exemplar.run.judge from the truth and the FW_STATUS frames (the
  firmware's clock in lockstep is the simulated time, step = cycles - 1, so a
  status's time is (cycles - 1) ms; in real time it is the kernel's receive time of
  the frame, CLOCK_REALTIME, the clock of the simulator's real-time truth):
  result.json (plus a "can" section), run.npz; in real time timing["cycle_periods"],
  the firmware's periods measured from the SERVO_TORSO frames in OUT/candump.log
  (exemplar.canbus.cycle_periods: p50/p99/max error, cycles more than a period late),
  and a log line `real time over CAN:` however the run ended (docs/realtime.md);
  OUT/candump.txt: the log decoded by exemplar.canbus.decode (only outside the VM,
  or with EXEMPLAR_CAN_DECODE=1: under TCG Python decodes ~1000 frames/s and a
  run has ~150 000; the caller decodes OUT/candump.log on the host instead).

Waits are on progress, not on wall time: a part "did not answer" (exit 3) when the
firmware's cycle count stops moving for --timeout-s seconds or a process exits; under TCG
a simulated second takes ~12 s of wall time in lockstep. Real time needs run.sh's netns
(or kvm) way: under TCG the simulator makes 39-80 steps/s and the firmware refuses ARM
(docs/realtime.md, "Real time over CAN").

A hold ends for the host when the simulator
says STATE_HELD and a FW_STATUS of the held step has come on the torso bus: the frames
the simulator sent before it held (BOX_STATE) came before that status in the host's one
socket, so the host has every box sample up to the hold, however late the frames were.
"""
from __future__ import annotations

import json
import os
import pathlib
import select
import shutil
import subprocess
import sys
import tempfile
import time
import types

from exemplar.formats.fw_codes import Cmd, State
from exemplar.paths import BIN
from exemplar.procs.process import stop_process, wait_quiet
from exemplar.run.link import CONTACT_RAMP_S, SIM_CONTROL_CHANNELS, Link, NoAnswer, Refused, RunError, SimControl, log

CAN_IF_DEFAULT = "vcan0,vcan1,vcan2,vcan3,vcan4"
PERIOD_S = 1e-3  # exemplar-fw's default --rate-hz 1000: lockstep step k is at k ms of simulated time
STATE_NAMES = {s.value: s.name for s in State}
COMMANDS = {c.name.lower(): c.value for c in Cmd}


def tail(path: pathlib.Path, n=15) -> str:
    try:
        return "\n".join(path.read_text(errors="replace").splitlines()[-n:])
    except OSError:
        return "(no log)"


def refused(name, status):
    return Refused(name, status, f"{name} refused: reason {status.last_refusal} (state {STATE_NAMES.get(status.state)})")


class CanHost:
    """The host on the torso bus: FW_STATUS (as objects shaped like fw_status_t, with the
    simulated utime of their step), FW_COMMAND, BOX_STATE samples, the plan upload; and the
    simulator's control channel `lc` (an lcm.LCM, or None), pumped with the bus."""

    def __init__(self, torso: str, stall_s: float, procs: dict, lc=None, realtime=False):
        import can
        import cantools

        from exemplar.canbus.layout import Layout
        from exemplar.canbus.upload import DBC

        self.can = can
        self.db = cantools.database.load_file(str(DBC))
        self.seq_mask = Layout.default().command_sequence_mask  # FW_COMMAND.sequence wraps at its width
        self.st = self.db.get_message_by_name("FW_STATUS")
        self.cmd = self.db.get_message_by_name("FW_COMMAND")
        self.box = self.db.get_message_by_name("BOX_STATE")
        self.feedback = self.db.get_message_by_name("WAIST_YAW_FEEDBACK")  # a drive of the torso bus
        ack = self.db.get_message_by_name("UPLOAD_ACK")
        flt = lambda m: {"can_id": m.frame_id, "can_mask": 0x7FF, "extended": False}  # noqa: E731
        self._flt = flt
        self.bus = can.Bus(interface="socketcan", channel=torso, fd=True, can_filters=[flt(self.st), flt(self.box)])
        self.up_bus = can.Bus(interface="socketcan", channel=torso, fd=True, can_filters=[flt(ack)])
        self.statuses: list = []
        self.box_samples: list = []
        self.box_frames = 0
        self.seq = 0
        self.stall_s = stall_s
        self.procs = procs  # name -> (Popen, log path): a process that exits is a part that stopped answering
        self.lc = lc
        self.realtime = realtime
        self.feedback_seen = False  # watch_feedback(): a drive's FEEDBACK frame came
        self._progress = (time.monotonic(), -1)

    @property
    def status(self):
        return self.statuses[-1] if self.statuses else None

    def close(self):
        self.bus.shutdown()
        self.up_bus.shutdown()

    def watch_feedback(self, on: bool) -> None:
        """Lets the torso drive's FEEDBACK frames through (on) or not: real time, until the first (1 kHz of
        frames into Python under TCG is a cost the run does not need)."""
        flts = [self._flt(self.st), self._flt(self.box)] + ([self._flt(self.feedback)] if on else [])
        self.bus.set_filters(flts)

    def _on_status(self, data, stamp_s: float):
        d = self.st.decode(data, decode_choices=False)
        s = types.SimpleNamespace(**d)
        s.t_wall = time.monotonic()
        if self.realtime:
            # real time: the kernel's receive time of the frame on this socket (SO_TIMESTAMPNS,
            # CLOCK_REALTIME), as the firmware over LCM stamps its status with its wall clock; the
            # simulator's truth is on that clock too (utime_base + simulated time)
            s.utime = stamp_s * 1e6
        else:
            # lockstep: fw_step k runs at k ms of simulated time (the drives' seq from 0), cycles = k + 1 after it
            s.utime = (d["cycles"] - 1) * PERIOD_S * 1e6
        s.period_mean_us, s.period_max_error_us, s.step_max_us = d["period_mean"], d["period_max_error"], d["step_max"]
        self.statuses.append(s)
        if d["cycles"] != self._progress[1]:
            self._progress = (s.t_wall, d["cycles"])

    def _on_frame(self, m):
        if m.arbitration_id == self.st.frame_id:
            self._on_status(m.data, m.timestamp)
        elif m.arbitration_id == self.feedback.frame_id:
            self.feedback_seen = True
        elif m.arbitration_id == self.box.frame_id:
            self.box_frames += 1
            b = self.box.decode(m.data, decode_choices=False)
            if b["valid"]:
                self.box_samples.append(types.SimpleNamespace(
                    valid=True, theta=b["theta"], capture_age=b["capture_age"],
                    position=[b["position_x"], b["position_y"], b["position_z"]],
                    quaternion=[b["quat_w"], b["quat_x"], b["quat_y"], b["quat_z"]]))

    def pump(self, timeout=0.0):
        """Takes in the torso bus's frames and the control channel's messages for `timeout` s."""
        end = time.monotonic() + timeout
        fds = [self.bus.fileno()] + ([self.lc.fileno()] if self.lc is not None else [])
        while True:
            ready, _, _ = select.select(fds, [], [], max(0.0, end - time.monotonic()))
            if self.lc is not None and self.lc.fileno() in ready:
                self.lc.handle_timeout(0)
            if self.bus.fileno() in ready:
                m = self.bus.recv(timeout=0)
                while m is not None:
                    self._on_frame(m)
                    m = self.bus.recv(timeout=0)
            if not ready or time.monotonic() >= end:
                return

    def check_alive(self, what):
        for name, (p, path) in self.procs.items():
            if p.poll() is not None:
                raise NoAnswer(f"{name} exited ({p.returncode}) while waiting for {what}; {path}:\n{tail(path)}")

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
                raise NoAnswer(f"waited {timeout:.0f} s for {what}; last FW_STATUS {self.status}")
            if timeout is None and now - self._progress[0] > self.stall_s:
                raise NoAnswer(f"the firmware's cycles stopped at {self._progress[1]} for {self.stall_s:.0f} s "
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
        self.seq = (self.seq + 1) & self.seq_mask
        seq = self.seq
        sig = {"command": COMMANDS[name], "sequence": seq, "box_kp": gains.get("box_kp", -1.0),
               "box_kd": gains.get("box_kd", -1.0), "joint_gain_scale": gains.get("joint_gain_scale", -1.0)}
        self.bus.send(self.can.Message(arbitration_id=self.cmd.frame_id, data=self.cmd.encode(sig),
                                       is_extended_id=False, is_fd=True, bitrate_switch=True))
        s = self.wait_status(lambda s: s.last_command_sequence == seq, f"the FW_STATUS after {name.upper()}", timeout)
        s = next(x for x in reversed(self.statuses) if x.last_command_sequence == seq)
        if s.last_refusal != 0:
            raise refused(name.upper(), s)
        return s

    def upload(self, plan: bytes):
        from exemplar.canbus.upload import CanUploader, UploadRefused, UploadTimeout

        up = CanUploader(self.up_bus, db=self.db)  # the DBC's UploadAckTimeoutMs, as every uploader
        t0 = time.monotonic()
        try:
            up.upload(plan)
        except UploadRefused as e:
            raise RunError(2, f"the firmware refused the plan over CAN: {e}")
        except UploadTimeout as e:
            raise NoAnswer(f"plan upload over CAN: {e}")
        return {"frames": up.sent_frames, "resends": up.resends, "seconds": time.monotonic() - t0}


def cpu_seconds(p) -> float | None:
    """User + system CPU time of a running child (from /proc), s."""
    try:
        f = pathlib.Path(f"/proc/{p.pid}/stat").read_text().rsplit(")", 1)[1].split()
        return (int(f[11]) + int(f[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, IndexError, ValueError):
        return None


def decode_candump(out: pathlib.Path) -> dict:
    """OUT/candump.txt from OUT/candump.log by exemplar.canbus.decode; its summary line."""
    with open(out / "candump.txt", "w") as f:
        r = subprocess.run([sys.executable, "-m", "exemplar.canbus.decode", str(out / "candump.log")],
                           stdout=f, stderr=subprocess.PIPE, text=True)
    return {"rc": r.returncode, "summary": r.stderr.strip().splitlines()[-1] if r.stderr.strip() else ""}



class CanLink(Link):
    name = "CAN"
    box_wait_what = "valid BOX_STATE frames from the vision node"
    box_seen_where = " on CAN"
    box_samples_noun = "BOX_STATE samples"
    retry_pause = 0.1

    def __init__(self, args, out, wall0=None):
        super().__init__(args, out, wall0)
        self.start_timeout = args.timeout_s  # the answer to START comes by the firmware's pace (QEMU: slow)
        self.ifaces = os.environ.get("EXEMPLAR_CAN_IF", CAN_IF_DEFAULT).split(",")
        self.procs, self.logs, self.host = {}, [], None
        self.scratch = self.dump_f = None
        self.upload_stats = None
        self.rcs, self.cpu = {}, {}
        self.steps0 = self.steps1 = None
        self.iso = None
        # lockstep: clock grants over the simulator's control channel; real time: the wall clock
        self.clocked = not args.realtime
        self.window_us = None  # real time: the status times (CLOCK_REALTIME us) the run is judged between

    def check(self) -> None:
        self.choose_rt_cpu()
        if getattr(self.args, "isolation", "auto") == "netns":
            raise RunError(2, "--transport can: --isolation netns cannot be had, the CAN buses are in this "
                              "network namespace; the simulator's clock channel takes url isolation (auto, url)")
        if len(self.ifaces) != 5:
            raise RunError(2, f"EXEMPLAR_CAN_IF must name the five buses in order, got {self.ifaces}")
        missing = [i for i in self.ifaces if not pathlib.Path("/sys/class/net", i).exists()]
        if missing:
            raise RunError(2, f"CAN interface(s) {', '.join(missing)} not found: run inside "
                              f"`tests/vcan/run.sh --buses 5 -- ...` (vcan0..vcan4)")

    # -- the parts ----------------------------------------------------------------
    def start(self, first_posture) -> None:
        args, out, ifaces = self.args, self.out, self.ifaces
        can_if = ",".join(ifaces)
        # candump -L and the truth log go to a local scratch folder and are moved into OUT at the
        # end: in the VM OUT is a 9p share, and candump, which flushes every frame, spent ~285 us
        # of CPU per frame writing there (as much CPU as the simulator) against ~1 us on tmpfs
        self.scratch = pathlib.Path(tempfile.mkdtemp(prefix="exemplar-run-can-"))
        truth_log, dump_log = self.scratch / "run.lcm", self.scratch / "candump.log"
        self.truth_path = out / "run.lcm"  # once stop() has moved it there (result.json "reproducibility")
        for f in ("run.lcm", "candump.log"):
            (out / f).unlink(missing_ok=True)
        self.dump_f = open(dump_log, "w")
        self.logs.append(self.dump_f)
        # -r: a big receive buffer, and a higher priority where allowed (root, as in the VM):
        # under TCG candump falls behind the buses by thousands of frames otherwise
        nice = ["nice", "-n", "-5"] if os.geteuid() == 0 else []
        self.procs["candump"] = (subprocess.Popen([*nice, "candump", "-L", "-r", "33554432", *ifaces], stdout=self.dump_f,
                                                  stderr=subprocess.DEVNULL), dump_log)
        fw_log = open(out / "fw.log", "w")
        self.logs.append(fw_log)
        # Lockstep waits long for the other side (a stalled vCPU under TCG, a loaded host);
        # a step whose 17 FEEDBACK frames are split by a stall waits for the rest. Real time:
        # the firmware's own 1 kHz timer (SCHED_FIFO 80 where allowed), on the simulator's CPU.
        fw_args = [str(BIN / "exemplar-fw"), "--transport", "can", "--can-if", can_if, "--approach-s", str(args.approach_s)]
        if not args.realtime:
            fw_args += ["--lockstep", "--lockstep-timeout-s", str(args.lockstep_timeout_s),
                        "--can-step-timeout-s", str(args.lockstep_timeout_s)]
        pin = self.rt_cpu_args()
        fw_args += pin + list(getattr(args, "fw_arg", None) or ())
        self.procs["exemplar-fw"] = (subprocess.Popen(fw_args, stdout=fw_log, stderr=subprocess.STDOUT), out / "fw.log")
        lc = self._control_channel()
        self.host = host = CanHost(ifaces[0], float(args.timeout_s), self.procs, lc, realtime=args.realtime)
        self.box_samples = host.box_samples
        host.wait_status(lambda s: True, "the firmware's first FW_STATUS", timeout=args.timeout_s)
        self.mark("firmware_up")
        sim_log = open(out / "sim.log", "w")
        self.logs.append(sim_log)
        wait_s = str(args.lockstep_timeout_s)
        sim_args = [str(BIN / "exemplar-sim"), "--transport", "can", "--can-if", can_if, "--brakes",
                    "--plan", str(first_posture), "--target", str(args.target), "--scene", str(args.scene),
                    "--lcm-url", self.iso.url, "--log-truth", str(truth_log)]
        # real time, as over LCM: the wall clock's 1 kHz, SCHED_FIFO 70 where allowed, the default
        # 100 ms command watchdog; the control channel carries only its final sim_timing_t
        sim_args += (["--fifo"] + pin if args.realtime else
                     ["--lockstep", "--clock-grants", "--command-timeout-s", wait_s, "--can-bus-grace-s", wait_s])
        if args.scenario:
            sim_args += ["--scenario", str(args.scenario)]
        sim_args += list(getattr(args, "sim_arg", None) or ())
        self.procs["exemplar-sim"] = (subprocess.Popen(sim_args, stdout=sim_log, stderr=subprocess.STDOUT), out / "sim.log")
        if args.realtime:  # the timer counts cycles anyway: wait for a drive's first FEEDBACK on the bus
            host.watch_feedback(True)
            host.wait(lambda: host.feedback_seen, "the simulator's first FEEDBACK frame", timeout=args.timeout_s * 3)
            host.watch_feedback(False)
            host.wait_status(lambda s: True, "the firmware's FW_STATUS after the first FEEDBACK", timeout=args.timeout_s)
        else:
            host.wait_status(lambda s: s.cycles >= 1, "the first FEEDBACK set reaching the firmware",
                             timeout=args.timeout_s * 3)
        self.steps0 = (host.status.t_wall, host.status.cycles)
        self.window_us = [host.status.utime, None]
        self.mark("simulator_up")

    def _control_channel(self):
        """The simulator's control channel: LCM on a URL and multicast port of this run's own
        (two CAN runs share a VM's loopback), only its channels let through to this process."""
        from exemplar.procs.isolation import IsolationError, isolate
        from exemplar.procs.lcm_filter import only_channels

        try:
            self.iso = isolate("url")
        except IsolationError as e:
            raise RunError(2, f"the simulator's clock channel: {e}")
        log(f"the simulator's control channel ({'its final count' if self.args.realtime else 'clock grants'}): "
            f"{self.iso.describe()}")
        lc = self.iso.lcm()
        self.sim_control = SimControl(lc)
        only_channels(lc, self.iso.url, SIM_CONTROL_CHANNELS)
        return lc

    def held(self, until_us: int) -> bool:
        # and a FW_STATUS of the held step (cycles = step + 1): everything the simulator sent on
        # the torso bus before holding is in this process's socket ahead of it (module doc)
        s = self.host.status
        return super().held(until_us) and s is not None and s.cycles >= until_us // 1000 + 1

    def mark(self, phase: str) -> None:
        super().mark(phase)
        if phase == "settled" and self.host is not None and self.host.status is not None:
            self.steps1 = (self.host.status.t_wall, self.host.status.cycles)
            if self.window_us is not None:
                self.window_us[1] = self.host.status.utime

    def stop(self) -> None:
        procs, out = self.procs, self.out
        for name in ("exemplar-sim", "exemplar-fw", "candump"):
            if name in procs:
                self.cpu[name] = cpu_seconds(procs[name][0])
        for name in ("exemplar-sim", "exemplar-fw"):
            if name in procs:
                self.rcs[name] = stop_process(procs[name][0], 10.0)
        if self.host is not None:
            end = time.monotonic() + 1.0  # the simulator's sim_timing_t, published as it exits
            self.host.pump(0.1)
            while self.sim_control is not None and self.sim_control.timing is None and time.monotonic() < end:
                self.host.pump(0.05)
            self.host.close()
        if "candump" in procs:
            self.dump_f.flush()
            wait_quiet(procs["candump"][1])  # candump writes what is still queued in its sockets
            self.rcs["candump"] = stop_process(procs["candump"][0], 10.0)
        for f in self.logs:
            f.close()
        if self.scratch is not None:
            for f in (self.scratch / "run.lcm", self.scratch / "candump.log"):
                if f.exists():
                    shutil.move(str(f), str(out / f.name))
            shutil.rmtree(self.scratch, ignore_errors=True)
        if self.iso is not None:
            self.iso.close()
        if self.args.realtime:
            self._log_realtime()

    def _log_realtime(self) -> None:
        """Real time, however the run ended: which part kept 1 kHz, on one line of the log (the
        firmware's overruns, its periods measured on the bus since the simulator came up, the
        simulator's own account, each process's CPU seconds)."""
        s = self.host.status if self.host is not None else None
        if s is None:
            return
        st = self.cycle_periods([s]) if self.window_us is not None else None
        sim = next((ln.strip().removeprefix("exemplar-sim: ") for ln in tail(self.out / "sim.log", 40).splitlines()
                    if "exemplar-sim: real time:" in ln), "no account from the simulator")
        cpu = ", ".join(f"{k} {v:.1f}" for k, v in {**self.cpu, "host": sum(os.times()[:2])}.items() if v is not None)
        log(f"real time over CAN: firmware {s.cycles} cycles, {s.overruns} overruns ({100 * s.overruns / max(s.cycles, 1):.2f} %)"
            + (f"; on the bus since the simulator came up: {st['periods']} periods, error p50 {st['period_error_us_p50']:.0f} us, "
               f"p99 {st['period_error_us_p99']:.0f} us, max {st['period_error_us_max']:.0f} us, {st['late_cycles']} cycles "
               f"more than a period late ({100 * st['late_fraction']:.2f} %)" if st and st["periods"] else "")
            + f"; simulator: {sim}; CPU s: {cpu}")

    # -- the firmware's status ----------------------------------------------------
    @property
    def status(self):
        return self.host.status if self.host else None

    def pump(self, seconds: float) -> None:
        self.host.pump(seconds)

    def wait(self, pred, what, timeout=None):
        # on progress (the firmware's cycles), not on the sequence's wall-time expectation
        return self.host.wait(pred, what)

    def wait_status(self, pred, what, timeout=None):
        return self.host.wait_status(pred, what)

    # -- commands and the plan ------------------------------------------------------
    def command(self, name, timeout=None, **gains):
        return self.host.command(name, self.args.timeout_s if timeout is None else timeout, **gains)

    def upload(self, plan: bytes) -> dict:
        host = self.host
        host.bus.set_filters([{"can_id": host.st.frame_id, "can_mask": 0x7FF, "extended": False}])
        up = host.upload(plan)
        log(f"  {up['frames']} UPLOAD_DATA frames, {up['resends']} resends, {up['seconds']:.1f} s")
        self.upload_stats = up
        return up

    def wait_approach(self, armed) -> None:
        self.host.wait_status(lambda s: s.cycles >= armed.cycles + (self.args.approach_s + CONTACT_RAMP_S) / PERIOD_S + 2,
                              "the approach and the guarded close")

    def fault_detail(self, status) -> str:
        return f", fault_node {status.fault_node}"

    # -- after the run ------------------------------------------------------------
    def records(self):
        from exemplar.run.judge import read_log

        truth, _, timing = read_log(self.out / "run.lcm")
        return truth, self.host.statuses, (self.sim_control.timing if self.sim_control else None) or timing

    def cycle_periods(self, statuses):
        """Real time: the firmware's cycle periods measured from OUT/candump.log (the SERVO_TORSO
        frames' receive times, exemplar.canbus.cycle_periods) between the simulator's first
        FEEDBACK and the last judged status; None in lockstep (the bus then keeps no clock)."""
        from exemplar.canbus.cycle_periods import period_stats, servo_stamps

        if not self.args.realtime or self.window_us is None or not (self.out / "candump.log").exists():
            return None
        end_us = statuses[-1].utime if statuses else self.window_us[1]
        ts, seq = servo_stamps(self.out / "candump.log", self.ifaces[0])
        return period_stats(ts, seq, PERIOD_S, self.window_us[0] * 1e-6, end_us * 1e-6 if end_us else None)

    def report(self, out, run: dict) -> None:
        statuses, upload, ifaces = self.host.statuses, self.upload_stats, self.ifaces
        (t_steps0, c_steps0), (t_steps1, c_steps1) = self.steps0, self.steps1
        steps_per_s = (c_steps1 - c_steps0) / max(t_steps1 - t_steps0, 1e-9)
        rt = bool(self.args.realtime)
        can = {"interfaces": ifaces, "upload": upload, "plan_duration_s": run["duration"], "statuses": len(statuses),
               "box_state_frames": self.host.box_frames, "mode": "realtime" if rt else "lockstep",
               ("realtime_cycles" if rt else "lockstep_steps"): c_steps1 - c_steps0,
               "steps_per_s": steps_per_s, "wall_s_per_sim_s": 1.0 / (steps_per_s * PERIOD_S),
               "fault_node": statuses[-1].fault_node if statuses else None,
               "rx_errors": statuses[-1].rx_errors if statuses else None,
               "can_tx_dropped": statuses[-1].can_tx_dropped if statuses else None,
               "phases_wall_s": self.phases, "cpu_s": {**self.cpu, "host (python)": round(sum(os.times()[:2]), 2)},
               "exit_codes": self.rcs, "vm": os.environ.get("EXEMPLAR_VCAN_VM") == "1"}
        if rt:  # the simulator's own account of its 1 kHz: late steps, slipped wall time, the longest step
            can["sim_realtime"] = next((ln.strip() for ln in tail(out / "sim.log", 40).splitlines()
                                        if "exemplar-sim: real time:" in ln), None)
        if not can["vm"] or os.environ.get("EXEMPLAR_CAN_DECODE") == "1":
            can["decode"] = decode_candump(out)
        result = json.loads((out / "result.json").read_text())
        result["can"] = can
        (out / "result.json").write_text(json.dumps(result, indent=2))
        what = (f"{can['realtime_cycles']} firmware cycles on its timer at {steps_per_s:.0f} cycles/s" if rt else
                f"{can['lockstep_steps']} lockstep steps at {steps_per_s:.0f} steps/s "
                f"({can['wall_s_per_sim_s']:.1f} s of wall time per simulated s)")
        print(f"CAN: {what}; upload {upload['frames']} frames "
              f"in {upload['seconds']:.1f} s; candump in {out / 'candump.log'}"
              + (f" (decoded: {can['decode']['summary']})" if "decode" in can else
                 " (decode it on the host: python -m exemplar.canbus.decode)"))
