"""The Python plan-table reader against the C++ writer (docs/plan-format.md).

The C++ side writes its fixtures through exemplar-common-tests
(PlanTableFixture.WriteFilesForPython, into EXEMPLAR_PLAN_FIXTURE_DIR): a table shaped
like the shipped demonstration (17 joints, 301 samples) and a small one, the C++
reader's decoded numbers (%.17g CSV), the writer's input and its quantisation errors.
"""
import math
import os
import pathlib
import struct
import subprocess

import numpy as np
import pytest

from exemplar.formats.plan_table import (KINDS, Plan, PlanFormatError, Reason, crc32, plan_size, read_plan,
                                 standard_layout, write_plan)
from exemplar.paths import BIN

ROOT = pathlib.Path(__file__).resolve().parents[2]
# EXEMPLAR_COMMON_TESTS: another build of the test binary (default: the one `make` builds).
COMMON_TESTS = pathlib.Path(os.environ.get("EXEMPLAR_COMMON_TESTS", BIN / "exemplar-common-tests"))


@pytest.fixture(scope="module")
def fixtures(tmp_path_factory):
    if not COMMON_TESTS.is_file():
        pytest.fail(f"{COMMON_TESTS} is missing: build it with `make` in {ROOT} first", pytrace=False)
    out = tmp_path_factory.mktemp("plan_fixtures")
    r = subprocess.run([str(COMMON_TESTS), "--gtest_filter=PlanTableFixture.WriteFilesForPython"],
                       env={**os.environ, "EXEMPLAR_PLAN_FIXTURE_DIR": str(out)}, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and (out / "shipped.bin").is_file(), f"fixture writer failed:\n{r.stdout}\n{r.stderr}"
    return out


def load(fixtures, name):
    data = (fixtures / f"{name}.bin").read_bytes()
    lines = (fixtures / f"{name}_decoded.csv").read_text().splitlines()
    header = lines[0].split(",")
    decoded = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])
    source = np.loadtxt(fixtures / f"{name}_input.csv", delimiter=",", ndmin=2)
    qerr = np.array([float(v) for v in (fixtures / f"{name}_quant_error.txt").read_text().split()])
    return data, header, decoded, source, qerr


def flip_reason(byte):
    """What a single-bit flip of this byte must give (fields read before the CRC name their own defect)."""
    if byte < 4:
        return Reason.BAD_MAGIC
    if byte < 6:
        return Reason.UNSUPPORTED_VERSION
    if 8 <= byte < 12:
        return Reason.SIZE_MISMATCH
    return Reason.CRC_MISMATCH


def reason_of(buf, **kw):
    try:
        read_plan(buf, **kw)
    except PlanFormatError as e:
        return e.reason
    return Reason.OK


def with_good_crc(data, offset, fmt, value):
    b = bytearray(data)
    struct.pack_into(fmt, b, offset, value)
    struct.pack_into("<I", b, len(b) - 4, crc32(memoryview(b)[:-4]))
    return bytes(b)


@pytest.mark.parametrize("name", ["shipped", "small"])
def test_cpp_table_reads_to_the_same_numbers(fixtures, name):
    data, header, decoded, source, qerr = load(fixtures, name)
    meta = dict(line.split("=", 1) for line in (fixtures / "meta.txt").read_text().split())
    plan = read_plan(data)
    assert plan.robot_name == meta["robot_name"]
    assert plan.robot_identity == int(meta["robot_identity"])
    assert plan.period_us == int(meta["period_us"])
    assert header == ["t_s"] + plan.names
    assert plan.samples.dtype == np.float64
    # The same doubles as the C++ reader, bit for bit, and the same times.
    assert np.array_equal(plan.samples, decoded[:, 1:])
    assert np.array_equal(plan.t, decoded[:, 0])
    # Within the stated quantisation error (scale/2) of the writer's input; the C++
    # writer's reported per-channel error is exactly the maximum.
    err = np.abs(plan.samples - source)
    assert np.all(err <= 0.5 * plan.scale.astype(np.float64) * (1 + 1e-12))
    assert np.array_equal(err.max(axis=0), qerr)
    assert read_plan((fixtures / f"{name}.bin")).crc == plan.crc  # a path works too


def test_shipped_size_layout_and_dict_access(fixtures):
    data = (fixtures / "shipped.bin").read_bytes()
    plan = read_plan(data, expected_identity=0x5A17C0DE, expected_joints=17)
    assert len(data) == plan_size(17, 81, 301) == 50568 <= 64 * 1024
    assert list(zip(plan.kinds.tolist(), plan.indices.tolist())) == standard_layout(17)
    assert plan["q"].shape == (301, 17)
    assert plan["tau_contact"].shape == (301, 17)
    assert plan["hand_force"].shape == (301, 6)
    assert plan["contact_active"].shape == (301, 2)
    assert plan["box_theta"].shape == (301,)
    assert np.array_equal(plan["q"][:, 3], plan["q[3]"])
    assert np.array_equal(plan["hand_force"][:, 4], plan["hand_force[4]"])
    assert set(np.unique(plan["contact_active"])) == {0.0, 1.0}
    assert plan.units[0] == "rad" and plan.units[-1] == "1"
    assert "box_torque" in plan and "q[16]" in plan and "q[17]" not in plan
    with pytest.raises(KeyError):
        plan["qdd"]
    assert plan.t[-1] == pytest.approx(3.0)


