"""The plan-table conformance corpus: malformed tables, each with the one reason code
every reader must give (docs/plan-format.md, "Conformance corpus").

From a valid base table (valid.bin: eleven rows of a real plan of the shipped
demonstration) it derives one file per case: every row of the document's validation
table with the CRC fixed up so that the checks behind the CRC are reached, a defect of
two rows at once (the earlier row must win), truncations, bit flips, non-finite header
floats, values beyond limits or beyond float32, and valid edits. It writes them with
manifest.json (file -> reason, validation row, why) and reasons.txt (the same reasons,
one "FILE REASON" line each, for the C tests). Deterministic: the few choices (which
row, which channel, noise bytes) come from SHA-256 of a fixed seed, not from a PRNG
whose stream could change between Python versions.

    python -m exemplar.formats.plan_conformance                 # rewrite the corpus from its valid.bin
    python -m exemplar.formats.plan_conformance --check         # exit 1 if the committed corpus differs
    python -m exemplar.formats.plan_conformance --from PLAN.bin # a new base from a real plan
"""
from __future__ import annotations

import argparse
import hashlib
import json
import pathlib
import struct
import sys
from dataclasses import dataclass

import numpy as np

from exemplar.formats.plan_table import (FIXED_HEADER_BYTES, KIND_IDS, crc32, read_plan, robot_identity)

ROOT = pathlib.Path(__file__).resolve().parents[3]
CORPUS_DIR = ROOT / "tests" / "data" / "plan-conformance"
ROBOT_URDF = ROOT / "data" / "robot" / "humanoid.urdf"
ROBOT_JOINTS = 17
SEED = 13
BASE_NAME = "valid.bin"
BASE_ROWS = 11  # odd: 81 channels x 11 rows leave 2 bytes of sample padding (row 15 needs them)
BASE_ORIGIN = ("11 evenly spaced rows (0, 30, ..., 300) of the plan `exemplar-plan plan data/demonstration.json "
               "data/targets/box-30x52.json` writes (the firmware tests' build/tests/firmware/demo-plan.bin): "
               "17 joints, the standard 81 channels, the real scales, offsets and limits")

# Header field offsets (docs/plan-format.md, "Fixed header").
MAGIC, VERSION, FLAGS, TOTAL, HEADER_SIZE, IDENTITY, NAME, PERIOD = 0, 4, 6, 8, 12, 16, 20, 52
SAMPLES, JOINTS, CHANNELS, JOINT_TABLE, CHANNEL_TABLE, ROW_BYTES, BOX_KP, BOX_KD, RESERVED = (
    56, 60, 62, 64, 68, 72, 76, 80, 84)
LOWER, UPPER, VELOCITY, EFFORT, KP, KD = range(6)  # joint record fields, 4 bytes each
KIND, INDEX, UNIT, CH_RESERVED, SCALE, OFFSET = 0, 2, 4, 6, 8, 12  # channel record fields
TWO_POW_M20 = 2.0 ** -20


@dataclass
class Case:
    name: str
    reason: str  # "ok" or a reason name of docs/plan-format.md
    row: int | None  # the validation row that refuses it (None: valid)
    why: str
    data: bytes


def _digest(tag: str) -> bytes:
    return hashlib.sha256(f"plan-conformance:{SEED}:{tag}".encode()).digest()


def pick(tag: str, n: int) -> int:
    """A seeded, version-independent choice in [0, n)."""
    return int.from_bytes(_digest(tag)[:8], "little") % n


def noise(tag: str, n: int) -> bytes:
    out = b""
    i = 0
    while len(out) < n:
        out += _digest(f"{tag}:{i}")
        i += 1
    return out[:n]


def f32(x: float) -> float:
    return float(np.float32(x))


def fix_crc(b: bytearray) -> bytearray:
    struct.pack_into("<I", b, len(b) - 4, crc32(memoryview(b)[:-4]))
    return b


def derive_base(real: bytes, rows: int = BASE_ROWS) -> bytes:
    """A small valid table: `rows` evenly spaced rows of a real plan, everything else kept."""
    p = read_plan(real)
    n, C = p.sample_count, p.channel_count
    keep = np.unique(np.round(np.linspace(0, n - 1, rows)).astype(int))
    hs = FIXED_HEADER_BYTES + 24 * p.joint_count + 16 * C
    samples = p.raw[keep].astype("<i2").tobytes()
    samples += b"\0" * (-len(samples) % 4)
    b = bytearray(real[:hs]) + bytearray(samples) + bytearray(4)
    struct.pack_into("<I", b, SAMPLES, len(keep))
    struct.pack_into("<I", b, TOTAL, len(b))
    return bytes(fix_crc(b))


