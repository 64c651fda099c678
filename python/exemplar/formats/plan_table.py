"""Reader (numpy) of the plan table, the planner's binary file for the firmware.

The format is defined in docs/plan-format.md; this module checks a table in the same
order and with the same reason codes as the C++ reader (common/src/plan_table.cpp).

    plan = read_plan("plan.bin", expected_identity=robot_identity("robot.urdf"))
    plan["q"]            # (n, joints) rad, columns by joint index
    plan["box_theta"]    # (n,) rad: kinds with a single channel give a vector
    plan["hand_force[3]"]  # one channel by name
    plan.t               # (n,) s

Any defect raises PlanFormatError (a ValueError) whose .reason is a Reason.
write_plan() serialises a Plan as it is (raw samples, scales, offsets): the tests use
it to check that writer and readers agree byte for byte.
"""
from __future__ import annotations

import math
import os
import struct
import zlib
from dataclasses import dataclass, field

import numpy as np

from exemplar.formats.fw_codes import PlanReason

MAGIC = b"EXPL"
VERSION = 1
FIXED_HEADER_BYTES = 96
JOINT_RECORD_BYTES = 24  # lower, upper, velocity, effort, kp, kd (float32)
CHANNEL_RECORD_BYTES = 16  # kind u16, index u16, unit u16, reserved u16, scale f32, offset f32
ROBOT_NAME_BYTES = 32
MAX_JOINTS = 64
MAX_CHANNELS = 512
RAW_MAX = 32767
FLOAT32_MAX = float(np.finfo(np.float32).max)

# The fixed header (little-endian): offsets as in docs/plan-format.md.
_HEADER = struct.Struct("<4sHHIII32sIIHHIIIffIII")
assert _HEADER.size == FIXED_HEADER_BYTES


# The plan reason codes (docs/plan-format.md) are the firmware's: fw_codes.h's fw_plan_reason_t.
Reason = PlanReason


class PlanFormatError(ValueError):
    """A refused plan table; .reason is the Reason, str() says what is wrong."""

    def __init__(self, reason: Reason, message: str):
        super().__init__(f"plan table refused ({reason.name.lower()}): {message}")
        self.reason = reason


UNITS = {0: "1", 1: "rad", 2: "rad/s", 3: "N m", 4: "N", 5: "N/(N m)"}
# kind id -> (name, unit code, number of indices; None: the joint count)
KINDS = {
    1: ("q", 1, None),
    2: ("qd", 2, None),
    3: ("tau_id", 3, None),
    4: ("tau_contact", 3, None),
    5: ("box_theta", 1, 1),
    6: ("box_thetad", 2, 1),
    7: ("hand_force", 4, 6),
    8: ("box_torque", 3, 1),
    9: ("force_torque_ratio", 5, 2),
    10: ("contact_active", 0, 2),
}
KIND_IDS = {name: kind for kind, (name, _, _) in KINDS.items()}


def standard_layout(joints: int) -> list[tuple[int, int]]:
    """(kind, index) of the standard layout: 4*joints + 13 channels."""
    out = []
    for name in ("q", "qd", "tau_id", "tau_contact"):
        out += [(KIND_IDS[name], j) for j in range(joints)]
    for name, count in (("box_theta", 1), ("box_thetad", 1), ("hand_force", 6), ("box_torque", 1),
                        ("force_torque_ratio", 2), ("contact_active", 2)):
        out += [(KIND_IDS[name], i) for i in range(count)]
    return out


def plan_size(joints: int, channels: int, samples: int) -> int:
    return FIXED_HEADER_BYTES + JOINT_RECORD_BYTES * joints + CHANNEL_RECORD_BYTES * channels + _pad4(
        2 * channels * samples) + 4


def crc32(data) -> int:
    return zlib.crc32(data) & 0xFFFFFFFF


def robot_identity(urdf_path) -> int:
    """The robot identity of a plan: CRC-32 of the URDF file's bytes."""
    with open(urdf_path, "rb") as f:
        return crc32(f.read())


def _pad4(n: int) -> int:
    return (n + 3) & ~3


