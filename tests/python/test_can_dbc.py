"""Everything that must agree with can/exemplar.dbc: the generated C (through
build/bin/exemplar-can-roundtrip) against cantools' Python encoding, the id rule
and node layout, the protocol numbers (DBC attributes) in C and Python, the robot
model, the quantisation claims, the generated doc."""
import dataclasses
import importlib.util
import math
import pathlib
import random
import re
import subprocess

import pytest

import cantools

from exemplar.canbus import layout as layout_mod
from exemplar.canbus.layout import CONSTANTS, Layout, attr
from exemplar.paths import BIN

ROOT = pathlib.Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("gen_can_doc", ROOT / "tools" / "codegen" / "gen_can_doc.py")
can_doc = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(can_doc)
ROUNDTRIP = BIN / "exemplar-can-roundtrip"
URDF = ROOT / "data" / "robot" / "humanoid.urdf"
FD_SIZES = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64}
ENCODER_17BIT = 2 * math.pi / 2**17  # rad per count of a 17-bit absolute joint encoder


@pytest.fixture(scope="module")
def lay():
    return Layout.load()


@pytest.fixture(scope="module")
def urdf_joints():
    from exemplar.formats.urdf import Robot  # the one Python reader of the URDF

    robot = Robot(URDF)
    return [(name, dataclasses.asdict(robot.limits[name])) for name in robot.actuated]


def raw_range(sig):
    return (-(1 << (sig.length - 1)), (1 << (sig.length - 1)) - 1) if sig.is_signed else (0, (1 << sig.length) - 1)


def random_raws(msg, rng, n):
    """n raw-value dicts: the extremes first, then uniform random ones."""
    lo = {s.name: raw_range(s)[0] for s in msg.signals}
    hi = {s.name: raw_range(s)[1] for s in msg.signals}
    out = [lo, hi, {s.name: 0 for s in msg.signals}]
    for _ in range(n):
        out.append({s.name: rng.randint(*raw_range(s)) for s in msg.signals})
    return out


@pytest.fixture(scope="module")
def roundtrip():
    if not ROUNDTRIP.is_file():
        pytest.fail(f"{ROUNDTRIP} is missing: build with `make` first", pytrace=False)

    def run(lines):
        r = subprocess.run([str(ROUNDTRIP)], input="\n".join(lines) + "\n", capture_output=True, text=True,
                           timeout=60, check=True)
        return r.stdout.splitlines()
    return run


def test_generated_c_packs_like_cantools(lay, roundtrip):
    rng = random.Random(2024)
    cases, lines = [], []
    for msg in lay.db.messages:
        for raws in random_raws(msg, rng, 40):
            cases.append((msg, raws))
            lines.append(msg.name + " " + " ".join(str(raws[s.name]) for s in msg.signals))
    out = roundtrip(lines)
    assert len(out) == len(cases)
    for (msg, raws), line in zip(cases, out):
        assert not line.startswith("ERROR"), line
        hexpart, unpacked, decoded = (p.split() for p in line.split("|"))
        want = msg.encode(raws, scaling=False, strict=False, padding=False)
        assert hexpart[0] == want.hex(), f"{msg.name} {raws}: C {hexpart[0]} != cantools {want.hex()}"
        assert [int(v) for v in unpacked] == [raws[s.name] for s in msg.signals], msg.name
        phys = msg.decode(want, decode_choices=False, scaling=True)
        for k, s in enumerate(msg.signals):
            c_phys, c_in_range, c_reencoded = float(decoded[3 * k]), decoded[3 * k + 1], int(decoded[3 * k + 2])
            assert c_phys == pytest.approx(phys[s.name], rel=1e-15, abs=1e-15), f"{msg.name}.{s.name}"
            in_range = (s.minimum is None or phys[s.name] >= s.minimum - 1e-12) and \
                       (s.maximum is None or phys[s.name] <= s.maximum + 1e-12)
            assert c_in_range == ("1" if in_range else "0"), f"{msg.name}.{s.name} raw {raws[s.name]}"
            assert c_reencoded == raws[s.name], f"{msg.name}.{s.name}: encode(decode(raw)) != raw in C"