class Base:
    """The base table, its layout, and edits of a copy of it."""

    def __init__(self, data: bytes):
        self.data = data
        self.plan = read_plan(data)
        p = self.plan
        self.J, self.C, self.N = p.joint_count, p.channel_count, p.sample_count
        self.jt = FIXED_HEADER_BYTES
        self.ct = self.jt + 24 * self.J
        self.hs = self.ct + 16 * self.C
        self.n = len(data)
        self.pad = self.n - 4 - self.hs - 2 * self.C * self.N  # sample padding bytes
        assert self.pad == 2, "the base needs 2 bytes of sample padding (an odd channels x rows)"

    def chan(self, kind: str, index: int) -> int:
        p = self.plan
        return int(np.flatnonzero((p.kinds == KIND_IDS[kind]) & (p.indices == index))[0])

    def joint_off(self, j: int, field: int) -> int:
        return self.jt + 24 * j + 4 * field

    def chan_off(self, c: int, field: int) -> int:
        return self.ct + 16 * c + field

    def sample_off(self, k: int, c: int) -> int:
        return self.hs + 2 * (self.C * k + c)

    def values(self, c: int) -> np.ndarray:
        return self.plan.samples[:, c]

    def edit(self, *patches, crc: bool = True) -> bytes:
        """patches: (offset, struct format, value); then the CRC recomputed unless crc=False."""
        b = bytearray(self.data)
        for off, fmt, value in patches:
            struct.pack_into(fmt, b, off, value)
        return bytes(fix_crc(b) if crc else b)

    def flip(self, byte: int, bit: int) -> bytes:
        b = bytearray(self.data)
        b[byte] ^= 1 << bit
        return bytes(b)


def _tol(scale: float, limit: float) -> float:
    return scale + TWO_POW_M20 * max(1.0, abs(limit))


