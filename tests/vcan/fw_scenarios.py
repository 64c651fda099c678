#!/usr/bin/env python3
"""The firmware's CAN scenarios of tests/python/test_fw_can_vcan.py, run inside
tests/vcan/run.sh (five vcan buses): the real exemplar-fw --transport can, the C
drive stand-in build/bin/exemplar-can-drive-emu, and this one Python process as
the host (FW_COMMAND, FW_STATUS, the plan upload of python/exemplar/canbus/upload.py).

    tests/vcan/run.sh --buses 5 --rw OUT -- python tests/vcan/fw_scenarios.py PLAN OUT [SCENARIO...]

Each scenario writes OUT/<name>.json (every FW_STATUS decoded, with the host's
wall time, and what the host did), the drives' log OUT/<name>.emu.log (one line
per lockstep step: inputs sent, SERVO torques received) and the firmware's
stderr OUT/<name>.fw.txt. The test then judges them.
  run       lockstep, no plan: upload cut after 300 frames, LOAD and ARM refused,
            the upload resumed, LOAD, ARM, START, 0.6 s of the plan; junk frames at step 50;
            every 10th box sample's frames sent again late; the drives stopped (SIGSTOP)
            for STALL_S in the plan, as a loaded machine stops them: the torques must not change
  silent    lockstep, --plan: ARM; drive node 9 goes silent after 100 torque steps
  error     lockstep, --plan: ARM; drive node 12 reports error_bits 0x2 in its heartbeat; RESET
  flood     lockstep, --plan: ARM (a long approach); node 40 floods vcan0 for 3 s
  realtime  the timer (200 Hz: see realtime()), --plan: the drives answer every SERVO; ARM;
            2 s quiet, 2 s of node 40 flooding
"""
import json
import pathlib
import signal
import subprocess
import sys
import time

from exemplar.canbus.layout import Layout
from exemplar.formats.fw_codes import Cmd, State  # the .venv's python: exemplar is installed (editable)
from exemplar.procs.process import stop_process

ROOT = pathlib.Path(__file__).resolve().parents[2]
BIN = ROOT / "build" / "bin"
FW = BIN / "exemplar-fw"
EMU = BIN / "exemplar-can-drive-emu"
LAY = Layout.default()
FLOOD_NODE = 40  # a node id the DBC does not have: another device on the bus, babbling HEARTBEATs
FLOOD_ID = LAY.can_id(FLOOD_NODE, LAY.cmds["HEARTBEAT"])
RT_RATE = 200
GAINS = {"box_kp": 1.0, "box_kd": 0.1, "joint_gain_scale": 0.1}
RUN_TORQUE_STEPS = 850
STALL_S = 1.0  # run: the drives stopped this long (wall s), more than exemplar-fw's default --lockstep-timeout-s 0.5
# run, flood: exemplar-fw --lockstep-timeout-s. Beside a CPU hog a TCG vCPU stalls for tenths of a
# second; at the default 0.5 s the firmware then stepped on its own timer, without a joint state:
# steps the same inputs do not have (one stale joint state in a flood run, torques off for
# hundreds of steps in a run). The escape hatch is for a real absence.
LOCKSTEP_TIMEOUT_S = 5


class Host:
    def __init__(self):
        import can
        import cantools

        from exemplar.canbus.upload import DBC
        self.can = can
        self.db = cantools.database.load_file(str(DBC))
        self.st = self.db.get_message_by_name("FW_STATUS")
        self.cmd = self.db.get_message_by_name("FW_COMMAND")
        ack = self.db.get_message_by_name("UPLOAD_ACK")
        self.bus = can.Bus(interface="socketcan", channel="vcan0", fd=True,
                           can_filters=[{"can_id": self.st.frame_id, "can_mask": 0x7FF, "extended": False}])
        self.up_bus = can.Bus(interface="socketcan", channel="vcan0", fd=True,
                              can_filters=[{"can_id": ack.frame_id, "can_mask": 0x7FF, "extended": False}])
        self.seq = 0
        self.statuses = []

    def pump(self, timeout=0.0):
        end = time.monotonic() + timeout
        while True:
            m = self.bus.recv(timeout=max(0.0, end - time.monotonic()))
            if m is None:
                return
            s = self.st.decode(m.data, decode_choices=False)
            s["t"] = time.monotonic()
            self.statuses.append(s)
            if time.monotonic() >= end:
                return

    def wait(self, pred, timeout, what):
        end = time.monotonic() + timeout
        n = len(self.statuses)
        while time.monotonic() < end:
            for s in self.statuses[n:]:
                if pred(s):
                    return s
            n = len(self.statuses)
            self.pump(0.05)
        raise SystemExit(f"fw_scenarios: waited {timeout} s for {what}; last status "
                         f"{self.statuses[-1] if self.statuses else None}")

    def command(self, name, timeout=3.0, **gains):
        code = int(Cmd[name.upper()])
        self.seq = (self.seq + 1) & LAY.command_sequence_mask  # FW_COMMAND.sequence wraps
        sig = {"command": code, "sequence": self.seq, "box_kp": gains.get("box_kp", -1.0),
               "box_kd": gains.get("box_kd", -1.0), "joint_gain_scale": gains.get("joint_gain_scale", -1.0)}
        self.bus.send(self.can.Message(arbitration_id=self.cmd.frame_id, data=self.cmd.encode(sig),
                                       is_extended_id=False, is_fd=True, bitrate_switch=True))
        seq = self.seq
        return self.wait(lambda s: s["last_command_sequence"] == seq, timeout, f"the status after {name}")

    def upload(self, plan, **kw):
        from exemplar.canbus.upload import CanUploader, UploadRefused
        up = CanUploader(self.up_bus, db=self.db)
        t0 = time.monotonic()
        try:
            ack = up.upload(plan, **kw)
        except UploadRefused as e:
            ack = e.ack
        return {"ack": ack, "frames": up.sent_frames, "resends": up.resends, "seconds": time.monotonic() - t0}