def _limit_tol(scale, limit):
    return scale + np.ldexp(np.maximum(1.0, np.abs(limit)), -20)


@dataclass
class Plan:
    robot_name: str
    robot_identity: int
    period_us: int
    lower: np.ndarray  # float32, per joint
    upper: np.ndarray
    velocity: np.ndarray
    effort: np.ndarray
    kp: np.ndarray
    kd: np.ndarray
    box_kp: float
    box_kd: float
    kinds: np.ndarray  # uint16, per channel
    indices: np.ndarray  # uint16
    scale: np.ndarray  # float32
    offset: np.ndarray  # float32
    raw: np.ndarray  # int16, (samples, channels)
    version: int = VERSION
    crc: int = 0
    samples: np.ndarray = field(init=False)  # float64 = offset + scale * raw, SI units

    def __post_init__(self):
        self.samples = self.offset.astype(np.float64) + self.scale.astype(np.float64) * self.raw.astype(np.float64)

    @property
    def joint_count(self) -> int:
        return len(self.lower)

    @property
    def channel_count(self) -> int:
        return len(self.kinds)

    @property
    def sample_count(self) -> int:
        return self.raw.shape[0]

    @property
    def t(self) -> np.ndarray:
        return (np.arange(self.sample_count, dtype=np.int64) * self.period_us) / 1e6  # as the C++ CSV's t_s

    @property
    def names(self) -> list[str]:
        return [f"{KINDS[int(k)][0]}[{int(i)}]" for k, i in zip(self.kinds, self.indices)]

    @property
    def units(self) -> list[str]:
        return [UNITS[KINDS[int(k)][1]] for k in self.kinds]

    def keys(self) -> list[str]:
        present = {KINDS[int(k)][0] for k in self.kinds}
        return [KINDS[k][0] for k in sorted(KINDS) if KINDS[k][0] in present] + self.names

    def __contains__(self, key: str) -> bool:
        return key in self.keys()

    def set_channel(self, c: int, values) -> None:
        """Channel c's samples replaced by `values` (SI units), quantised again over their own
        range (v = offset + scale raw, docs/plan-format.md), so that write_plan encodes them."""
        col = np.asarray(values, dtype=np.float64)
        lo, hi = float(col.min()), float(col.max())
        scale = np.float32(max(hi - lo, 1e-6) / 65000.0)
        offset = np.float32(0.5 * (lo + hi))
        self.scale[c], self.offset[c] = scale, offset
        self.raw[:, c] = np.clip(np.round((col - float(offset)) / float(scale)), -32768, 32767).astype(np.int16)

    def __getitem__(self, key: str) -> np.ndarray:
        """A kind ("q": (n, joints), columns by index; "box_theta": (n,)) or one channel ("q[3]": (n,))."""
        names = self.names
        if key in names:
            return self.samples[:, names.index(key)]
        if key not in KIND_IDS:
            raise KeyError(f"{key!r}: not a channel kind or channel name of this plan")
        cols = [c for c in np.argsort(self.indices, kind="stable") if self.kinds[c] == KIND_IDS[key]]
        if not cols:
            raise KeyError(f"{key!r}: this plan has no {key} channels")
        if KINDS[KIND_IDS[key]][2] == 1:
            return self.samples[:, cols[0]]
        return self.samples[:, cols]


