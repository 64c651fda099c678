"""Plan upload over CAN FD: the block transfer of can/exemplar.dbc (can/README.md).

    up = CanUploader(bus)                  # bus: a python-can Bus on the torso interface (fd=True)
    ack = up.upload(plan_bytes)            # -> {"status": "COMPLETE", ...} or raises UploadRefused / UploadTimeout

Frames: UPLOAD_BEGIN (upload_id, total_size, plan_crc), UPLOAD_DATA (upload_id,
frame_index, F bytes at offset F * frame_index), UPLOAD_ACK (upload_id, status,
next_offset, reason), with F = the DBC's UploadFrameBytes. UploadBlockFrames data
frames make a block; the firmware acknowledges every completed block (OK,
next_offset = end of the block), the end of the plan (COMPLETE after the
whole-plan CRC-32 and the table checks, or REFUSED with the reason), and the first
frame after a gap (RESEND, next_offset = the first missing byte). A BEGIN with the
id, size and CRC of an unfinished upload is a probe: its ACK's next_offset says
where to go on (resume); the uploader probes when no ACK came within
UploadAckTimeoutMs. It sends data frames no faster than UPLOAD_DATA's BudgetHz
(the bus-load budget). The status codes are UPLOAD_ACK.status's choices. Every
number is read from the DBC (exemplar.canbus.layout); the module-level names
OK, RESEND, COMPLETE, REFUSED, FRAME_BYTES, BLOCK_FRAMES, BLOCK_BYTES are those
of can/exemplar.dbc, looked up on first use.

UploadReceiver is the firmware side as a pure state machine (no bus): the
reference for the firmware's CAN port (which maps BEGIN to a probe chunk and
each UPLOAD_DATA to a chunk of firmware/core's fw_upload_chunk) and the stand-in
firmware of the vcan tests.
"""
from __future__ import annotations

import struct
import time
import zlib

from exemplar.canbus.layout import DBC, Layout
from exemplar.formats.upload_id import default_upload_id

from exemplar.formats.plan_table import Reason

__all__ = ["DBC", "Protocol", "UploadRefused", "UploadTimeout", "UploadReceiver", "CanUploader", "can_upload_id",
           "plan_crc", "data_frames", "REASON_SIZE", "REASON_CRC",
           "OK", "RESEND", "COMPLETE", "REFUSED", "STATUS", "FRAME_BYTES", "BLOCK_FRAMES", "BLOCK_BYTES"]
REASON_SIZE = int(Reason.SIZE_MISMATCH)  # plan table reason codes (docs/plan-format.md)
REASON_CRC = int(Reason.CRC_MISMATCH)


class Protocol:
    """The upload's numbers from a DBC layout: frame and block size, status codes, timing."""

    def __init__(self, lay: Layout):
        self.layout = lay
        self.frame_bytes = lay.upload_frame_bytes
        self.block_frames = lay.upload_block_frames
        self.block_bytes = lay.upload_block_bytes
        self.codes = lay.choices("UPLOAD_ACK", "status")          # {"OK": 0, "RESEND": 1, ...}
        self.OK, self.RESEND = self.codes["OK"], self.codes["RESEND"]
        self.COMPLETE, self.REFUSED = self.codes["COMPLETE"], self.codes["REFUSED"]
        self.status_names = {v: k for k, v in self.codes.items()}
        self.id_bits = lay.message("UPLOAD_BEGIN").get_signal_by_name("upload_id").length
        self.frame_gap_s = 1.0 / float(lay.message("UPLOAD_DATA").dbc.attributes["BudgetHz"].value)
        self.ack_timeout_s = lay.upload_ack_timeout_s

    _default = None

    @classmethod
    def default(cls):
        if cls._default is None:
            cls._default = cls(Layout.default())
        return cls._default


def __getattr__(name):  # PEP 562: the module-level names of can/exemplar.dbc, on first use
    p = Protocol.default()
    values = {"OK": p.OK, "RESEND": p.RESEND, "COMPLETE": p.COMPLETE, "REFUSED": p.REFUSED, "STATUS": p.status_names,
              "FRAME_BYTES": p.frame_bytes, "BLOCK_FRAMES": p.block_frames, "BLOCK_BYTES": p.block_bytes}
    if name in values:
        return values[name]
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


