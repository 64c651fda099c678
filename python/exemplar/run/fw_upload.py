"""Talks to exemplar-fw over LCM: plan upload in acknowledged chunks (resumable),
supervisor commands, and waiting for its status, each wait with a timeout that says
what it waited for. Used by the process tests and by later orchestration.

    link = FirmwareLink(lc)                 # lc: an lcm.LCM (e.g. NetNamespace.lcm())
    link.upload(open("plan.bin", "rb").read())   # -> plan_ack_t COMPLETE, or PlanRefused
    link.command("load")                    # -> fw_status_t, or CommandRefused
    link.command("arm"); link.wait_state("ARMED")
    link.command("start")

Upload protocol (firmware/README.md, "Plan upload"): the upload id defaults to 31 bits of
the plan's SHA-256 (default_upload_id), so an uploader that starts again after an interruption finds its own
upload: it first sends a probe (offset 0, length 0), the acknowledgement says how far the
firmware got (next_offset), and it goes on from there. Then stop-and-wait: each chunk is
acknowledged; RESEND moves back to next_offset (a lost chunk); no answer within `timeout`
resends the same chunk, up to `retries` times.

Command line (inside a namespace: `python -m exemplar.procs.netns -- python -m exemplar.run.fw_upload ...`):
    python -m exemplar.run.fw_upload [--url URL] upload PLAN.bin [--load]
    python -m exemplar.run.fw_upload [--url URL] {load,arm,start,abort,reset,status}
    python -m exemplar.run.fw_upload [--url URL] gains [--box-kp X] [--box-kd X] [--joint-scale X]
"""
from __future__ import annotations

import argparse
import os
import random
import select
import subprocess
import sys
import tempfile
import time

from exemplar.formats.fw_codes import Cmd, Fault, Mode, Refuse, State, Upload
from exemplar.formats.plan_table import Reason
from exemplar.formats.upload_id import default_upload_id  # the one rule, re-exported for callers
from exemplar.procs.process import stop_process

CH_COMMAND = "EXEMPLAR_FW_COMMAND"
CH_STATUS = "EXEMPLAR_FW_STATUS"
CH_CHUNK = "EXEMPLAR_PLAN_CHUNK"
CH_ACK = "EXEMPLAR_PLAN_ACK"
CH_JOINT_STATE = "EXEMPLAR_JOINT_STATE"
CH_JOINT_COMMAND = "EXEMPLAR_JOINT_COMMAND"
CH_BOX_STATE = "EXEMPLAR_BOX_STATE"
CH_TELEMETRY = "EXEMPLAR_TELEMETRY"

# The firmware's codes, by the names its callers have always used, derived from
# exemplar.formats.fw_codes (generated from fw_codes.h at build time: never copied here).
STATES = {s.value: s.name for s in State}
STATE_IDS = {v: k for k, v in STATES.items()}
FAULTS = {f.value: f.name.lower() for f in Fault}
FAULT_BITS = {v: k for k, v in FAULTS.items()}
REFUSALS = {r.value: r.name.lower() for r in Refuse if r != Refuse.NONE}
COMMANDS = {c.name.lower(): c.value for c in Cmd}
ACK_OK, ACK_RESEND, ACK_COMPLETE, ACK_REFUSED = Upload.OK, Upload.RESEND, Upload.COMPLETE, Upload.REFUSED
MODES = {m.value: m.name for m in Mode}


def reason_name(code: int) -> str:
    if code == 0:
        return "none"
    if code in REFUSALS:
        return REFUSALS[code]
    try:
        return Reason(code).name.lower()
    except ValueError:
        return f"unknown({code})"


def fault_names(bits: int) -> list[str]:
    return [name for bit, name in FAULTS.items() if bits & bit]


def describe(status) -> str:
    """One line of an fw_status_t."""
    if status is None:
        return "no fw_status_t received at all"
    return (f"state {STATES.get(status.state, status.state)}, faults 0x{status.fault_bits & 0xFFFFFFFF:x} "
            f"{fault_names(status.fault_bits)}, last refusal {status.last_refusal} ({reason_name(status.last_refusal)}), "
            f"command seq {status.last_command_sequence}, cycles {status.cycles}, upload {status.upload_id} "
            f"at {status.upload_next_offset} (status {status.upload_status})")


class FirmwareTimeout(TimeoutError):
    """Nothing came within the timeout; the message says what was awaited and what was last seen."""


class CommandRefused(RuntimeError):
    def __init__(self, command: str, status):
        self.command, self.status, self.reason = command, status, status.last_refusal
        super().__init__(f"firmware refused {command}: {self.reason} ({reason_name(self.reason)}); {describe(status)}")


class PlanRefused(ValueError):
    def __init__(self, ack):
        self.ack, self.reason = ack, ack.reason
        super().__init__(f"firmware refused the plan: reason {ack.reason} ({reason_name(ack.reason)})")