def read_plan(src, expected_identity: int | None = None, expected_joints: int | None = None) -> Plan:
    """Reads and validates a plan table: a path, or bytes / bytearray / memoryview."""
    if isinstance(src, (str, os.PathLike)):
        with open(src, "rb") as f:
            buf = memoryview(f.read())
    else:
        buf = memoryview(src).cast("B")
    n = len(buf)

    def fail(reason, message):
        raise PlanFormatError(reason, message)

    if n < FIXED_HEADER_BYTES:
        fail(Reason.SIZE_MISMATCH, f"truncated: {n} bytes, the fixed header alone is 96")
    (magic, version, flags, total, header_size, identity, name_b, period, n_samples, J, C, jt_off, ct_off,
     row_bytes, box_kp, box_kd, r0, r1, r2) = _HEADER.unpack_from(buf, 0)
    if magic != MAGIC:
        fail(Reason.BAD_MAGIC, f"magic is {bytes(magic)!r}, want b'EXPL'")
    if version != VERSION:
        fail(Reason.UNSUPPORTED_VERSION, f"format version {version}, this reader knows {VERSION}")
    if total != n:
        fail(Reason.SIZE_MISMATCH,
             f"total_size field says {total} bytes, have {n} ({'truncated' if n < total else 'trailing bytes'})")
    if total % 4:
        fail(Reason.SIZE_MISMATCH, f"total_size {total} is not a multiple of 4")
    stored = struct.unpack_from("<I", buf, n - 4)[0]
    computed = crc32(buf[: n - 4])
    if stored != computed:
        fail(Reason.CRC_MISMATCH, f"stored CRC-32 0x{stored:08x}, computed 0x{computed:08x}")
    if flags or r0 or r1 or r2:
        fail(Reason.BAD_FIELD, "flags or a reserved word is not zero")
    if not 1 <= J <= MAX_JOINTS:
        fail(Reason.BAD_JOINT_COUNT, f"joint_count {J} outside 1..{MAX_JOINTS}")
    if expected_joints and J != expected_joints:
        fail(Reason.BAD_JOINT_COUNT, f"joint_count {J}, this robot has {expected_joints} joints")
    if not 1 <= C <= MAX_CHANNELS:
        fail(Reason.BAD_CHANNEL_LAYOUT, f"channel_count {C} outside 1..{MAX_CHANNELS}")
    jt = FIXED_HEADER_BYTES
    ct = jt + JOINT_RECORD_BYTES * J
    hs = ct + CHANNEL_RECORD_BYTES * C
    for what, got, want in (("joint_table_offset", jt_off, jt), ("channel_table_offset", ct_off, ct),
                            ("header_size", header_size, hs), ("row_bytes", row_bytes, 2 * C)):
        if got != want:
            fail(Reason.SIZE_MISMATCH, f"{what} {got}, want {want}")
    if n_samples < 1:
        fail(Reason.SIZE_MISMATCH, "sample_count is 0")
    if hs + _pad4(2 * C * n_samples) + 4 != n:
        fail(Reason.SIZE_MISMATCH, f"{n_samples} samples of {C} channels need {plan_size(J, C, n_samples)} bytes, "
                                   f"total_size is {n}")
    if expected_identity and identity != expected_identity:
        fail(Reason.ROBOT_MISMATCH,
             f"plan is for robot identity 0x{identity:08x}, this robot is 0x{expected_identity:08x}")
    name_b = bytes(name_b)
    length = name_b.find(b"\0")
    if length <= 0:
        fail(Reason.BAD_FIELD, "robot_name is empty" if length == 0 else "robot_name has no terminating NUL")
    if any(c < 0x20 or c > 0x7E for c in name_b[:length]):
        fail(Reason.BAD_FIELD, "robot_name is not printable ASCII")
    if any(name_b[length:]):
        fail(Reason.BAD_FIELD, "robot_name is not NUL-padded")
    if period == 0:
        fail(Reason.BAD_FIELD, "period_us is 0")

    joints = np.frombuffer(buf, dtype="<f4", count=6 * J, offset=jt).reshape(J, 6)
    chan = np.frombuffer(buf, dtype=np.dtype([("kind", "<u2"), ("index", "<u2"), ("unit", "<u2"),
                                              ("reserved", "<u2"), ("scale", "<f4"), ("offset", "<f4")]),
                         count=C, offset=ct)
    if not (math.isfinite(box_kp) and math.isfinite(box_kd)):
        fail(Reason.NON_FINITE, "box_kp or box_kd is not finite")
    if not np.isfinite(joints).all():
        j, f = np.argwhere(~np.isfinite(joints))[0]
        fail(Reason.NON_FINITE, f"joint {j} {('lower', 'upper', 'velocity', 'effort', 'kp', 'kd')[f]} is not finite")
    if not (np.isfinite(chan["scale"]).all() and np.isfinite(chan["offset"]).all()):
        fail(Reason.NON_FINITE, "a channel scale or offset is not finite")
    if box_kp < 0 or box_kd < 0:
        fail(Reason.BAD_FIELD, "box_kp or box_kd is negative")
    lower, upper, velocity, effort, kp, kd = (joints[:, i].copy() for i in range(6))
    for j in range(J):
        if not lower[j] <= upper[j]:
            fail(Reason.BAD_FIELD, f"joint {j} lower > upper")
        if not (velocity[j] > 0 and effort[j] > 0):
            fail(Reason.BAD_FIELD, f"joint {j} velocity or effort limit is not > 0")
        if kp[j] < 0 or kd[j] < 0:
            fail(Reason.BAD_FIELD, f"joint {j} kp or kd is negative")
    seen = set()
    for c, (kind, index, unit, reserved, scale, offset) in enumerate(chan.tolist()):
        if kind not in KINDS:
            fail(Reason.BAD_CHANNEL_LAYOUT, f"channel {c}: unknown kind {kind}")
        kname, kunit, count = KINDS[kind]
        count = J if count is None else count
        if index >= count:
            fail(Reason.BAD_CHANNEL_LAYOUT, f"channel {c}: {kname} index {index} outside 0..{count - 1}")
        if unit != kunit:
            fail(Reason.BAD_CHANNEL_LAYOUT, f"channel {c} ({kname}[{index}]): unit code {unit}, want {kunit}")
        if reserved:
            fail(Reason.BAD_CHANNEL_LAYOUT, f"channel {c}: reserved field not zero")
        if not scale > 0:
            fail(Reason.BAD_CHANNEL_LAYOUT, f"channel {c}: scale is not > 0")
        if kname == "contact_active" and (scale != 1.0 or offset != 0.0):
            fail(Reason.BAD_CHANNEL_LAYOUT, f"channel {c}: contact_active needs scale 1, offset 0")
        if (kind, index) in seen:
            fail(Reason.BAD_CHANNEL_LAYOUT, f"channel {c}: {kname}[{index}] appears twice")
        seen.add((kind, index))
    if any(buf[hs + 2 * C * n_samples: n - 4]):
        fail(Reason.BAD_FIELD, "sample block padding is not zero")

    raw = np.frombuffer(buf, dtype="<i2", count=n_samples * C, offset=hs).reshape(n_samples, C).astype(np.int16)
    plan = Plan(robot_name=name_b[:length].decode("ascii"), robot_identity=identity, period_us=period,
                lower=lower, upper=upper, velocity=velocity, effort=effort, kp=kp, kd=kd,
                box_kp=float(box_kp), box_kd=float(box_kd), kinds=chan["kind"].astype(np.uint16),
                indices=chan["index"].astype(np.uint16), scale=chan["scale"].astype(np.float32),
                offset=chan["offset"].astype(np.float32), raw=raw, version=version, crc=stored)
    _check_values(plan)
    return plan


