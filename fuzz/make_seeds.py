#!/usr/bin/env python3
"""Writes the seed corpora of fuzz/corpus/<harness>/ (committed; run again only
when a format changes): small real inputs of each harness.

  fuzz_fw_upload    a real plan table (exemplar-plan's, the shipped
                    demonstration on box-30x52) cut to 1, 2, 5 and 20 rows
                    (sample_count, total_size and CRC set to match)
  fuzz_fw_commands  operation scripts: upload, LOAD, ARM, the approach, START,
                    the plan, ABORT, RESET, SET_GAINS (fw_commands.c's opcodes)
  fuzz_fw_can       frames as the drives, the vision node and the host send
                    them (cantools, can/exemplar.dbc): a FEEDBACK set, BOX_STATE,
                    FW_COMMAND, an upload of a 1-row plan
  fuzz_sim_can      SERVO frames of every bus, REQUESTs, FW_HEARTBEAT, steps
  fuzz_fw_lcm       joint_state_t, box_state_t, fw_command_t, plan_chunk_t as
                    encoded by exemplar_lcm (the classes the host uses)
  fuzz_sim_lcm      joint_command_t as the firmware sends it, sim_clock_t as
                    the host grants the clock
  fuzz_json         every JSON file of data/ and sim/scenarios/

Usage: .venv/bin/python fuzz/make_seeds.py --plan PLAN.bin
"""
import argparse
import json
import pathlib
import shutil
import struct
import sys
import zlib

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "python"))

import cantools  # noqa: E402

from exemplar_lcm.exemplar import (box_state_t, fw_command_t, joint_command_t,  # noqa: E402
                                   joint_state_t, plan_chunk_t, sim_clock_t)

CORPUS = ROOT / "fuzz" / "corpus"
BUSES = ["TORSO", "R_SHOULDER", "R_FOREARM", "L_SHOULDER", "L_FOREARM"]


def cut_plan(plan: bytes, rows: int) -> bytes:
    header = struct.unpack_from("<I", plan, 12)[0]
    channels = struct.unpack_from("<H", plan, 62)[0]
    body = plan[header:header + 2 * channels * rows]
    body += b"\0" * (-len(body) % 4)
    out = bytearray(plan[:header] + body + b"\0\0\0\0")
    struct.pack_into("<I", out, 8, len(out))
    struct.pack_into("<I", out, 56, rows)
    struct.pack_into("<I", out, len(out) - 4, zlib.crc32(out[:-4]))
    return bytes(out)


def write(harness: str, name: str, data: bytes) -> None:
    d = CORPUS / harness
    d.mkdir(parents=True, exist_ok=True)
    (d / name).write_bytes(data)


def fw_commands() -> None:
    cmd = lambda c, seq: bytes([0, c]) + struct.pack("<H", seq)  # noqa: E731
    steps = lambda k: bytes([9, k - 1])  # noqa: E731  k (<= 32) plain steps near the plan
    fresh = bytes([1, 4 | 8, 0]) + bytes(17) + bytes([0, 5])  # a step: joint state on row 0, a valid box sample
    gains = bytes([0, 6, 9, 0]) + bytes([3, 4, 2])  # SET_GAINS 20, 4, 1
    run = (bytes([4, 255]) + cmd(1, 1) + fresh + cmd(2, 2) + steps(32) + fresh + cmd(3, 3)
           + steps(32) * 2 + cmd(4, 4) + steps(4) + cmd(5, 5))
    write("fuzz_fw_commands", "full-run", run)
    write("fuzz_fw_commands", "refusals", cmd(2, 1) + cmd(3, 2) + cmd(1, 3) + bytes([5]) + cmd(1, 4) + cmd(7, 5))
    write("fuzz_fw_commands", "gains-drive-fault", bytes([4, 10]) + cmd(1, 1) + gains + fresh + cmd(2, 2)
          + steps(10) + bytes([6, 3]) + steps(3) + cmd(5, 3) + bytes([7, 8, 1, 0]))


