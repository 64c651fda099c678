"""The CAN protocol as code sees it, read from can/exemplar.dbc (the one source).

    from exemplar.canbus.layout import Layout
    lay = Layout.default()          # can/exemplar.dbc, loaded once (Layout.load(path) for another DBC)
    lay.joints (robot-model order), lay.buses (interface order), lay.joint("r_elbow").bus,
    lay.servo_message(bus), lay.message("R_ELBOW_FEEDBACK"), lay.db (cantools Database),
    lay.cmds {"HEARTBEAT": 1, ...}, lay.can_id(node_id, cmd), lay.node_of(id), lay.cmd_of(id),
    lay.upload_frame_bytes, lay.upload_block_frames, lay.upload_ack_timeout_s, lay.drive_watchdog_ms,
    lay.upload_id_mask, lay.command_sequence_mask (the counters' widths), lay.signal_mask(message, signal)

Every protocol number is a DBC attribute, none is a literal here: the database
attributes of CONSTANTS (IdNodeShift, UploadFrameBytes, ...), one `Cmd<Kind>`
database attribute per frame kind (the low IdNodeShift bits of its ids), and on
every message but the SERVO frames a `Cmd` attribute naming its kind's attribute.
Loading checks that every frame id follows `NodeId << IdNodeShift | Cmd<Kind>`.
Periods are the messages' GenMsgCycleTime, budgets their BudgetHz.

    python -m exemplar.canbus.layout [--dbc FILE]     prints buses, joints and constants

The C side (exemplar_can_layout.{h,c}) is generated at build time from this by
tools/codegen/gen_can_c.py, the protocol page by tools/codegen/gen_can_doc.py.
"""
import argparse
import dataclasses
import functools
import pathlib
import re
import sys

import cantools

ROOT = pathlib.Path(__file__).resolve().parents[3]
DBC = ROOT / "can" / "exemplar.dbc"
PREFIX = "exemplar_can"  # cantools --database-name: exemplar_can.h, exemplar_can_<message>_pack()
STANDARD_ID_BITS = 11    # CAN 2.0A / CAN FD base frame format (not a choice of this protocol)

# Database attributes holding one protocol number each:
# attribute -> (C name after EXEMPLAR_CAN_, what it is). The values are in the DBC only.
CONSTANTS = {
    "IdNodeShift": ("ID_NODE_SHIFT", "frame id = node_id << IdNodeShift | cmd"),
    "UploadFrameBytes": ("UPLOAD_FRAME_BYTES", "plan bytes in one UPLOAD_DATA frame (data_00 ..)"),
    "UploadBlockFrames": ("UPLOAD_BLOCK_FRAMES", "UPLOAD_DATA frames per block; the firmware acknowledges each block"),
    "UploadAckTimeoutMs": ("UPLOAD_ACK_TIMEOUT_MS",
                           "the uploader probes with UPLOAD_BEGIN when no UPLOAD_ACK came within this"),
    "DriveWatchdogMs": ("DRIVE_WATCHDOG_MS",
                        "a drive goes limp when no SERVO frame of its bus came for this long (that many lockstep steps)"),
}
CMD_ATTR = re.compile(r"^Cmd([A-Z][A-Za-z0-9]*)$")  # database attributes Cmd<Kind>


def attr(obj, name, default=None):
    """A DBC attribute's value set on obj (database, node or message), else default."""
    a = obj.dbc.attributes.get(name) if obj.dbc else None
    return default if a is None else a.value


def kind_name(camel):
    """'FwStatus' -> 'FW_STATUS' (the C and message-name spelling of a Cmd<Kind> attribute)."""
    return re.sub(r"(?<!^)([A-Z])", r"_\1", camel).upper()


@dataclasses.dataclass(frozen=True)
class Joint:
    name: str      # URDF joint name, e.g. "r_elbow"
    index: int     # robot-model actuated-joint order (firmware arrays)
    node: str      # DBC node name, e.g. "R_ELBOW"
    node_id: int
    bus: str
    bus_index: int  # interface index: vcan<bus_index>
    slot: int      # position of its torque in its bus's SERVO frame