def test_servo_helpers_match_the_dbc(lay, roundtrip):
    rng = random.Random(5)
    lines, cases = [], []
    for bi, bus in enumerate(lay.buses):
        joints = lay.bus_joints(bus)
        for _ in range(30):
            seq, mode = rng.randint(0, 255), rng.randint(0, 1)
            torques = [rng.randint(-32768, 32767) for _ in joints]
            lines.append(f"SERVO {bi} {seq} {mode} " + " ".join(map(str, torques)))
            cases.append((bus, joints, seq, mode, torques))
    for (bus, joints, seq, mode, torques), line in zip(cases, roundtrip(lines)):
        msg = lay.servo_message(bus)
        raws = {"seq": seq, "mode": mode, **{f"{j.name}_torque": t for j, t in zip(joints, torques)}}
        hexpart, back = line.split("|")
        assert hexpart.strip() == msg.encode(raws, scaling=False).hex()
        assert [int(v) for v in back.split()] == [seq, mode] + torques


def test_c_layout_tables_match_the_dbc(lay, roundtrip):
    out = roundtrip(["JOINTS"])
    assert [ln.split() for ln in out] == [
        [j.name, str(j.node_id), str(j.bus_index), str(j.slot), str(j.index)] for j in lay.joints]


def test_joints_are_the_robot_models_in_order(lay, urdf_joints):
    assert [j.name for j in lay.joints] == [name for name, _ in urdf_joints]
    assert [j.index for j in lay.joints] == list(range(len(urdf_joints)))


def test_ids_follow_node_shift_cmd(lay):
    db = lay.db
    assert len({m.frame_id for m in db.messages}) == len(db.messages)
    for m in db.messages:
        node = attr(m, "Node")
        assert node in lay.node_ids, f"{m.name}: Node attribute {node!r} is no node"
        assert lay.node_of(m.frame_id) == lay.node_ids[node], f"{m.name}: id 0x{m.frame_id:03X} not in node {node}'s range"
        assert not m.is_extended_frame and m.frame_id <= 0x7FF
        assert m.is_fd and str(attr(m, "CANFD_BRS")) == "1", f"{m.name}: every frame is CAN FD with BRS"
        assert m.length in FD_SIZES, f"{m.name}: {m.length} bytes is no CAN FD length"
        assert float(attr(m, "BudgetHz")) > 0
        assert node in m.senders or node in m.receivers, f"{m.name}: node {node} neither sends nor receives it"
    ids = sorted(lay.node_ids.values())
    assert len(ids) == len(set(ids)) and all(0 <= i <= 63 for i in ids)
    for j in lay.joints:
        assert j.node_id == j.index + 1  # EXEMPLAR_CAN_JOINT_NODE(j)
        for kind, cmd in lay.drive_kinds.items():
            m = lay.message(f"{j.node}_{kind}")
            assert m.frame_id == j.node_id << lay.id_shift | cmd
            assert attr(m, "Bus") == j.bus
    for bi, bus in enumerate(lay.buses):
        m = lay.servo_message(bus)
        assert m.frame_id == lay.node_ids["FW_SERVO"] << lay.id_shift | (1 + bi)
        assert attr(m, "Bus") == bus
        assert [s.name for s in m.signals] == ["seq", "mode"] + [f"{j.name}_torque" for j in lay.bus_joints(bus)]


def test_every_node_has_a_heartbeat(lay):
    beats = {m.senders[0] for m in lay.db.messages if m.name.endswith("HEARTBEAT")}
    robot_nodes = {n.name for n in lay.db.nodes} - {"HOST", "FW_SERVO"}  # FW_SERVO is the firmware: FW beats
    assert robot_nodes <= beats
    assert attr(lay.message("FW_HEARTBEAT"), "Bus") == "*"


def signature(msg):
    return [(s.name, s.start, s.length, s.is_signed, s.scale, s.offset, s.minimum, s.maximum, s.unit,
             dict(s.choices or {})) for s in msg.signals] + [msg.length, attr(msg, "BudgetHz"),
                                                             attr(msg, "GenMsgCycleTime")]