@pytest.mark.parametrize("name", ["shipped", "small"])
def test_python_writer_reproduces_the_cpp_bytes(fixtures, name):
    data = (fixtures / f"{name}.bin").read_bytes()
    assert write_plan(read_plan(data)) == data


def test_every_single_bit_flip_of_the_small_table_is_refused(fixtures):
    # Exhaustive: 8 x 1024 flips of a table with every channel kind.
    b = bytearray((fixtures / "small.bin").read_bytes())
    assert len(b) == 1024
    for i in range(len(b)):
        for bit in range(8):
            b[i] ^= 1 << bit
            assert reason_of(b) == flip_reason(i), (i, bit)
            b[i] ^= 1 << bit
    assert reason_of(b) == Reason.OK


def test_bit_flips_of_the_shipped_table_header_crc_and_a_stride_of_samples(fixtures):
    # All 405k flips would take minutes in Python; CRC-32 catches every single-bit error
    # by construction and the exhaustive test above covers every code path. Here: every
    # bit of the 1800-byte header and of the CRC, and one bit of every 7th sample byte.
    b = bytearray((fixtures / "shipped.bin").read_bytes())
    hs = plan_size(17, 81, 0) - 4
    targets = [(i, bit) for i in range(hs) for bit in range(8)]
    targets += [(i, bit) for i in range(len(b) - 4, len(b)) for bit in range(8)]
    targets += [(i, i % 8) for i in range(hs, len(b) - 4, 7)]
    for i, bit in targets:
        b[i] ^= 1 << bit
        assert reason_of(b) == flip_reason(i), (i, bit)
        b[i] ^= 1 << bit
    assert reason_of(b) == Reason.OK


def test_every_truncation_and_trailing_byte_is_refused(fixtures):
    data = (fixtures / "shipped.bin").read_bytes()
    view = memoryview(data)
    for n in range(len(data)):
        assert reason_of(view[:n]) == Reason.SIZE_MISMATCH, n
    for extra in (b"\0", b"\0" * 4, b"x" * 7):
        assert reason_of(data + extra) == Reason.SIZE_MISMATCH


def test_robot_mismatch_and_joint_count_refused(fixtures):
    data = (fixtures / "shipped.bin").read_bytes()
    assert reason_of(data, expected_identity=0x5A17C0DE) == Reason.OK
    with pytest.raises(ValueError, match="robot_mismatch.*0x5a17c0de"):
        read_plan(data, expected_identity=0x12345678)
    assert reason_of(data, expected_joints=16) == Reason.BAD_JOINT_COUNT


def test_defects_behind_a_good_crc_get_their_reason(fixtures):
    data = (fixtures / "small.bin").read_bytes()  # 3 joints, 25 channels, 9 samples
    jt, ct = 96, 96 + 3 * 24
    hs = ct + 25 * 16
    cases = [
        (4, "<H", 2, Reason.UNSUPPORTED_VERSION),
        (6, "<H", 1, Reason.BAD_FIELD),
        (60, "<H", 0, Reason.BAD_JOINT_COUNT),
        (62, "<H", 0, Reason.BAD_CHANNEL_LAYOUT),
        (12, "<I", 0, Reason.SIZE_MISMATCH),
        (56, "<I", 8, Reason.SIZE_MISMATCH),
        (52, "<I", 0, Reason.BAD_FIELD),
        (20, "<B", 0, Reason.BAD_FIELD),
        (76, "<f", math.nan, Reason.NON_FINITE),
        (jt + 4, "<f", math.inf, Reason.NON_FINITE),
        (ct + 12, "<f", math.nan, Reason.NON_FINITE),
        (jt, "<f", 3.0, Reason.BAD_FIELD),  # lower > upper
        (ct, "<H", 99, Reason.BAD_CHANNEL_LAYOUT),
        (ct + 2, "<H", 1, Reason.BAD_CHANNEL_LAYOUT),  # q[1] twice
        (ct + 4, "<H", 2, Reason.BAD_CHANNEL_LAYOUT),
        (ct + 8, "<f", -1e-4, Reason.BAD_CHANNEL_LAYOUT),
        (jt, "<f", -2.0, Reason.VALUE_OUTSIDE_LIMITS),  # q[0] starts at -2.5
        (jt + 12, "<f", 1.0, Reason.VALUE_OUTSIDE_LIMITS),  # effort of joint 0
        (hs + 2 * 2, "<h", -32768, Reason.VALUE_OUTSIDE_LIMITS),
        (hs + 2 * 24, "<h", 2, Reason.VALUE_OUTSIDE_LIMITS),  # contact_active[1] = 2
    ]
    for offset, fmt, value, want in cases:
        assert reason_of(with_good_crc(data, offset, fmt, value)) == want, (offset, fmt, value)


def test_writer_refuses_what_the_reader_would(fixtures):
    plan = read_plan((fixtures / "small.bin").read_bytes())
    plan.robot_name = "x" * 32
    with pytest.raises(PlanFormatError) as e:
        write_plan(plan)
    assert e.value.reason == Reason.BAD_FIELD
    plan = read_plan((fixtures / "small.bin").read_bytes())
    plan.kinds[0] = 42
    with pytest.raises(PlanFormatError) as e:
        write_plan(plan)
    assert e.value.reason == Reason.BAD_CHANNEL_LAYOUT
    assert isinstance(e.value, ValueError) and "bad_channel_layout" in str(e.value)
    assert 42 not in KINDS and isinstance(plan, Plan)
