#!/usr/bin/env python3
"""The CAN scenario of tests/python/test_can_vcan.py, run inside tests/vcan/run.sh.

    tests/vcan/run.sh --buses 2 --rw OUT -- python tests/vcan/exchange.py OUT

Everything that needs vcan happens here, in one VM boot (or namespace);
the test then checks what it wrote to OUT:
  fw.json, drive.json  two processes (python-can, CAN FD, the DBC through
                       cantools): "fw" encodes SERVO_TORSO torque commands and
                       sends them on vcan0, "drive" receives, decodes, records
                       them and answers WAIST_YAW_FEEDBACK echoing seq and torque
  upload.json          then the plan upload (python/exemplar/canbus/upload.py): "fw"
                       plays the uploader (HOST), "drive" the firmware's receiver:
                       a clean upload, one cut after 10 frames (probed: not
                       complete) and resumed, and a corrupt one (refused)
  candump-*.log        `candump -l` of vcan0 and vcan1 during that exchange
  ping.txt             exemplar-can-ping round trips (C, raw sockets), blocking
                       and busy-polling
  nested.json          tests/vcan/run.sh run again in here, where the kernel has
                       vcan: the network-namespace way, its exit status and output
Roles: exchange.py fw OUT / exchange.py drive OUT (started by the default role).
"""
import json
import os
import pathlib
import random
import signal
import subprocess
import sys
import time

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent.parent
DBC = ROOT / "can" / "exemplar.dbc"
N_FRAMES = 20
PY = sys.executable


def bus(filters):
    import can
    return can.Bus(interface="socketcan", channel="vcan0", fd=True,
                   can_filters=[{"can_id": i, "can_mask": 0x7FF, "extended": False} for i in filters])


def wait_file(path, timeout):
    end = time.monotonic() + timeout
    while not path.exists():
        if time.monotonic() > end:
            raise SystemExit(f"exchange: waited {timeout} s for {path.name}, which never came")
        time.sleep(0.01)


def role_drive(out):
    import can
    import cantools
    db = cantools.database.load_file(str(DBC))
    cmd = db.get_message_by_name("SERVO_TORSO")
    fb = db.get_message_by_name("WAIST_YAW_FEEDBACK")
    b = bus([cmd.frame_id])
    (out / "drive.ready").write_text("ready\n")
    got = []
    try:
        while len(got) < N_FRAMES:
            m = b.recv(timeout=30)
            if m is None:
                raise SystemExit(f"drive: no SERVO_TORSO for 30 s after {len(got)} frames")
            sig = cmd.decode(m.data, decode_choices=False)
            got.append({"id": m.arbitration_id, "fd": m.is_fd, "brs": m.bitrate_switch, "len": len(m.data),
                        "signals": sig})
            reply = fb.encode({"seq": sig["seq"], "limp": 0, "error": 0, "position": 0.123456,
                               "velocity": -1.5, "torque": sig["waist_yaw_torque"]})
            b.send(can.Message(arbitration_id=fb.frame_id, data=reply, is_extended_id=False, is_fd=True,
                               bitrate_switch=True))
        (out / "drive.json").write_text(json.dumps(got, indent=1))
        receive_uploads(b, db, out)
    finally:
        b.shutdown()


def receive_uploads(b, db, out):
    """Stand-in firmware: answer uploads until the third one ended (the corrupt one, REFUSED)."""
    import can
    from exemplar.canbus.upload import COMPLETE, REFUSED, UploadReceiver
    begin, data, ack = (db.get_message_by_name(n) for n in ("UPLOAD_BEGIN", "UPLOAD_DATA", "UPLOAD_ACK"))
    b.set_filters([{"can_id": i, "can_mask": 0x7FF, "extended": False} for i in (begin.frame_id, data.frame_id)])
    rx, ends, plans = UploadReceiver(), 0, []
    while ends < 3:
        m = b.recv(timeout=30)
        if m is None:
            raise SystemExit("drive: no upload frame for 30 s")
        sig = (begin if m.arbitration_id == begin.frame_id else data).decode(m.data, decode_choices=False)
        a = rx.begin(sig) if m.arbitration_id == begin.frame_id else rx.data(sig)
        if a is None:
            continue
        b.send(can.Message(arbitration_id=ack.frame_id, data=ack.encode(a), is_extended_id=False, is_fd=True,
                           bitrate_switch=True))
        if a["status"] in (COMPLETE, REFUSED) and m.arbitration_id == data.frame_id:
            ends += 1
            plans.append({"status": a["status"], "sha": __import__("hashlib").sha256(rx.buf).hexdigest()})
    (out / "upload_rx.json").write_text(json.dumps({"ends": plans, "stray": rx.stray}))