def test_all_drives_share_one_layout(lay):
    """exemplar_can_layout.h aliases the first joint's functions for every joint."""
    for kind in lay.drive_kinds:
        ref = signature(lay.message(f"{lay.joints[0].node}_{kind}"))
        for j in lay.joints[1:]:
            assert signature(lay.message(f"{j.node}_{kind}")) == ref, f"{j.node}_{kind} differs"
    torque = {(s.scale, s.offset, s.length, s.is_signed) for m in lay.db.messages for s in m.signals
              if s.name.endswith("torque")}
    assert len(torque) == 1, "SERVO and FEEDBACK torques share one scale (exemplar_can_servo_pack takes raw)"


def test_quantisation_and_ranges_fit_the_robot(lay, urdf_joints):
    fb = {s.name: s for s in lay.message(f"{lay.joints[0].node}_FEEDBACK").signals}
    assert fb["position"].scale <= ENCODER_17BIT / 20  # 2 urad vs 47.9 urad
    for name, lim in urdf_joints:
        assert fb["position"].minimum < lim["lower"] and lim["upper"] < fb["position"].maximum, name
        assert fb["velocity"].maximum >= 2 * lim["velocity"], name
        assert fb["torque"].maximum >= lim["effort"] and -fb["torque"].minimum >= lim["effort"], name
        assert fb["torque"].scale <= lim["effort"] / 2000, name  # <= 0.05% of the drive's range
    box = {s.name: s for s in lay.message("BOX_STATE").signals}
    assert box["theta"].scale <= 1e-5 and box["quat_w"].maximum >= 1.0


def test_doc_is_generated_from_the_dbc(lay):
    text = can_doc.generate(lay)
    doc = can_doc.DOC.read_text()
    assert doc == text, "docs/can-protocol.md is stale: run `.venv/bin/python tools/codegen/gen_can_doc.py`"
    for m in lay.db.messages:
        assert re.search(rf"`{m.name}`", doc), m.name
    for a in CONSTANTS:
        assert f"`{a}` | {lay.constants[a]} |" in doc, a


def test_protocol_numbers_are_dbc_attributes(lay):
    """Every command id and protocol number is a DBC attribute, each frame's id follows from them."""
    assert lay.drive_kinds == {"HEARTBEAT": lay.cmds["HEARTBEAT"], "REQUEST": lay.cmds["REQUEST"],
                               "FEEDBACK": lay.cmds["FEEDBACK"]}
    assert set(lay.cmds) == {"HEARTBEAT", "REQUEST", "FEEDBACK", "BOX_STATE", "FW_STATUS", "FW_COMMAND",
                             "UPLOAD_BEGIN", "UPLOAD_DATA", "UPLOAD_ACK"}
    assert len(set(lay.cmds.values())) == len(lay.cmds)
    servo = {lay.servo_message(b).name for b in lay.buses}
    for m in lay.db.messages:
        kind = lay.message_kind(m)
        if m.name in servo:
            assert kind is None
            continue
        assert kind is not None, f"{m.name} has no Cmd attribute"
        assert m.name.endswith(kind), (m.name, kind)
        assert m.frame_id == lay.can_id(lay.node_ids[attr(m, "Node")], lay.cmds[kind])
        assert lay.cmd_of(m.frame_id) != lay.cmd_mask  # cmd 0x1F stays unused: the simulator's unknown-id fault
    assert lay.cmd_mask == (1 << lay.id_shift) - 1 and lay.node_mask | lay.cmd_mask == 0x7FF
    assert lay.upload_block_bytes == lay.upload_frame_bytes * lay.upload_block_frames
    assert lay.upload_data_offset * 8 + 8 * lay.upload_frame_bytes == 8 * lay.message("UPLOAD_DATA").length
    # no protocol number is written in the Python that reads them
    src = pathlib.Path(layout_mod.__file__).read_text()
    for v in [lay.upload_frame_bytes, lay.upload_block_frames, lay.constants["UploadAckTimeoutMs"]] + \
             [f"0x{c:02X}" for c in lay.cmds.values() if c > 9]:
        assert not re.search(rf"(?<![\w.]){v}\b", src), f"{v} written in {layout_mod.__file__}"