def cases(base_data: bytes) -> list[Case]:
    B = Base(base_data)
    p = B.plan
    J, C, N, jt, ct, hs, n = B.J, B.C, B.N, B.jt, B.ct, B.hs, B.n
    out: list[Case] = []

    def add(name, reason, row, why, data):
        out.append(Case(name + ".bin", reason, row, why, bytes(data)))

    k = pick("row", N)  # the sample row the sample edits touch
    q = [B.chan("q", j) for j in range(J)]
    span = [float(B.values(c).max() - B.values(c).min()) for c in q]
    jq = int(np.argmax(span))  # the joint whose q moves most: its limit edits are far from rounding
    cq = q[jq]
    sq = float(p.scale[cq])
    q_hi = float(B.values(cq).max())

    # ---- valid ----
    add("valid", "ok", None, "the base: " + BASE_ORIGIN, B.data)
    c1, c2 = B.chan("q", pick("swap", J)), B.chan("box_theta", 0)
    b = bytearray(B.data)
    r1, r2 = bytes(b[B.chan_off(c1, 0):B.chan_off(c1, 16)]), bytes(b[B.chan_off(c2, 0):B.chan_off(c2, 16)])
    b[B.chan_off(c1, 0):B.chan_off(c1, 16)], b[B.chan_off(c2, 0):B.chan_off(c2, 16)] = r2, r1
    for kk in range(N):
        o1, o2 = B.sample_off(kk, c1), B.sample_off(kk, c2)
        b[o1:o1 + 2], b[o2:o2 + 2] = B.data[o2:o2 + 2], B.data[o1:o1 + 2]
    add("ok_channels_reordered", "ok", None,
        "two channel records swapped with their sample columns: channels may come in any order", fix_crc(b))
    cf = q[pick("flip-channel", J)]
    raw = int(p.raw[k, cf])
    flipped = raw ^ 0x4000 if (raw ^ 0x4000) != -32768 else raw ^ 0x2000
    add("ok_sample_bit_flip_crc_fixed", "ok", None,
        "a q sample's bit flipped and the CRC recomputed: every raw but -32768 decodes within the channel's "
        "range, so the format cannot tell (the CRC is what catches a flip)",
        B.edit((B.sample_off(k, cf), "<h", flipped)))
    upper = f32(q_hi - sq / 4)
    assert q_hi - upper < 0.5 * _tol(sq, upper)
    add("ok_q_beyond_upper_within_tolerance", "ok", None,
        f"joint {jq}'s upper limit a quarter step below its largest q: within the tolerance of one step",
        B.edit((B.joint_off(jq, UPPER), "<f", upper)))
    add("ok_box_gains_zero", "ok", None, "box_kp = box_kd = 0: gains are >= 0",
        B.edit((BOX_KP, "<f", 0.0), (BOX_KD, "<f", 0.0)))
    add("ok_kp_negative_zero", "ok", None, "a joint's kp is -0.0, which is >= 0 in IEEE 754",
        B.edit((B.joint_off(pick("kp", J), KP), "<I", 0x80000000)))
    add("ok_name_31_chars", "ok", None, "robot_name of 31 printable characters, then its NUL",
        B.edit((NAME, "32s", b"x" * 31)))
    add("ok_period_1_us", "ok", None, "period_us = 1, the least allowed", B.edit((PERIOD, "<I", 1)))

    # ---- row 1: length >= 96 ----
    add("r01_empty", "size_mismatch", 1, "0 bytes", b"")
    add("r01_header_cut_95", "size_mismatch", 1, "the header cut one byte short of 96", B.data[:95])
    add("r01_header_cut_4", "size_mismatch", 1, "only the magic, \"EXPL\"", B.data[:4])
    add("r01_noise_95", "size_mismatch", 1, "95 noise bytes: shorter than the header comes before the magic",
        noise("noise95", 95))

    # ---- row 2: magic ----
    add("r02_magic_lowercase", "bad_magic", 2, "magic \"expl\", CRC fixed", B.edit((MAGIC, "4s", b"expl")))
    add("r02_magic_bit_flip", "bad_magic", 2, "one bit of the magic flipped (CRC left stale)",
        B.flip(pick("magic-byte", 4), pick("magic-bit", 8)))
    add("r02_noise_97_odd_length", "bad_magic", 2,
        "97 noise bytes: not a plan table; the magic comes before the size (97 is not a multiple of 4)",
        noise("noise97", 97))
    add("r02_magic_and_version", "bad_magic", 2, "magic and version both wrong: row 2 before row 3",
        B.edit((MAGIC, "4s", b"PLXE"), (VERSION, "<H", 2)))

    # ---- row 3: format version ----
    add("r03_version_2", "unsupported_version", 3, "format_version 2, CRC fixed", B.edit((VERSION, "<H", 2)))
    add("r03_version_0", "unsupported_version", 3, "format_version 0, CRC fixed", B.edit((VERSION, "<H", 0)))
    add("r03_version_bit_flip", "unsupported_version", 3, "the version's top bit flipped (0x8001), CRC stale",
        B.flip(VERSION + 1, 7))
    add("r03_version_2_one_byte_short", "unsupported_version", 3,
        "version 2 and the last byte cut: row 3 before row 4", B.edit((VERSION, "<H", 2))[:-1])

    # ---- row 4: total_size = length, multiple of 4 ----
    add("r04_one_byte_short", "size_mismatch", 4, "the last byte cut", B.data[:-1])
    add("r04_one_extra_byte", "size_mismatch", 4, "one zero byte appended", B.data + b"\0")
    add("r04_four_extra_bytes", "size_mismatch", 4, "four zero bytes appended (still a multiple of 4)",
        B.data + b"\0" * 4)
    add("r04_table_cut_half", "size_mismatch", 4, "cut to half its length, in the sample table", B.data[:n // 2])
    add("r04_cut_in_channel_table", "size_mismatch", 4, "cut in the middle of the channel table",
        B.data[:ct + 16 * (C // 2) + 6])
    add("r04_total_size_plus_4", "size_mismatch", 4, "total_size field 4 more than the length, CRC fixed",
        B.edit((TOTAL, "<I", n + 4)))
    add("r04_total_size_bit_flip", "size_mismatch", 4, "a bit of total_size flipped, CRC stale: row 4 before 5",
        B.flip(TOTAL + 1, pick("total-bit", 8)))
    b = bytearray(B.data[:-4]) + b"\0" + bytearray(4)
    struct.pack_into("<I", b, TOTAL, len(b))
    add("r04_odd_total_size", "size_mismatch", 4,
        f"a byte inserted before the CRC and total_size = length = {len(b)}, not a multiple of 4; CRC fixed",
        fix_crc(b))

    # ---- row 5: CRC ----
    add("r05_crc_bit_flip", "crc_mismatch", 5, "one bit of the stored CRC flipped",
        B.flip(n - 4 + pick("crc-byte", 4), pick("crc-bit", 8)))
    add("r05_crc_zero", "crc_mismatch", 5, "stored CRC 0", B.edit((n - 4, "<I", 0), crc=False))
    add("r05_sample_bit_flip", "crc_mismatch", 5, "one bit of a sample flipped, CRC stale",
        B.flip(B.sample_off(k, pick("s-chan", C)) + pick("s-byte", 2), pick("s-bit", 8)))
    add("r05_channel_kind_bit_flip", "crc_mismatch", 5, "one bit of a channel record's kind flipped, CRC stale",
        B.flip(B.chan_off(pick("k-chan", C), KIND), pick("k-bit", 8)))
    add("r05_joint_limit_bit_flip", "crc_mismatch", 5, "one bit of a joint limit flipped, CRC stale",
        B.flip(B.joint_off(pick("l-joint", J), UPPER) + 3, 6))
    add("r05_flags_set_crc_stale", "crc_mismatch", 5, "flags = 1 without fixing the CRC: row 5 before row 6",
        B.edit((FLAGS, "<H", 1), crc=False))

    # ---- row 6: flags, reserved ----
    add("r06_flags_1", "bad_field", 6, "flags = 1, CRC fixed", B.edit((FLAGS, "<H", 1)))
    add("r06_reserved_word_2", "bad_field", 6, "the third reserved word = 1, CRC fixed",
        B.edit((RESERVED + 8, "<I", 1)))
    add("r06_flags_and_joint_count", "bad_field", 6, "flags set and joint_count 16: row 6 before row 7",
        B.edit((FLAGS, "<H", 0x8000), (JOINTS, "<H", J - 1)))

    # ---- row 7: joint count ----
    add("r07_joint_count_minus_one", "bad_joint_count", 7,
        f"joint_count {J - 1}, CRC fixed: not this robot's {J} (the offsets it implies are wrong too, row 9 "
        "comes later); the case issue 13 found", B.edit((JOINTS, "<H", J - 1)))
    add("r07_joint_count_plus_one", "bad_joint_count", 7, f"joint_count {J + 1}, CRC fixed",
        B.edit((JOINTS, "<H", J + 1)))
    add("r07_joint_count_0", "bad_joint_count", 7, "joint_count 0, CRC fixed", B.edit((JOINTS, "<H", 0)))
    add("r07_joint_count_65", "bad_joint_count", 7, "joint_count 65 > 64, CRC fixed", B.edit((JOINTS, "<H", 65)))
    add("r07_joint_count_and_channel_count_0", "bad_joint_count", 7,
        "joint_count 16 and channel_count 0: row 7 before row 8", B.edit((JOINTS, "<H", J - 1), (CHANNELS, "<H", 0)))

    # ---- row 8: channel count ----
    add("r08_channel_count_0", "bad_channel_layout", 8, "channel_count 0, CRC fixed", B.edit((CHANNELS, "<H", 0)))
    add("r08_channel_count_513", "bad_channel_layout", 8, "channel_count 513 > 512, CRC fixed",
        B.edit((CHANNELS, "<H", 513)))
    add("r08_channel_count_and_offsets", "bad_channel_layout", 8,
        "channel_count 0 and joint_table_offset wrong: row 8 before row 9",
        B.edit((CHANNELS, "<H", 0), (JOINT_TABLE, "<I", 100)))

    # ---- row 9: offsets and sizes ----
    add("r09_joint_table_offset", "size_mismatch", 9, "joint_table_offset 100, CRC fixed",
        B.edit((JOINT_TABLE, "<I", 100)))
    add("r09_channel_table_offset", "size_mismatch", 9, "channel_table_offset + 24, CRC fixed",
        B.edit((CHANNEL_TABLE, "<I", ct + 24)))
    add("r09_header_size", "size_mismatch", 9, "header_size + 16, CRC fixed", B.edit((HEADER_SIZE, "<I", hs + 16)))
    add("r09_row_bytes", "size_mismatch", 9, "row_bytes 2C + 2, CRC fixed", B.edit((ROW_BYTES, "<I", 2 * C + 2)))
    add("r09_sample_count_0", "size_mismatch", 9, "sample_count 0, CRC fixed", B.edit((SAMPLES, "<I", 0)))
    add("r09_sample_count_plus_one", "size_mismatch", 9, "sample_count one more than the file holds, CRC fixed",
        B.edit((SAMPLES, "<I", N + 1)))
    add("r09_sample_count_minus_one", "size_mismatch", 9, "sample_count one less than the file holds, CRC fixed",
        B.edit((SAMPLES, "<I", N - 1)))
    add("r09_sample_count_huge", "size_mismatch", 9, "sample_count 0xFFFFFFFF (overflows a careless size sum)",
        B.edit((SAMPLES, "<I", 0xFFFFFFFF)))
    add("r09_channel_count_minus_one", "size_mismatch", 9,
        f"channel_count {C - 1}, in range, so header_size and row_bytes disagree with it; CRC fixed",
        B.edit((CHANNELS, "<H", C - 1)))
    cut = 2 * C * 4  # four rows, a multiple of 4 bytes
    b = bytearray(B.data[:n - 4 - cut]) + bytearray(4)
    struct.pack_into("<I", b, TOTAL, len(b))
    add("r09_table_cut_size_fixed", "size_mismatch", 9,
        "four rows cut from the sample table, total_size and CRC fixed: sample_count says more", fix_crc(b))
    add("r09_offsets_and_identity", "size_mismatch", 9, "row_bytes and robot_identity wrong: row 9 before row 10",
        B.edit((ROW_BYTES, "<I", 2 * C - 2), (IDENTITY, "<I", p.robot_identity ^ 1)))

    # ---- row 10: robot identity ----
    add("r10_identity_other_robot", "robot_mismatch", 10, "robot_identity of another URDF, CRC fixed",
        B.edit((IDENTITY, "<I", p.robot_identity ^ 0x00010000)))
    add("r10_identity_and_name_empty", "robot_mismatch", 10, "identity wrong and name empty: row 10 before row 11",
        B.edit((IDENTITY, "<I", p.robot_identity ^ 1), (NAME, "32s", b"")))

    # ---- row 11: name, period ----
    add("r11_name_empty", "bad_field", 11, "robot_name empty", B.edit((NAME, "32s", b"")))
    add("r11_name_unterminated", "bad_field", 11, "robot_name of 32 characters, no NUL", B.edit((NAME, "32s", b"y" * 32)))
    add("r11_name_control_char", "bad_field", 11, "robot_name with a BEL (0x07)", B.edit((NAME, "32s", b"huma\x07noid")))
    add("r11_name_high_byte", "bad_field", 11, "robot_name with a UTF-8 byte (0xC3)", B.edit((NAME, "32s", b"hum\xc3\xa9")))
    add("r11_name_not_nul_padded", "bad_field", 11, "a byte after the name's NUL",
        B.edit((NAME + 31, "B", ord("z"))))
    add("r11_period_0", "bad_field", 11, "period_us 0", B.edit((PERIOD, "<I", 0)))
    add("r11_period_0_and_box_kp_nan", "bad_field", 11, "period 0 and box_kp NaN: row 11 before row 12",
        B.edit((PERIOD, "<I", 0), (BOX_KP, "<f", float("nan"))))

    # ---- row 12: header floats finite ----
    inf, nan = float("inf"), float("nan")
    add("r12_box_kp_nan", "non_finite", 12, "box_kp NaN", B.edit((BOX_KP, "<f", nan)))
    add("r12_box_kd_inf", "non_finite", 12, "box_kd +inf", B.edit((BOX_KD, "<f", inf)))
    add("r12_joint_upper_inf", "non_finite", 12, "a joint's upper limit +inf",
        B.edit((B.joint_off(pick("inf-joint", J), UPPER), "<f", inf)))
    add("r12_joint_kd_nan", "non_finite", 12, "the last joint's kd NaN", B.edit((B.joint_off(J - 1, KD), "<f", nan)))
    add("r12_channel_scale_nan", "non_finite", 12, "a channel's scale NaN (every sample of it would be NaN)",
        B.edit((B.chan_off(pick("nan-chan", C), SCALE), "<f", nan)))
    add("r12_channel_offset_minus_inf", "non_finite", 12, "the last channel's offset -inf",
        B.edit((B.chan_off(C - 1, OFFSET), "<f", -inf)))
    add("r12_nan_and_negative_gain", "non_finite", 12, "box_kp -1 and a joint's lower NaN: row 12 before row 13",
        B.edit((BOX_KP, "<f", -1.0), (B.joint_off(0, LOWER), "<f", nan)))

    # ---- row 13: limits and gains ----
    jl = pick("limit-joint", J)
    add("r13_box_kd_negative", "bad_field", 13, "box_kd -0.5", B.edit((BOX_KD, "<f", -0.5)))
    add("r13_joint_lower_above_upper", "bad_field", 13, "a joint's lower > upper",
        B.edit((B.joint_off(jl, LOWER), "<f", float(p.upper[jl]) + 0.5)))
    add("r13_joint_velocity_0", "bad_field", 13, "a joint's velocity limit 0", B.edit((B.joint_off(jl, VELOCITY), "<f", 0.0)))
    add("r13_joint_effort_negative", "bad_field", 13, "a joint's effort limit negative",
        B.edit((B.joint_off(jl, EFFORT), "<f", -float(p.effort[jl]))))
    add("r13_joint_kp_negative", "bad_field", 13, "a joint's kp -1", B.edit((B.joint_off(jl, KP), "<f", -1.0)))
    add("r13_negative_gain_and_unknown_kind", "bad_field", 13,
        "box_kp -1 and channel 0 of kind 0: row 13 before row 14",
        B.edit((BOX_KP, "<f", -1.0), (B.chan_off(0, KIND), "<H", 0)))

    # ---- row 14: channel records ----
    cc = B.chan("contact_active", 0)
    ch = B.chan("hand_force", 0)
    cx = pick("layout-chan", C)
    add("r14_kind_0", "bad_channel_layout", 14, "a channel of kind 0 (unassigned)",
        B.edit((B.chan_off(cx, KIND), "<H", 0)))
    add("r14_kind_11", "bad_channel_layout", 14, "a channel of kind 11 (unassigned)",
        B.edit((B.chan_off(cx, KIND), "<H", 11)))
    add("r14_q_index_17", "bad_channel_layout", 14, f"q index {J}: beyond the joints",
        B.edit((B.chan_off(q[J - 1], INDEX), "<H", J)))
    add("r14_hand_force_index_6", "bad_channel_layout", 14, "hand_force index 6 (0..5)",
        B.edit((B.chan_off(B.chan("hand_force", 5), INDEX), "<H", 6)))
    add("r14_unit_wrong", "bad_channel_layout", 14, "a q channel with unit 2 (rad/s), not 1 (rad)",
        B.edit((B.chan_off(cq, UNIT), "<H", 2)))
    add("r14_reserved_nonzero", "bad_channel_layout", 14, "a channel's reserved u16 = 1",
        B.edit((B.chan_off(cx, CH_RESERVED), "<H", 1)))
    add("r14_scale_0", "bad_channel_layout", 14, "a channel's scale 0", B.edit((B.chan_off(ch, SCALE), "<f", 0.0)))
    add("r14_scale_negative", "bad_channel_layout", 14, "a channel's scale negative",
        B.edit((B.chan_off(ch, SCALE), "<f", -float(p.scale[ch]))))
    add("r14_contact_scale_2", "bad_channel_layout", 14, "contact_active with scale 2",
        B.edit((B.chan_off(cc, SCALE), "<f", 2.0)))
    add("r14_contact_offset_half", "bad_channel_layout", 14, "contact_active with offset 0.5",
        B.edit((B.chan_off(cc, OFFSET), "<f", 0.5)))
    add("r14_duplicate_channel", "bad_channel_layout", 14, "q[1]'s record says q[0]: q[0] twice",
        B.edit((B.chan_off(q[1], INDEX), "<H", 0)))
    cb = q[pick("kind-flip", J - 1) + 1]
    add("r14_kind_bit_flip_crc_fixed", "bad_channel_layout", 14,
        "bit 2 of a q record's kind flipped (q -> box_theta, index > 0), CRC recomputed",
        B.edit((B.chan_off(cb, KIND), "<H", 1 ^ 4)))
    add("r14_layout_and_padding", "bad_channel_layout", 14, "a unit wrong and the padding not zero: row 14 before 15",
        B.edit((B.chan_off(cq, UNIT), "<H", 0), (n - 4 - B.pad, "<H", 0x0101)))

    # ---- row 15: sample padding ----
    add("r15_padding_nonzero", "bad_field", 15, "a sample padding byte not zero", B.edit((n - 5, "B", 1)))
    add("r15_padding_and_raw_min", "bad_field", 15, "padding not zero and a raw -32768: row 15 before row 16",
        B.edit((n - 6, "B", 0x80), (B.sample_off(k, B.chan("box_theta", 0)), "<h", -32768)))

    # ---- row 16: values ----
    add("r16_raw_minus_32768", "value_outside_limits", 16, "a box_theta raw -32768 (never written, refused)",
        B.edit((B.sample_off(k, B.chan("box_theta", 0)), "<h", -32768)))
    upper = f32(q_hi - 3 * sq)
    assert q_hi - upper > 1.5 * _tol(sq, upper) and upper >= float(p.lower[jq])
    add("r16_q_beyond_upper", "value_outside_limits", 16,
        f"joint {jq}'s upper limit 3 steps below its largest q: beyond the tolerance of one step",
        B.edit((B.joint_off(jq, UPPER), "<f", upper)))
    add("r16_q_offset_shifted", "value_outside_limits", 16, f"q[{jq}]'s offset moved above its upper limit",
        B.edit((B.chan_off(cq, OFFSET), "<f", f32(float(p.upper[jq]) + 1.0 + 32767 * sq))))
    qd = [B.chan("qd", j) for j in range(J)]
    qd_peak = [float(np.abs(B.values(c)).max()) for c in qd]
    jv = int(np.argmax(qd_peak))
    vel = f32(qd_peak[jv] - 3 * float(p.scale[qd[jv]]))
    assert qd_peak[jv] - vel > 1.5 * _tol(float(p.scale[qd[jv]]), vel) and vel > 0
    add("r16_qd_beyond_velocity", "value_outside_limits", 16,
        f"joint {jv}'s velocity limit 3 steps below its largest |qd|", B.edit((B.joint_off(jv, VELOCITY), "<f", vel)))
    ti = [B.chan("tau_id", j) for j in range(J)]
    ti_peak = [float(np.abs(B.values(c)).max()) for c in ti]
    je = int(np.argmax(ti_peak))
    eff = f32(ti_peak[je] - 3 * float(p.scale[ti[je]]))
    assert ti_peak[je] - eff > 1.5 * _tol(float(p.scale[ti[je]]), eff) and eff > 0
    add("r16_tau_id_beyond_effort", "value_outside_limits", 16,
        f"joint {je}'s effort limit 3 steps below its largest |tau_id|", B.edit((B.joint_off(je, EFFORT), "<f", eff)))
    js = pick("sum-joint", J)
    e = float(p.effort[js])
    s = f32(0.7 * e / 32767)
    a, c = B.chan("tau_id", js), B.chan("tau_contact", js)
    patches = [(B.chan_off(a, SCALE), "<f", s), (B.chan_off(a, OFFSET), "<f", 0.0),
               (B.chan_off(c, SCALE), "<f", s), (B.chan_off(c, OFFSET), "<f", 0.0)]
    for kk in range(N):
        patches += [(B.sample_off(kk, a), "<h", 32767 if kk == k else 0), (B.sample_off(kk, c), "<h", 32767 if kk == k else 0)]
    add("r16_torque_sum_beyond_effort", "value_outside_limits", 16,
        f"joint {js}: tau_id and tau_contact each 0.7 x effort in row {k}, within the limit; their sum 1.4 x is not",
        B.edit(*patches))
    add("r16_contact_active_2", "value_outside_limits", 16, "a contact_active raw 2 (flags are 0 or 1)",
        B.edit((B.sample_off(k, cc), "<h", 2)))
    add("r16_contact_active_minus_1", "value_outside_limits", 16, "a contact_active raw -1",
        B.edit((B.sample_off(N - 1, B.chan("contact_active", 1)), "<h", -1)))
    cr = B.chan("force_torque_ratio", 0)
    add("r16_ratio_negative", "value_outside_limits", 16,
        "force_torque_ratio[0]'s offset moved so that its values are below 0",
        B.edit((B.chan_off(cr, OFFSET), "<f", f32(float(p.offset[cr]) - float(B.values(cr).max()) - 1.0))))
    add("r16_hand_force_beyond_float32", "value_outside_limits", 16,
        "hand_force[0] scale 3e38 and a raw 2: the value, 6e38, is beyond float32 (inf in the firmware's float32 "
        "decoding), though hand_force has no limit", B.edit((B.chan_off(ch, SCALE), "<f", 3.0e38),
                                                           (B.chan_off(ch, OFFSET), "<f", 0.0),
                                                           (B.sample_off(k, ch), "<h", 2)))
    cbt = B.chan("box_torque", 0)
    add("r16_box_torque_offset_beyond_float32", "value_outside_limits", 16,
        "box_torque offset 3e38, scale 1e34, a raw 32767: 3e38 + 3.3e38 is beyond float32",
        B.edit((B.chan_off(cbt, SCALE), "<f", 1.0e34), (B.chan_off(cbt, OFFSET), "<f", 3.0e38),
               (B.sample_off(k, cbt), "<h", 32767)))
    names = [x.name for x in out]
    assert len(names) == len(set(names))
    return out


def manifest(case_list: list[Case], base: bytes) -> dict:
    return {
        "about": "The plan-table conformance corpus (docs/plan-format.md, \"Conformance corpus\"): every reader "
                 "(C++ exemplar-plan inspect --robot, the firmware core, the Python reader) gives each file exactly "
                 "its reason. Written by `python -m exemplar.formats.plan_conformance`; do not edit.",
        "seed": SEED,
        "robot": "data/robot/humanoid.urdf",
        "robot_identity": f"0x{read_plan(base).robot_identity:08x}",
        "robot_joints": ROBOT_JOINTS,
        "base": {"file": BASE_NAME, "origin": BASE_ORIGIN},
        "files": {c.name: {"reason": c.reason, "row": c.row, "why": c.why} for c in case_list},
    }


def reasons_text(case_list: list[Case]) -> str:
    lines = ["# FILE REASON: the reason every plan-table reader gives FILE (docs/plan-format.md,",
             "# \"Conformance corpus\"). Written by python -m exemplar.formats.plan_conformance; do not edit."]
    return "\n".join(lines + [f"{c.name} {c.reason}" for c in case_list]) + "\n"


def render(base: bytes) -> dict[str, bytes]:
    """Every file of the corpus: name -> bytes."""
    cl = cases(base)
    files = {c.name: c.data for c in cl}
    files["manifest.json"] = (json.dumps(manifest(cl, base), indent=1) + "\n").encode()
    files["reasons.txt"] = reasons_text(cl).encode()
    return files


def differences(files: dict[str, bytes], folder: pathlib.Path) -> list[str]:
    """What differs between `files` and the corpus folder (missing, extra, different)."""
    have = {p.name for p in folder.iterdir() if p.is_file()} if folder.is_dir() else set()
    out = [f"{name}: missing" for name in sorted(set(files) - have)]
    out += [f"{name}: not written by the generator" for name in sorted(have - set(files))]
    out += [f"{name}: differs" for name in sorted(set(files) & have) if (folder / name).read_bytes() != files[name]]
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m exemplar.formats.plan_conformance", allow_abbrev=False,
                                 description="Write (or --check) the plan-table conformance corpus: malformed "
                                             "tables and the reason code every reader must give each "
                                             "(docs/plan-format.md, \"Conformance corpus\").")
    ap.add_argument("--out", type=pathlib.Path, default=CORPUS_DIR, metavar="DIR",
                    help=f"the corpus folder (default {CORPUS_DIR.relative_to(ROOT)})")
    ap.add_argument("--from", dest="source", type=pathlib.Path, metavar="PLAN",
                    help=f"derive a new base from this real plan table (for {ROBOT_URDF.name}); default: the "
                         f"folder's own {BASE_NAME}")
    ap.add_argument("--check", action="store_true", help="write nothing; exit 1 if the folder differs")
    args = ap.parse_args(argv)
    try:
        if args.source:
            base = derive_base(args.source.read_bytes())
        else:
            base = (args.out / BASE_NAME).read_bytes()
        read_plan(base, expected_identity=robot_identity(ROBOT_URDF), expected_joints=ROBOT_JOINTS)  # valid, ours
        files = render(base)
    except (OSError, ValueError) as e:
        print(f"plan_conformance: {args.source or args.out / BASE_NAME}: {e}", file=sys.stderr)
        return 2
    diff = differences(files, args.out)
    if args.check:
        for line in diff:
            print(f"plan_conformance: {args.out}/{line}", file=sys.stderr)
        print(f"{args.out}: {'differs from' if diff else 'is'} what the generator writes ({len(files) - 2} tables)")
        return 1 if diff else 0
    args.out.mkdir(parents=True, exist_ok=True)
    for name in [line.split(":")[0] for line in diff if line.endswith("not written by the generator")]:
        if name.endswith(".bin"):
            (args.out / name).unlink()
    for name, data in files.items():
        (args.out / name).write_bytes(data)
    counts: dict[str, int] = {}
    for c in cases(base):
        counts[c.reason] = counts.get(c.reason, 0) + 1
    print(f"{args.out}: {len(files) - 2} tables, " + ", ".join(f"{r} {n}" for r, n in sorted(counts.items())))
    return 0


if __name__ == "__main__":
    sys.exit(main())