class Scenario:
    """exemplar-fw first (the host waits for its first FW_STATUS), then the drives."""

    def __init__(self, host, out, name, fw_args, emu_args, emu_prefix=()):
        self.host, self.out, self.name = host, out, name
        self.rec = {"name": name, "fw_args": list(map(str, fw_args)), "emu_args": list(map(str, emu_args))}
        self.fw_out = open(out / f"{name}.fw.txt", "w")
        host.statuses = []
        self.t0 = time.monotonic()
        self.fw = subprocess.Popen([str(FW), "--transport", "can", *map(str, fw_args)],
                                   stdout=self.fw_out, stderr=subprocess.STDOUT)
        host.wait(lambda s: True, 10.0, f"{name}: the firmware's first FW_STATUS")
        mode = emu_args[0]
        extra = ["--log", str(out / f"{name}.emu.log")]
        self.rec["t0_us"] = int(self.t0 * 1e6)  # CLOCK_MONOTONIC, as the drives' log
        self.emu_out = open(out / f"{name}.emu.txt", "w")
        self.emu = subprocess.Popen([*emu_prefix, str(EMU), mode, *extra, *map(str, emu_args[1:])],
                                    stdout=self.emu_out, stderr=subprocess.STDOUT)

    def finish(self):
        self.rec["emu_rc"] = stop_process(self.emu)
        self.host.pump(0.15)
        self.rec["fw_rc"] = stop_process(self.fw)
        self.host.pump(0.1)
        self.rec["statuses"] = [{**s, "t": s["t"] - self.t0} for s in self.host.statuses]
        self.rec["seconds"] = time.monotonic() - self.t0
        (self.out / f"{self.name}.json").write_text(json.dumps(self.rec, indent=0))
        print(f"fw_scenarios: {self.name}: {self.rec['seconds']:.1f} s, emu rc {self.rec['emu_rc']}, "
              f"fw rc {self.rec['fw_rc']}", flush=True)


def q0_arg(plan_path):
    from exemplar.formats.plan_table import read_plan
    return ",".join(f"{x:.6f}" for x in read_plan(plan_path)["q"][0])


def run(host, out, plan_path, q0):
    plan = pathlib.Path(plan_path).read_bytes()
    # a step waits up to 5 s for its 17 FEEDBACK frames: on a loaded host a TCG vCPU can
    # stall for tenths of a second, and this run must have a joint state in every step
    sc = Scenario(host, out, "run", ["--lockstep", "--approach-s", "0.2", "--contact-ramp-s", "0", "--can-step-timeout-s", "5",
                                     "--lockstep-timeout-s", LOCKSTEP_TIMEOUT_S],
                  ["lockstep", "--q0", q0, "--junk-at", 50, "--stop-after-torque", RUN_TORQUE_STEPS,
                   "--repeat-box-every", 10])
    r = sc.rec
    r["cut"] = host.upload(plan, stop_after_frames=300)
    r["load_after_cut"] = host.command("load")
    r["arm_after_cut"] = host.command("arm")
    r["resumed"] = host.upload(plan)
    r["load"] = host.command("load")
    # the drives' robot does not move (it stays at q(0) + a wiggle): soft gains, so the plan's
    # first 0.6 s stays inside the effort limits whatever gains the plan carries
    r["gains"] = host.command("set_gains", **GAINS)
    r["arm"] = host.command("arm")
    c_arm = r["arm"]["cycles"]
    host.wait(lambda s: s["cycles"] >= c_arm + 260, 30.0, "the approach (0.2 s) to be over")
    r["start"] = host.command("start")
    c_start = r["start"]["cycles"]
    host.wait(lambda s: s["cycles"] >= c_start + 150, 30.0, "150 steps of the plan")
    sc.emu.send_signal(signal.SIGSTOP)  # the drives stall, as under load; the firmware must wait
    host.pump(STALL_S)
    sc.emu.send_signal(signal.SIGCONT)
    r["stall"] = {"seconds": STALL_S, "after_cycles": host.statuses[-1]["cycles"]}
    # the drives stop by themselves RUN_TORQUE_STEPS after ARM (~0.5 s of the plan): their
    # robot does not move, so a longer run ends in a torque-limit fault sooner or later
    host.wait(lambda s: sc.emu.poll() is not None, 60.0, "the drives' last step")
    sc.finish()