def test_c_constants_are_the_dbcs(lay, roundtrip):
    c = dict(ln.split() for ln in roundtrip(["CONSTANTS"]))
    for a, (cname, _) in CONSTANTS.items():
        assert int(c[cname]) == lay.constants[a] == attr(lay.db, a), a
    for kind, v in lay.cmds.items():
        assert int(c[f"CMD_{kind}"]) == v
    assert int(c["CMD_MASK"]) == lay.cmd_mask and int(c["NODE_MASK"]) == lay.node_mask
    assert int(c["UPLOAD_BLOCK_BYTES"]) == lay.upload_block_bytes
    assert int(c["UPLOAD_DATA_OFFSET"]) == lay.upload_data_offset
    width = {n: lay.message(m).get_signal_by_name(s).length
             for n, m, s in [("UPLOAD_ID_MASK", "UPLOAD_BEGIN", "upload_id"),
                             ("COMMAND_SEQUENCE_MASK", "FW_COMMAND", "sequence")]}
    assert int(c["UPLOAD_ID_MASK"]) == lay.upload_id_mask == (1 << width["UPLOAD_ID_MASK"]) - 1
    assert int(c["COMMAND_SEQUENCE_MASK"]) == lay.command_sequence_mask == (1 << width["COMMAND_SEQUENCE_MASK"]) - 1
    assert int(c["HEARTBEAT_CYCLE_TIME_MS"]) == attr(lay.message(f"{lay.joints[0].node}_HEARTBEAT"), "GenMsgCycleTime")
    fb = lay.message(f"{lay.joints[0].node}_FEEDBACK")
    box = lay.message("BOX_STATE")
    torque = lay.servo_message(lay.buses[0]).get_signal_by_name(f"{lay.bus_joints(lay.buses[0])[0].name}_torque")
    for name, sig in [("FEEDBACK_POSITION", fb.get_signal_by_name("position")),
                      ("FEEDBACK_TORQUE", fb.get_signal_by_name("torque")), ("SERVO_TORQUE", torque),
                      ("BOX_STATE_THETA", box.get_signal_by_name("theta")),
                      ("BOX_STATE_QUAT_W", box.get_signal_by_name("quat_w"))]:
        assert float(c[f"{name}_MIN"]) == sig.minimum and float(c[f"{name}_MAX"]) == sig.maximum, name


def test_dbc_survives_a_cantools_round_trip(lay, tmp_path):
    """DBC tools keep the attributes: cantools writes the database back and reads the same layout."""
    out = tmp_path / "again.dbc"
    out.write_text(lay.db.as_dbc_string())
    again = Layout(cantools.database.load_file(str(out), strict=True))
    assert again.constants == lay.constants and again.cmds == lay.cmds
    assert [(j.name, j.node_id, j.bus, j.slot) for j in again.joints] == [(j.name, j.node_id, j.bus, j.slot)
                                                                         for j in lay.joints]
    assert {m.name: again.message_kind(m) for m in again.db.messages} == \
        {m.name: lay.message_kind(m) for m in lay.db.messages}


def test_an_id_off_the_rule_is_refused(lay, tmp_path):
    text = layout_mod.DBC.read_text()
    line = f'BA_ "CmdBoxState" {lay.cmds["BOX_STATE"]};'
    assert line in text
    bad = tmp_path / "bad.dbc"
    bad.write_text(text.replace(line, f'BA_ "CmdBoxState" {lay.cmds["BOX_STATE"] + 1};'))
    with pytest.raises(ValueError, match="BOX_STATE: id"):
        Layout.load(bad)


def test_readme_numbers_are_the_dbcs(lay):
    """can/README.md's table of protocol numbers is hand-written: it must say what the DBC says."""
    text = (ROOT / "can" / "README.md").read_text()
    for a in CONSTANTS:
        m = re.search(rf"^\| `{a}` \| (\d+) \|", text, re.M)
        assert m and int(m.group(1)) == lay.constants[a], f"can/README.md: {a}"


def test_a_counter_of_two_widths_is_refused(tmp_path):
    """upload_id wraps at one mask (EXEMPLAR_CAN_UPLOAD_ID_MASK): its frames must agree on its width."""
    text = layout_mod.DBC.read_text()
    line = ' SG_ upload_id : 0|16@1+ (1,0) [0|65535] "" HOST'  # UPLOAD_ACK's (the others go to FW)
    assert text.count(line) == 1
    bad = tmp_path / "bad.dbc"
    bad.write_text(text.replace(line, ' SG_ upload_id : 0|15@1+ (1,0) [0|32767] "" HOST'))
    with pytest.raises(ValueError, match="different widths"):
        Layout.load(bad)