class UploadRefused(Exception):
    def __init__(self, ack):
        super().__init__(f"upload refused: reason {ack['reason']} (next_offset {ack['next_offset']})")
        self.ack = ack


class UploadTimeout(Exception):
    pass


def can_upload_id(plan: bytes, proto: Protocol = None) -> int:
    """exemplar.formats.upload_id's one rule, as wide as the DBC's UPLOAD_BEGIN.upload_id (16 bits)."""
    return default_upload_id(plan, bits=(proto or Protocol.default()).id_bits)


def plan_crc(plan: bytes) -> int:
    """The plan's CRC-32 trailer (docs/plan-format.md: CRC-32 of bytes [0, total - 4), little-endian)."""
    return struct.unpack_from("<I", plan, len(plan) - 4)[0]


def data_frames(plan: bytes, upload_id: int, first: int = 0, proto: Protocol = None):
    """(frame_index, UPLOAD_DATA signal dict) from frame `first` to the end."""
    n = (proto or Protocol.default()).frame_bytes
    for k in range(first, (len(plan) + n - 1) // n):
        chunk = plan[k * n:(k + 1) * n].ljust(n, b"\0")
        sig = {"upload_id": upload_id, "frame_index": k}
        sig.update({f"data_{i:02d}": b for i, b in enumerate(chunk)})
        yield k, sig


class UploadReceiver:
    """The firmware side; feed it decoded BEGIN / DATA signals, send back the ACKs it returns."""

    def __init__(self, capacity=4 << 20, layout: Layout = None):
        self.capacity = capacity
        self.p = Protocol(layout) if layout else Protocol.default()
        self.status = None  # None: no upload; OK: in progress; COMPLETE; REFUSED
        self.upload_id = self.total = self.crc = self.next = self.reason = 0
        self.buf = bytearray()
        self.gap_reported = False
        self.stray = 0

    def _ack(self, status):
        return {"upload_id": self.upload_id, "status": status, "next_offset": self.next,
                "reason": self.reason if status == self.p.REFUSED else 0}

    def begin(self, s):
        same = (self.status is not None and s["upload_id"] == self.upload_id and s["total_size"] == self.total
                and s["plan_crc"] == self.crc)
        OK, REFUSED = self.p.OK, self.p.REFUSED
        if same and self.status != REFUSED:
            self.gap_reported = False
            return self._ack(self.status)          # probe: resume from next_offset
        self.upload_id, self.total, self.crc = s["upload_id"], s["total_size"], s["plan_crc"]
        self.next, self.buf, self.gap_reported, self.reason = 0, bytearray(), False, 0
        if self.total < 8 or self.total % 4 or self.total > self.capacity:
            self.status, self.reason = REFUSED, REASON_SIZE
            return self._ack(REFUSED)
        self.status = OK
        return self._ack(OK)

    def data(self, s):
        """The ACK to send for this UPLOAD_DATA, or None."""
        OK, RESEND, COMPLETE, REFUSED = self.p.OK, self.p.RESEND, self.p.COMPLETE, self.p.REFUSED
        FRAME_BYTES, BLOCK_BYTES = self.p.frame_bytes, self.p.block_bytes
        if self.status != OK or s["upload_id"] != self.upload_id:
            self.stray += 1
            return None
        offset = s["frame_index"] * FRAME_BYTES
        if offset != self.next:
            if offset > self.next and not self.gap_reported:
                self.gap_reported = True
                return self._ack(RESEND)
            return None                            # a duplicate, or the gap was reported already
        self.gap_reported = False
        n = min(FRAME_BYTES, self.total - offset)
        self.buf += bytes(s[f"data_{i:02d}"] for i in range(n))
        self.next += n
        if self.next == self.total:
            whole = zlib.crc32(bytes(self.buf[:-4])) & 0xFFFFFFFF
            ok = whole == self.crc == plan_crc(bytes(self.buf))
            self.status, self.reason = (COMPLETE, 0) if ok else (REFUSED, REASON_CRC)
            return self._ack(self.status)
        if self.next % BLOCK_BYTES == 0:
            return self._ack(OK)
        return None

    @property
    def plan(self):
        return bytes(self.buf) if self.status == self.p.COMPLETE else None


class CanUploader:
    """The host side on a python-can bus (the torso interface)."""

    def __init__(self, bus, db=None, frame_gap_s=None, timeout_s=None, retries=5):
        """db: a cantools Database (default can/exemplar.dbc); frame_gap_s: the pause after each data
        frame (default 1 / UPLOAD_DATA's BudgetHz); timeout_s: wait for an UPLOAD_ACK this long, then
        probe (default UploadAckTimeoutMs); retries: probes before UploadTimeout."""
        import can  # noqa: F401 (python-can: the bus's Message type)
        self.bus = bus
        self.p = Protocol(Layout(db)) if db is not None else Protocol.default()
        self.db = self.p.layout.db
        frame_gap_s = self.p.frame_gap_s if frame_gap_s is None else frame_gap_s
        timeout_s = self.p.ack_timeout_s if timeout_s is None else timeout_s
        self.begin_msg = self.db.get_message_by_name("UPLOAD_BEGIN")
        self.data_msg = self.db.get_message_by_name("UPLOAD_DATA")
        self.ack_msg = self.db.get_message_by_name("UPLOAD_ACK")
        self.frame_gap_s, self.timeout_s, self.retries = frame_gap_s, timeout_s, retries
        self.sent_frames = 0
        self.resends = 0

    def _send(self, msg, sig):
        import can
        # strict=False: the range checks cost 4x the packing, and bytes and indices cannot be out of range
        data = msg.encode(sig, strict=msg is not self.data_msg)
        self.bus.send(can.Message(arbitration_id=msg.frame_id, data=data, is_extended_id=False,
                                  is_fd=True, bitrate_switch=True))

    def _ack(self, upload_id, timeout):
        end = time.monotonic() + timeout
        while True:
            m = self.bus.recv(timeout=max(end - time.monotonic(), 0))
            if m is None:
                return None
            if m.arbitration_id == self.ack_msg.frame_id:
                a = self.ack_msg.decode(m.data, decode_choices=False)
                if a["upload_id"] == upload_id:
                    return a

    def _begin(self, plan, upload_id):
        for _ in range(self.retries):
            self._send(self.begin_msg, {"upload_id": upload_id, "total_size": len(plan), "plan_crc": plan_crc(plan)})
            a = self._ack(upload_id, self.timeout_s)
            if a is not None:
                return a
        raise UploadTimeout(f"no UPLOAD_ACK to UPLOAD_BEGIN {upload_id} after {self.retries} tries "
                            f"of {self.timeout_s} s (is the firmware on this bus?)")

    def upload(self, plan: bytes, upload_id=None, stop_after_frames=None):
        """Upload the plan; returns the COMPLETE ack. stop_after_frames: send only that many data
        frames and return None (a cut upload, for tests)."""
        OK, RESEND, COMPLETE, REFUSED = self.p.OK, self.p.RESEND, self.p.COMPLETE, self.p.REFUSED
        FRAME_BYTES, BLOCK_BYTES = self.p.frame_bytes, self.p.block_bytes
        upload_id = can_upload_id(plan, self.p) if upload_id is None else upload_id
        a = self._begin(plan, upload_id)
        tries = 0
        while True:
            if a["status"] == COMPLETE:
                return a
            if a["status"] == REFUSED:
                raise UploadRefused(a)
            nxt = a["next_offset"]
            block_end = min((nxt // BLOCK_BYTES + 1) * BLOCK_BYTES, len(plan))
            a = None
            for k, sig in data_frames(plan, upload_id, nxt // FRAME_BYTES, self.p):
                if k * FRAME_BYTES >= block_end:
                    break
                if stop_after_frames is not None and self.sent_frames >= stop_after_frames:
                    return None
                self._send(self.data_msg, sig)
                self.sent_frames += 1
                early = self._ack(upload_id, self.frame_gap_s)  # paces the frames, and hears a RESEND at once
                if early is not None and early["status"] != OK:
                    a = early
                    break
                if early is not None:
                    a = early
            if a is None:
                a = self._ack(upload_id, self.timeout_s)
            if a is None:                    # block end lost: ask where the firmware is
                tries += 1
                if tries > self.retries:
                    raise UploadTimeout(f"no UPLOAD_ACK for the block at {nxt} after {self.retries} probes")
                a = self._begin(plan, upload_id)
                continue
            if a["status"] == RESEND:
                self.resends += 1
                a = {**a, "status": OK}
            tries = 0