def _check_values(p: Plan) -> None:
    """Every sample within its joint's limits (widened by the tolerance); as in the C++ reader."""
    names = p.names
    sc = p.scale.astype(np.float64)
    lo = np.full(p.channel_count, -np.inf)
    hi = np.full(p.channel_count, np.inf)
    tau = {}
    for c, (kind, j) in enumerate(zip(p.kinds.tolist(), p.indices.tolist())):
        name = KINDS[kind][0]
        if name in ("q", "qd", "tau_id", "tau_contact"):
            l, h = {"q": (p.lower[j], p.upper[j]), "qd": (-p.velocity[j], p.velocity[j]),
                    "tau_id": (-p.effort[j], p.effort[j]), "tau_contact": (-p.effort[j], p.effort[j])}[name]
            l, h = float(l), float(h)
            lo[c] = l - _limit_tol(sc[c], l)
            hi[c] = h + _limit_tol(sc[c], h)
            if name.startswith("tau"):
                tau[(name, j)] = c
        elif name == "force_torque_ratio":
            lo[c] = -_limit_tol(sc[c], 0.0)
        elif name == "contact_active":
            lo[c], hi[c] = 0.0, 1.0
    # Beyond the largest float32 a value is inf in the firmware's float32 decoding: refused.
    beyond_f32 = ~(np.abs(p.samples) <= FLOAT32_MAX)
    bad = (p.raw < -RAW_MAX) | beyond_f32 | ~((p.samples >= lo) & (p.samples <= hi))
    # The C++ reader stops at the first bad value row by row, and checks the torque sum of
    # each row after the row's channels; find the first row with either defect.
    sums = []
    for j in range(p.joint_count):
        if ("tau_id", j) in tau and ("tau_contact", j) in tau:
            a, b = tau[("tau_id", j)], tau[("tau_contact", j)]
            e = float(p.effort[j])
            tol = sc[a] + _limit_tol(sc[b], e)
            sums.append((j, a, b, e, np.abs(p.samples[:, a] + p.samples[:, b]) > e + tol))
    rows = [np.flatnonzero(bad.any(axis=1))] + [np.flatnonzero(s[-1]) for s in sums]
    first = min((r[0] for r in rows if len(r)), default=None)
    if first is None:
        return
    k = int(first)
    if bad[k].any():
        c = int(np.flatnonzero(bad[k])[0])
        if p.raw[k, c] < -RAW_MAX:
            msg = f"sample {k} {names[c]}: raw -32768 is reserved"
        elif beyond_f32[k, c]:
            msg = f"sample {k} {names[c]} = {p.samples[k, c]:.9g} is beyond the float32 range"
        else:
            msg = f"sample {k} {names[c]} = {p.samples[k, c]:.9g} outside [{lo[c]:.9g}, {hi[c]:.9g}]"
    else:
        j, a, b, e, _ = next(s for s in sums if s[-1][k])
        msg = f"sample {k} joint {j}: tau_id + tau_contact = {p.samples[k, a] + p.samples[k, b]:.9g} exceeds effort {e:.9g}"
    raise PlanFormatError(Reason.VALUE_OUTSIDE_LIMITS, msg)