def role_fw(out):
    import can
    import cantools
    db = cantools.database.load_file(str(DBC))
    cmd = db.get_message_by_name("SERVO_TORSO")
    fb = db.get_message_by_name("WAIST_YAW_FEEDBACK")
    b = bus([fb.frame_id])
    wait_file(out / "drive.ready", 60)
    rng = random.Random(7)
    sent, answers, rtts = [], [], []
    try:
        for k in range(N_FRAMES):
            # Torques on the 0.005 N m grid, so the decoded values are these exactly.
            sig = {"seq": k, "mode": "TORQUE" if k % 5 else "LIMP"}
            for j in ("waist_yaw", "waist_pitch", "waist_roll"):
                sig[f"{j}_torque"] = rng.randint(-32768, 32767) * 0.005
            data = cmd.encode(sig)
            t0 = time.perf_counter()
            b.send(can.Message(arbitration_id=cmd.frame_id, data=data, is_extended_id=False, is_fd=True,
                               bitrate_switch=True))
            m = b.recv(timeout=10)
            if m is None:
                raise SystemExit(f"fw: no WAIST_YAW_FEEDBACK for frame {k} within 10 s")
            rtts.append(time.perf_counter() - t0)
            sent.append({"signals": {**sig, "mode": 1 if k % 5 else 0}, "data": data.hex()})
            answers.append({"id": m.arbitration_id, "signals": fb.decode(m.data)})
        (out / "fw.json").write_text(json.dumps({"sent": sent, "answers": answers, "rtt_s": rtts}, indent=1))
        send_uploads(b, db, out)
    finally:
        b.shutdown()


def send_uploads(b, db, out):
    import hashlib
    import struct
    import zlib
    from exemplar.canbus.upload import CanUploader, UploadRefused
    b.set_filters([{"can_id": db.get_message_by_name("UPLOAD_ACK").frame_id, "can_mask": 0x7FF, "extended": False}])
    body = random.Random(3).randbytes(1996)
    plan = body + struct.pack("<I", zlib.crc32(body) & 0xFFFFFFFF)
    res = {"sha": hashlib.sha256(plan).hexdigest(), "size": len(plan)}
    t0 = time.perf_counter()
    up = CanUploader(b, db)
    res["clean"] = {"ack": up.upload(plan, upload_id=1), "frames": up.sent_frames, "s": time.perf_counter() - t0}
    up = CanUploader(b, db)
    res["cut"] = {"ret": up.upload(plan, upload_id=2, stop_after_frames=10), "frames": up.sent_frames}
    res["probe"] = up._begin(plan, 2)
    up = CanUploader(b, db)
    res["resumed"] = {"ack": up.upload(plan, upload_id=2), "frames": up.sent_frames}
    bad = bytearray(plan)
    bad[500] ^= 0xFF
    try:
        CanUploader(b, db).upload(bytes(bad), upload_id=3)
        res["corrupt"] = "accepted"
    except UploadRefused as e:
        res["corrupt"] = e.ack
    (out / "upload.json").write_text(json.dumps(res, indent=1))


def run_all(out):
    t0 = time.monotonic()
    dumps = [subprocess.Popen(["candump", "-l", "vcan0", "vcan1"], cwd=out, stdout=subprocess.DEVNULL)]
    time.sleep(0.2)
    procs = {r: subprocess.Popen([PY, __file__, r, str(out)]) for r in ("drive", "fw")}
    rcs = {r: p.wait(timeout=120) for r, p in procs.items()}
    for d in dumps:
        d.send_signal(signal.SIGINT)
        d.wait(timeout=10)
    t1 = time.monotonic()
    ping = ROOT / "build" / "bin" / "exemplar-can-ping"
    lines = []
    for spin in ("0", "1"):
        env = {**os.environ, "EXEMPLAR_CAN_SPIN": spin}
        echo = subprocess.Popen([str(ping), "echo", "vcan1", "0.5"], env=env, stdout=subprocess.PIPE, text=True)
        time.sleep(0.1)
        p = subprocess.run([str(ping), "ping", "vcan1", "300"], env=env, capture_output=True, text=True)
        echo.wait(timeout=30)
        lines.append(f"{'spin' if spin == '1' else 'poll'} rc={p.returncode} {p.stdout.strip()} {p.stderr.strip()}")
    (out / "ping.txt").write_text("\n".join(lines) + "\n")
    t2 = time.monotonic()
    nested = subprocess.run([str(HERE / "run.sh"), "--buses", "3", "--", "sh", "-c",
                             "ip -br link | grep -c vcan; echo to-stderr >&2; exit 3"],
                            capture_output=True, text=True)
    (out / "nested.json").write_text(json.dumps({"rc": nested.returncode, "stdout": nested.stdout,
                                                 "stderr": nested.stderr}))
    (out / "times.json").write_text(json.dumps({"exchange_s": t1 - t0, "ping_s": t2 - t1,
                                                "nested_s": time.monotonic() - t2, "roles": rcs}))
    return 0 if all(rc == 0 for rc in rcs.values()) else 1


def main():
    if len(sys.argv) == 3 and sys.argv[1] in ("fw", "drive"):
        out = pathlib.Path(sys.argv[2])
        return (role_fw if sys.argv[1] == "fw" else role_drive)(out) or 0
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    return run_all(pathlib.Path(sys.argv[1]))


if __name__ == "__main__":
    sys.exit(main())