def _i32(u: int) -> int:
    u &= 0xFFFFFFFF
    return u - (1 << 32) if u >= 1 << 31 else u


class FirmwareLink:
    """Status/ack listener and command/upload sender on one lcm.LCM."""

    def __init__(self, lc):
        from exemplar_lcm.exemplar import fw_status_t, plan_ack_t

        self.lc = lc
        self.status = None
        self.statuses = 0
        self.history: list = []  # every fw_status_t received, in order
        self.acks: list = []
        self._sequence = random.randrange(1, 1 << 30)  # distinct from other links' sequences
        self._fw_status_t, self._plan_ack_t = fw_status_t, plan_ack_t
        self.extra: dict = {}
        lc.subscribe(CH_STATUS, self._on_status)
        lc.subscribe(CH_ACK, self._on_ack)

    def _on_status(self, channel, data):
        self.status = self._fw_status_t.decode(data)
        self.statuses += 1
        self.history.append(self.status)

    def _on_ack(self, channel, data):
        self.acks.append(self._plan_ack_t.decode(data))

    # -- receiving -------------------------------------------------------------
    def pump(self, timeout: float = 0.0) -> int:
        """Handles the messages that arrive within `timeout` s (at least those already waiting)."""
        n = 0
        end = time.monotonic() + timeout
        while True:
            left = max(0.0, end - time.monotonic())
            r, _, _ = select.select([self.lc.fileno()], [], [], left)
            if not r:
                return n
            self.lc.handle()
            n += 1

    def wait(self, predicate, timeout: float, what: str):
        """Pumps until predicate() is truthy; returns its value or raises FirmwareTimeout naming `what`."""
        end = time.monotonic() + timeout
        while True:
            v = predicate()
            if v:
                return v
            left = end - time.monotonic()
            if left <= 0:
                raise FirmwareTimeout(f"waited {timeout:g} s for {what}; last status: {describe(self.status)}")
            r, _, _ = select.select([self.lc.fileno()], [], [], left)
            if r:
                self.lc.handle()

    def wait_status(self, predicate, timeout: float = 2.0, what: str = "a matching fw_status_t"):
        start = self.statuses
        return self.wait(lambda: self.status if self.statuses > start and predicate(self.status) else None,
                         timeout, what)

    def wait_state(self, state: str, timeout: float = 2.0):
        want = STATE_IDS[state]
        if self.status is not None and self.status.state == want:
            return self.status
        return self.wait_status(lambda s: s.state == want, timeout, f"fw_status_t with state {state}")

    def wait_alive(self, timeout: float = 5.0):
        """The first status: the firmware is up and its LCM reaches us."""
        return self.wait(lambda: self.status, timeout, "the firmware's first fw_status_t (is exemplar-fw running "
                                                       "in this network namespace, on this LCM URL?)")

    # -- commands --------------------------------------------------------------
    def command(self, name: str, box_kp: float = -1.0, box_kd: float = -1.0, joint_gain_scale: float = -1.0,
                timeout: float = 2.0, check: bool = True):
        """Sends CMD_<name> and returns the status that answers it (its last_command_sequence);
        raises CommandRefused if check and the firmware refused it."""
        from exemplar_lcm.exemplar import fw_command_t

        self._sequence += 1
        seq = self._sequence
        m = fw_command_t()
        m.utime = int(time.time() * 1e6)
        m.sequence = seq
        m.command = COMMANDS[name]
        m.box_kp, m.box_kd, m.joint_gain_scale = box_kp, box_kd, joint_gain_scale
        self.lc.publish(CH_COMMAND, m.encode())
        s = self.wait_status(lambda s: s.last_command_sequence == seq, timeout,
                             f"the fw_status_t answering command {name} (sequence {seq})")
        if check and s.last_refusal != 0:
            raise CommandRefused(name, s)
        return s

    # -- upload ----------------------------------------------------------------
    def _chunk(self, upload_id, total, crc, offset, piece, timeout, retries):
        from exemplar_lcm.exemplar import plan_chunk_t

        m = plan_chunk_t()
        m.utime = int(time.time() * 1e6)
        m.upload_id, m.total_size, m.plan_crc, m.offset = upload_id, total, _i32(crc), offset
        m.length = len(piece)
        m.data = bytes(piece) + bytes(1024 - len(piece))
        data = m.encode()
        for attempt in range(retries + 1):
            n = len(self.acks)
            self.lc.publish(CH_CHUNK, data)
            try:
                return self.wait(lambda: next((a for a in self.acks[n:] if a.upload_id == upload_id), None), timeout,
                                 f"plan_ack_t for upload {upload_id} chunk at {offset} (+{len(piece)} bytes), "
                                 f"attempt {attempt + 1} of {retries + 1}")
            except FirmwareTimeout:
                if attempt == retries:
                    raise

    def upload(self, plan: bytes, upload_id: int | None = None, chunk: int = 1024, timeout: float = 0.5,
               retries: int = 5, stop_after: int | None = None, drop=(), check: bool = True):
        """Uploads plan bytes; returns the final plan_ack_t (COMPLETE), raises PlanRefused (if check).

        Test hooks: stop_after=N stops once N bytes are acknowledged (an interrupted upload: returns
        that ack); drop={i, ...} skips chunk i the first time (a lost chunk). self.sent_offsets lists
        the offsets of the chunks sent."""
        plan = bytes(plan)
        if not 0 < chunk <= 1024:
            raise ValueError("chunk must be 1..1024 bytes")
        total = len(plan)
        crc = int.from_bytes(plan[-4:], "little") if total >= 4 else 0
        uid = upload_id if upload_id is not None else default_upload_id(plan)
        drop = set(drop)
        self.sent_offsets = []
        ack = self._chunk(uid, total, crc, 0, b"", timeout, retries)  # probe: where are we?
        self.resumed_from = ack.next_offset if ack.status in (ACK_OK, ACK_RESEND) else 0
        while True:
            if ack.status == ACK_COMPLETE:
                return ack
            if ack.status == ACK_REFUSED:
                if check:
                    raise PlanRefused(ack)
                return ack
            offset = ack.next_offset
            if stop_after is not None and offset >= stop_after:
                return ack
            index = offset // chunk
            if index in drop and offset + chunk < total:
                drop.discard(index)
                offset += chunk  # chunk `index` is "lost": send the next one
            piece = plan[offset:offset + chunk]
            self.sent_offsets.append(offset)
            ack = self._chunk(uid, total, crc, offset, piece, timeout, retries)


