"""exemplar.canbus.decode (python/exemplar/canbus/decode.py) on a hand-made candump log: decoded signals,
unknown ids, bad lengths, frames on the wrong bus and error frames."""
import subprocess
import sys

import cantools

from exemplar.canbus import decode as can_decode


def test_decode_a_log(tmp_path):
    db = cantools.database.load_file(str(can_decode.DBC))
    fb = db.get_message_by_name("R_ELBOW_FEEDBACK")
    data = fb.encode({"seq": 9, "limp": 0, "error": 1, "position": 1.25, "velocity": -0.5, "torque": 12.345})
    log = tmp_path / "candump.log"
    log.write_text("\n".join([
        f"(1000.000001) vcan2 {fb.frame_id:03X}##1{data.hex().upper()}",   # r_forearm is vcan2
        f"(1000.000002) vcan0 {fb.frame_id:03X}##1{data.hex().upper()}",   # wrong bus
        "(1000.000003) vcan0 7FF##1DEADBEEF",                               # unknown id
        f"(1000.000004) vcan2 {fb.frame_id:03X}##1DEAD",                    # bad length
        "(1000.000005) vcan0 20000004#0000000000000000",                     # error frame
        "",
    ]))
    frames, counts = can_decode.decode_file(log)
    assert counts == {"frames": 5, "decoded": 2, "unknown": 1, "bad_length": 1, "wrong_bus": 1, "error_frames": 1}
    s = frames[0]["signals"]
    assert s["seq"] == 9 and s["error"] == 1 and abs(s["position"] - 1.25) < 1e-9 and abs(s["torque"] - 12.345) < 1e-9
    assert frames[0]["fd"] and frames[0]["brs"] and "problem" not in frames[0]
    r = subprocess.run([sys.executable, "-m", "exemplar.canbus.decode", str(log)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert "R_ELBOW_FEEDBACK seq=9, limp=0, error=1, position=1.25 rad, velocity=-0.5 rad/s, torque=12.345 Nm" in lines[0]
    assert "but its bus is r_forearm" in lines[1] and "unknown id" in lines[2] and "bad length 2" in lines[3]
    assert "5 frames: 2 decoded" in r.stderr
    log.write_text("garbage\n")
    r = subprocess.run([sys.executable, "-m", "exemplar.canbus.decode", str(log)], capture_output=True, text=True)
    assert r.returncode == 1 and "not a candump log line" in r.stderr