def can_frames(db, plan: bytes) -> None:
    def rec(bus: int, name: str, **sig) -> bytes:
        m = db.get_message_by_name(name)
        full = {s.name: 0 for s in m.signals}
        full.update(sig)
        data = m.encode(full, strict=False)
        node, cmd = m.frame_id >> 5, m.frame_id & 0x1F
        return bytes([bus, node, cmd, len(data)]) + data

    torque_bus = {}
    for b, bus in enumerate(BUSES):
        for s in db.get_message_by_name("SERVO_" + bus).signals:
            if s.name.endswith("_torque"):
                torque_bus[s.name[:-len("_torque")].upper()] = b
    feedback = [m for m in db.messages if m.name.endswith("_FEEDBACK")]

    def feedback_set(seq: int) -> bytes:
        out = b""
        for m in feedback:
            joint = m.name[:-len("_FEEDBACK")]
            out += rec(torque_bus[joint], m.name, seq=seq, position=0.1, velocity=0.0, torque=1.0)
        return out

    box = rec(0, "BOX_STATE", seq=1, valid=1, capture_age=0.02, theta=0.05, quat_w=1.0)
    command = lambda c, seq: rec(0, "FW_COMMAND", command=c, sequence=seq, box_kp=-1, box_kd=-1, joint_gain_scale=-1)  # noqa
    tick = b"\xf0"
    one = cut_plan(plan, 1)
    upload = rec(0, "UPLOAD_BEGIN", upload_id=7, total_size=len(one), plan_crc=zlib.crc32(one[:-4]))
    frame_bytes = 60
    for i in range(0, len(one), frame_bytes):
        chunk = one[i:i + frame_bytes].ljust(frame_bytes, b"\0")
        sig = {"upload_id": 7, "frame_index": i // frame_bytes}
        sig.update({"data_%02d" % k: chunk[k] for k in range(frame_bytes)})
        upload += rec(0, "UPLOAD_DATA", **sig)
    for lockstep in (0, 1):
        steps = b"".join(feedback_set(s) + (box if s % 16 == 0 else b"") + tick for s in range(1, 6))
        write("fuzz_fw_can", "feedback-%s" % ("lockstep" if lockstep else "realtime"), bytes([lockstep]) + steps)
    write("fuzz_fw_can", "upload-load-arm", bytes([1]) + upload + command(1, 1) + feedback_set(1) + tick
          + command(2, 2) + feedback_set(2) + tick + command(4, 3) + command(5, 4))
    write("fuzz_fw_can", "heartbeats", bytes([0]) + b"".join(
        rec(torque_bus[m.name[:-len("_HEARTBEAT")]], m.name, state=1, counter=3)
        for m in db.messages if m.name.endswith("_HEARTBEAT") and m.name[:-len("_HEARTBEAT")] in torque_bus)
        + rec(0, "VISION_HEARTBEAT", state=1, counter=1))

    servo = b""
    for b, bus in enumerate(BUSES):
        m = db.get_message_by_name("SERVO_" + bus)
        sig = {s.name: 0.5 for s in m.signals if s.name.endswith("_torque")}
        sig.update(seq=1, mode=1)
        servo += rec(b, m.name, **sig)
    requests = b"".join(rec(torque_bus[m.name[:-len("_REQUEST")]], m.name, request=1)
                        for m in db.messages if m.name.endswith("_REQUEST"))
    hb = rec(0, "FW_HEARTBEAT", state=3, counter=1)
    write("fuzz_sim_can", "servo-steps", (servo + b"\xf0") * 3 + b"\xf0" * 6 + servo + b"\xf1")
    write("fuzz_sim_can", "requests-heartbeat", b"\xf2\x03\x01" + requests + hb + servo + b"\xf0")


def lcm_messages(plan: bytes) -> None:
    def rec(channel: int, msg) -> bytes:
        data = msg.encode()
        return bytes([channel]) + struct.pack("<H", len(data)) + data

    js = joint_state_t()
    js.utime, js.step, js.num_joints = 1000, 1, 17
    js.position = [0.1] * 24
    box = box_state_t()
    box.utime, box.capture_utime, box.valid, box.theta = 21000, 1000, True, 0.05
    box.quaternion = [1.0, 0.0, 0.0, 0.0]

    def command(c, seq):
        m = fw_command_t()
        m.command, m.sequence, m.box_kp, m.box_kd, m.joint_gain_scale = c, seq, -1.0, -1.0, -1.0
        return rec(2, m)

    one = cut_plan(plan, 1)
    chunks = b""
    for off in range(0, len(one), 1024):
        m = plan_chunk_t()
        m.upload_id, m.total_size, m.plan_crc = 3, len(one), struct.unpack("<i", one[-4:])[0]
        m.offset, m.length = off, min(1024, len(one) - off)
        m.data = one[off:off + 1024].ljust(1024, b"\0")
        chunks += rec(3, m)
    write("fuzz_fw_lcm", "lockstep-run", bytes([1]) + chunks + command(1, 1) + rec(0, js) + rec(1, box)
          + command(2, 2) + rec(0, js) + command(4, 3) + command(5, 4))
    write("fuzz_fw_lcm", "realtime", bytes([0]) + rec(0x80, js) + rec(0x81, box) + command(6, 1))

    jc = joint_command_t()
    jc.utime, jc.step, jc.sequence, jc.mode, jc.num_joints = 1000, 1, 1, 1, 17
    jc.torque = [0.5] * 24
    write("fuzz_sim_lcm", "torque", jc.encode())
    jc.mode, jc.torque = 0, [0.0] * 24
    write("fuzz_sim_lcm", "limp", jc.encode())
    grant = sim_clock_t()
    grant.utime, grant.run_until_utime = 1_700_000_000_000_000, 250_000
    write("fuzz_sim_lcm", "clock-grant", grant.encode())


def shorten_demonstration(text: bytes) -> bytes:
    """A demonstration with every 8th sample of its trajectory (and joint rows): the
    same file, small enough for the fuzzer's 4 KiB inputs."""
    doc = json.loads(text)
    if doc.get("format") != "exemplar-demonstration":
        return text
    tr = doc["trajectory"]
    keep = sorted(set(range(0, len(tr["t"]), 8)) | {len(tr["t"]) - 1})
    tr["t"] = [tr["t"][i] for i in keep]
    tr["theta"] = [tr["theta"][i] for i in keep]
    if isinstance(doc.get("joints"), dict):
        q = doc["joints"]["q"]
        doc["joints"]["q"] = [q[i] for i in range(0, len(q), 16)]
    return json.dumps(doc, separators=(",", ":")).encode()


def json_files() -> None:
    files = sorted(ROOT.glob("data/*.json")) + sorted(ROOT.glob("data/*/*.json")) + sorted(
        ROOT.glob("sim/scenarios/*.json"))
    for f in files:
        write("fuzz_json", "%s-%s" % (f.parent.name, f.name), shorten_demonstration(f.read_bytes()))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--plan", required=True, help="a real plan table (exemplar-plan plan ... -o plan.bin)")
    a = ap.parse_args()
    plan = pathlib.Path(a.plan).read_bytes()
    for rows in (1, 2, 5, 20):
        write("fuzz_fw_upload", "plan-%drows.bin" % rows, cut_plan(plan, rows))
    fw_commands()
    can_frames(cantools.database.load_file(str(ROOT / "can" / "exemplar.dbc")), plan)
    lcm_messages(plan)
    json_files()
    return 0


if __name__ == "__main__":
    sys.exit(main())