class FirmwareProcess:
    """exemplar-fw started (inside a NetNamespace, or directly), its stderr kept in a log file."""

    def __init__(self, exe, args=(), ns=None, log_dir=None):
        self.log = tempfile.NamedTemporaryFile("w+", prefix="exemplar-fw-", suffix=".log", dir=log_dir, delete=False)
        argv = [str(exe), *map(str, args)]
        self.argv = argv
        self.proc = (ns.popen(argv, stdout=self.log, stderr=subprocess.STDOUT) if ns is not None
                     else subprocess.Popen(argv, stdout=self.log, stderr=subprocess.STDOUT))

    def output(self) -> str:
        self.log.flush()
        with open(self.log.name) as f:
            return f.read()

    def running(self) -> bool:
        return self.proc.poll() is None

    def stop(self, timeout: float = 5.0) -> int:
        return stop_process(self.proc, timeout)

    def close(self):
        self.stop()
        self.log.close()
        os.unlink(self.log.name)


def main(argv=None) -> int:
    import lcm

    ap = argparse.ArgumentParser(prog="python -m exemplar.run.fw_upload", allow_abbrev=False, description=__doc__.split("\n\n")[0])
    ap.add_argument("--url", default=None, help="LCM URL (default: LCM's)")
    ap.add_argument("--timeout-s", type=float, default=2.0, help="s to wait for each answer")
    sub = ap.add_subparsers(dest="cmd", required=True)
    up = sub.add_parser("upload", help="upload a plan table (resumes an interrupted upload of the same plan)")
    up.add_argument("plan")
    up.add_argument("--load", action="store_true", help="then CMD_LOAD")
    for name in ("load", "arm", "start", "abort", "reset", "status"):
        sub.add_parser(name)
    g = sub.add_parser("gains", help="CMD_SET_GAINS (negative: keep the plan's)")
    g.add_argument("--box-kp", type=float, default=-1.0, help="box servo kp, N m/rad")
    g.add_argument("--box-kd", type=float, default=-1.0, help="box servo kd, N m s/rad")
    g.add_argument("--joint-scale", type=float, default=-1.0, help="multiplies the plan's joint gains, dimensionless")
    a = ap.parse_args(argv)
    link = FirmwareLink(lcm.LCM(a.url) if a.url else lcm.LCM())
    try:
        link.wait_alive(a.timeout_s)
        if a.cmd == "upload":
            with open(a.plan, "rb") as f:
                ack = link.upload(f.read())
            print(f"uploaded {a.plan}: complete ({ack.next_offset} bytes, resumed from {link.resumed_from})")
            if a.load:
                print(describe(link.command("load", timeout=a.timeout_s)))
        elif a.cmd == "status":
            print(describe(link.status))
        elif a.cmd == "gains":
            print(describe(link.command("set_gains", a.box_kp, a.box_kd, a.joint_scale, timeout=a.timeout_s)))
        else:
            print(describe(link.command(a.cmd, timeout=a.timeout_s)))
    except (FirmwareTimeout, CommandRefused, PlanRefused) as e:
        print(f"fw_upload: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