def flooder(bus, seconds):
    """Node 40 at the socket's full rate, niced: on a robot it is another device, not our CPU."""
    f = subprocess.run(["nice", "-n", "19", str(EMU), "flood", bus, hex(FLOOD_ID), str(seconds)],
                       capture_output=True, text=True)
    return f.stdout + f.stderr


def fault(host, out, plan_path, q0, name, emu_fault):
    sc = Scenario(host, out, name, ["--lockstep", "--plan", plan_path, "--approach-s", "5", "--can-step-timeout-s", "0.2"],
                  ["lockstep", "--q0", q0, *emu_fault, "--after-torque", 100])
    r = sc.rec
    # on vcan2 (r_forearm): node 9's FEEDBACK, SERVO_R_FOREARM, FW_HEARTBEAT; a big receive
    # buffer, as candump is slow under TCG and would drop frames otherwise
    dump = subprocess.Popen(["candump", "-L", "-r", "8388608", "vcan2,129:7FF,003:7FF,7C1:7FF"],
                            stdout=open(out / f"{name}.candump.log", "w"))
    host.wait(lambda s: s["cycles"] > 20, 10.0, f"{name}: the first steps")
    r["arm"] = host.command("arm")
    r["fault"] = host.wait(lambda s: s["state"] == State.FAULT, 20.0, f"{name}: FAULT")
    host.pump(0.6)
    if name == "error":
        r["reset"] = host.command("reset")
        host.pump(0.5)
    sc.finish()
    time.sleep(0.5)  # candump (slow under TCG) reads what is still queued; SIGTERM ends it at once
    stop_process(dump)


def flood(host, out, plan_path, q0):
    # a step waits up to 5 s for its feedback: under TCG on a loaded host a starved process
    # can stall for tenths of a second, which is not what this scenario is about
    sc = Scenario(host, out, "flood", ["--lockstep", "--plan", plan_path, "--approach-s", "60",
                                       "--can-step-timeout-s", "5", "--lockstep-timeout-s", LOCKSTEP_TIMEOUT_S],
                  ["lockstep", "--q0", q0])
    r = sc.rec
    host.wait(lambda s: s["cycles"] > 20, 10.0, "flood: the first steps")
    r["arm"] = host.command("arm")
    host.pump(2.0)
    r["flood_out"] = flooder("vcan0", 3)
    host.pump(1.0)
    sc.finish()


def realtime(host, out, plan_path, q0):
    # the drives are hardware on a robot: here they get a real-time priority (below the
    # firmware's 80), or a Python process sharing their vCPU under TCG delays them by ms
    # 200 Hz: under TCG one process answering for all 17 drives (17 frames, ~20-50 us per
    # syscall) and the VM's timer (ms of lateness) do not fit a 1 ms cycle; the protocol
    # does not depend on the rate
    sc = Scenario(host, out, "realtime", ["--plan", plan_path, "--approach-s", "60", "--rate-hz", RT_RATE],
                  ["echo", "--q0", q0, "--duration-s", "30"], emu_prefix=["chrt", "-f", "70"])
    r = sc.rec
    host.wait(lambda s: s["cycles"] > 50, 10.0, "realtime: the first cycles")
    for _ in range(5):  # a joint state at most 2 cycles old is needed; TCG can stall the drives
        r["arm"] = host.command("arm")
        if r["arm"]["state"] == State.ARMED:
            break
        host.pump(0.2)
    host.pump(2.0)
    r["flood_out"] = flooder("vcan0", 2)
    host.pump(0.5)
    sc.finish()


def main():
    plan_path, out = sys.argv[1], pathlib.Path(sys.argv[2])
    which = sys.argv[3:] or ["run", "silent", "error", "flood", "realtime"]
    t0 = time.monotonic()
    host = Host()
    q0 = q0_arg(plan_path)
    print(f"fw_scenarios: host ready in {time.monotonic() - t0:.1f} s", flush=True)
    for name in which:
        if name == "run":
            run(host, out, plan_path, q0)
        elif name == "silent":
            fault(host, out, plan_path, q0, "silent", ["--silence-node", 9])
        elif name == "error":
            fault(host, out, plan_path, q0, "error", ["--error-node", 12])
        elif name == "flood":
            flood(host, out, plan_path, q0)
        elif name == "realtime":
            realtime(host, out, plan_path, q0)
        else:
            raise SystemExit(f"fw_scenarios: unknown scenario {name}")
    (out / "done").write_text(f"{time.monotonic() - t0:.1f}\n")


if __name__ == "__main__":
    main()