def write_plan(plan: Plan) -> bytes:
    """Serialises a Plan exactly as given (raw samples, scales, offsets); refuses what read_plan would."""
    J, C, N = plan.joint_count, plan.channel_count, plan.sample_count
    jt = FIXED_HEADER_BYTES
    ct = jt + JOINT_RECORD_BYTES * J
    hs = ct + CHANNEL_RECORD_BYTES * C
    total = plan_size(J, C, N)
    name = plan.robot_name.encode("ascii")
    if not 0 < len(name) < ROBOT_NAME_BYTES:
        raise PlanFormatError(Reason.BAD_FIELD, f"robot name {plan.robot_name!r} must have 1..31 characters")
    out = bytearray(total)
    _HEADER.pack_into(out, 0, MAGIC, plan.version, 0, total, hs, plan.robot_identity, name, plan.period_us, N, J, C,
                      jt, ct, 2 * C, plan.box_kp, plan.box_kd, 0, 0, 0)
    joints = np.stack([plan.lower, plan.upper, plan.velocity, plan.effort, plan.kp, plan.kd], axis=1)
    out[jt:ct] = joints.astype("<f4").tobytes()
    chan = np.zeros(C, dtype=np.dtype([("kind", "<u2"), ("index", "<u2"), ("unit", "<u2"), ("reserved", "<u2"),
                                       ("scale", "<f4"), ("offset", "<f4")]))
    chan["kind"] = plan.kinds
    chan["index"] = plan.indices
    chan["unit"] = [KINDS[int(k)][1] if int(k) in KINDS else 0 for k in plan.kinds]
    chan["scale"] = plan.scale
    chan["offset"] = plan.offset
    out[ct:hs] = chan.tobytes()
    out[hs:hs + 2 * C * N] = np.ascontiguousarray(plan.raw, dtype="<i2").tobytes()
    struct.pack_into("<I", out, total - 4, crc32(memoryview(out)[: total - 4]))
    read_plan(out)
    return bytes(out)