class Layout:
    def __init__(self, db):
        self.db = db
        self.buses = [b for b in attr(db, "Buses", "").split(",") if b]
        self.arbitration_bitrate = int(attr(db, "Baudrate"))
        self.data_bitrate = int(attr(db, "BaudrateCANFD"))
        self.node_ids = {n.name: int(attr(n, "NodeId")) for n in db.nodes}
        missing = [a for a in CONSTANTS if attr(db, a) is None]
        if missing:
            raise ValueError(f"the DBC lacks the database attribute(s) {', '.join(missing)}")
        self.constants = {a: int(attr(db, a)) for a in CONSTANTS}
        self.id_shift = self.constants["IdNodeShift"]
        self.cmd_mask = (1 << self.id_shift) - 1
        self.node_mask = ((1 << STANDARD_ID_BITS) - 1) & ~self.cmd_mask  # kernel filter mask of one node's frames
        self.cmd_attrs = {kind_name(m.group(1)): name for name in db.dbc.attributes
                          if (m := CMD_ATTR.match(name))}
        self.cmds = {k: int(attr(db, a)) for k, a in self.cmd_attrs.items()}
        self.upload_frame_bytes = self.constants["UploadFrameBytes"]
        self.upload_block_frames = self.constants["UploadBlockFrames"]
        self.upload_block_bytes = self.upload_frame_bytes * self.upload_block_frames
        self.upload_ack_timeout_s = self.constants["UploadAckTimeoutMs"] / 1000.0
        self.drive_watchdog_ms = self.constants["DriveWatchdogMs"]
        joints = []
        for n in db.nodes:
            idx = int(attr(n, "JointIndex", -1))
            if idx < 0:
                continue
            bus = attr(n, "NodeBus")
            servo = self.servo_message(bus)
            slot = [s.name for s in servo.signals if s.name.endswith("_torque")].index(n.name.lower() + "_torque")
            joints.append(Joint(n.name.lower(), idx, n.name, self.node_ids[n.name], bus, self.buses.index(bus), slot))
        self.joints = sorted(joints, key=lambda j: j.index)
        # the frame kinds every joint drive has, in the DBC's order: {"HEARTBEAT": cmd, ...}
        first = self.joints[0].node
        self.drive_kinds = {self.message_kind(m): self.cmds[self.message_kind(m)] for m in db.messages
                            if attr(m, "Node") == first and self.message_kind(m)}
        self.upload_data = [s for s in self.message("UPLOAD_DATA").signals if s.name.startswith("data_")]
        self.upload_data_offset = self.upload_data[0].start // 8  # byte of data_00 in UPLOAD_DATA
        # counters that wrap at their signal's width; every frame carrying one has the same width
        self.upload_id_mask = self._one_mask(*[(m, "upload_id") for m in ("UPLOAD_BEGIN", "UPLOAD_DATA", "UPLOAD_ACK")])
        self.command_sequence_mask = self._one_mask(("FW_COMMAND", "sequence"), ("FW_STATUS", "last_command_sequence"))
        self._check()

    def signal_mask(self, message, signal):
        """All ones in the width of an unsigned integer signal: the mask a counter in it wraps at."""
        s = self.message(message).get_signal_by_name(signal)
        if s.is_signed or s.scale != 1 or s.offset != 0:
            raise ValueError(f"{message}.{signal} is no unsigned raw integer: no wrap mask")
        return (1 << s.length) - 1

    def _one_mask(self, *signals):
        masks = {(m, s): self.signal_mask(m, s) for m, s in signals}
        if len(set(masks.values())) != 1:
            raise ValueError(f"one counter in signals of different widths: {masks}")
        return next(iter(masks.values()))

    def _check(self):
        """Every id follows the rule with the DBC's own numbers (else the generated code would lie)."""
        for k, v in self.cmds.items():
            if not 0 <= v <= self.cmd_mask:
                raise ValueError(f"Cmd attribute of {k} = {v} does not fit {self.id_shift} bits")
        for n, i in self.node_ids.items():
            if not 0 <= i < 1 << (STANDARD_ID_BITS - self.id_shift):
                raise ValueError(f"node {n}: NodeId {i} does not fit the id above IdNodeShift {self.id_shift}")
        for m in self.db.messages:
            kind = self.message_kind(m)
            if kind is None:
                if attr(m, "Cmd", ""):
                    raise ValueError(f"{m.name}: Cmd {attr(m, 'Cmd')!r} is no database attribute Cmd<Kind>")
                continue
            want = self.can_id(self.node_ids[attr(m, "Node")], self.cmds[kind])
            if m.frame_id != want:
                raise ValueError(f"{m.name}: id 0x{m.frame_id:03X} is not NodeId << IdNodeShift | Cmd = 0x{want:03X}")
        data = self.upload_data
        if len(data) != self.upload_frame_bytes or any(s.length != 8 or s.start != data[0].start + 8 * i
                                                       for i, s in enumerate(data)):
            raise ValueError(f"UPLOAD_DATA carries {len(data)} data bytes, UploadFrameBytes says {self.upload_frame_bytes}")

    @classmethod
    def load(cls, path=DBC):
        return cls(cantools.database.load_file(str(path), strict=True))

    @staticmethod
    @functools.lru_cache(maxsize=None)
    def default():
        """The layout of can/exemplar.dbc, loaded once per process."""
        return Layout.load(DBC)

    def can_id(self, node_id, cmd):
        return node_id << self.id_shift | cmd

    def node_of(self, can_id):
        return can_id >> self.id_shift

    def cmd_of(self, can_id):
        return can_id & self.cmd_mask

    def message_kind(self, msg):
        """'HEARTBEAT' for a message whose Cmd attribute is CmdHeartbeat; None for the SERVO frames."""
        a = attr(msg, "Cmd", "")
        m = CMD_ATTR.match(a) if a else None
        return kind_name(m.group(1)) if m and a in self.db.dbc.attributes else None

    def joint(self, name):
        return next(j for j in self.joints if j.name == name)

    def message(self, name):
        return self.db.get_message_by_name(name)

    def servo_message(self, bus):
        return self.db.get_message_by_name(f"SERVO_{bus.upper()}")

    def bus_joints(self, bus):
        return sorted((j for j in self.joints if j.bus == bus), key=lambda j: j.slot)

    def message_buses(self, msg):
        b = attr(msg, "Bus", "")
        return list(self.buses) if b == "*" else [b]

    def choices(self, message, signal):
        """{name: value} of a signal's VAL_ table, e.g. choices("UPLOAD_ACK", "status")["COMPLETE"]."""
        sig = self.message(message).get_signal_by_name(signal)
        return {str(v): int(k) for k, v in sig.choices.items()}

    def period_s(self, message):
        """A periodic message's GenMsgCycleTime in seconds, or None for an event frame."""
        ms = attr(self.message(message), "GenMsgCycleTime", 0)
        return ms / 1000.0 if ms else None


def main(argv=None):
    ap = argparse.ArgumentParser(description="print the CAN layout and protocol constants of the DBC")
    ap.add_argument("--dbc", default=str(DBC))
    a = ap.parse_args(argv)
    lay = Layout.load(a.dbc)
    for i, b in enumerate(lay.buses):
        print(f"vcan{i} {b}: " + ", ".join(f"{j.name} (node {j.node_id}, slot {j.slot})" for j in lay.bus_joints(b)))
    for name, v in lay.constants.items():
        print(f"{name} = {v}")
    for kind, v in lay.cmds.items():
        print(f"{lay.cmd_attrs[kind]} = 0x{v:02X}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
