"""exemplar-fw's command line: --help, the transports, usage errors, and --plan at start
(a valid plan is loaded, a corrupt or truncated one refused with its reason). These need
no other process, so they run over LCM's in-process memq:// provider."""
import pathlib
import signal
import subprocess
import time

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def plan(shipped_plan_file):
    return shipped_plan_file


def run(fw, *args, timeout=10):
    return subprocess.run([str(fw), *map(str, args)], capture_output=True, text=True, timeout=timeout)


def test_help(fw):
    r = run(fw, "--help")
    assert r.returncode == 0
    assert "usage: exemplar-fw --transport lcm [--lcm-url URL] [--rate-hz 1000] [--lockstep] [--plan FILE]" in r.stdout
    for opt in ("--lockstep-timeout-s", "--approach-s", "--robot", "--no-realtime"):
        assert opt in r.stdout


def test_transports_and_usage_errors(fw):
    # CAN: five interfaces; where they cannot be opened (no AF_CAN here, or no such
    # interface) exit 1 with the reason; the transport itself runs in test_fw_can_vcan.py
    r = run(fw, "--transport", "can", "--can-if", "vcan0,vcan1")
    assert r.returncode == 1 and "--can-if needs 5 interface names" in r.stderr, r.stderr
    r = run(fw, "--transport", "can", "--can-if", "nosuch0,nosuch1,nosuch2,nosuch3,nosuch4")
    assert r.returncode == 1 and ("PF_CAN" in r.stderr or "no CAN interface 'nosuch0'" in r.stderr), r.stderr
    r = run(fw, "--transport", "can", "--joints", "6")
    assert r.returncode == 2 and "bus layout has 17 joints" in r.stderr
    r = run(fw)
    assert r.returncode == 2 and "--transport is required" in r.stderr
    r = run(fw, "--transport", "serial")
    assert r.returncode == 2 and "unknown transport" in r.stderr
    r = run(fw, "--transport", "lcm", "--rate-hz", "0")
    assert r.returncode == 2 and "--rate-hz" in r.stderr
    r = run(fw, "--transport", "lcm", "--bogus")
    assert r.returncode == 2 and "--bogus" in r.stderr
    r = run(fw, "--transport", "lcm", "--robot", "/nonexistent.urdf")
    assert r.returncode == 1 and "robot identity" in r.stderr


def test_plan_at_start_refused_with_reason(fw, plan, tmp_path):
    data = bytearray(plan.read_bytes())
    data[1000] ^= 0x01
    (tmp_path / "flipped.bin").write_bytes(bytes(data))
    r = run(fw, "--transport", "lcm", "--lcm-url", "memq://", "--plan", tmp_path / "flipped.bin")
    assert r.returncode == 1 and "crc_mismatch" in r.stderr, r.stderr
    (tmp_path / "half.bin").write_bytes(plan.read_bytes()[: len(data) // 2])
    r = run(fw, "--transport", "lcm", "--lcm-url", "memq://", "--plan", tmp_path / "half.bin")
    assert r.returncode == 1 and "size_mismatch" in r.stderr, r.stderr
    r = run(fw, "--transport", "lcm", "--lcm-url", "memq://", "--plan", plan, "--robot", ROOT / "data" / "scene.json")
    assert r.returncode == 1 and "robot_mismatch" in r.stderr, r.stderr
    r = run(fw, "--transport", "lcm", "--lcm-url", "memq://", "--plan", tmp_path / "missing.bin")
    assert r.returncode == 1 and "cannot read" in r.stderr


def test_plan_at_start_loads_and_runs_until_sigterm(fw, plan):
    p = subprocess.Popen([str(fw), "--transport", "lcm", "--lcm-url", "memq://", "--plan", str(plan), "--no-realtime"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(0.3)
    assert p.poll() is None, p.communicate()[1]
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=5)
    assert p.returncode == 0, err
    assert "loaded: 351 samples at 10000 us" in err  # 3 s of demonstration and the 0.5 s post-roll
    assert "timer at 1000 Hz" in err
    cycles = int(err.split("stopped after ")[1].split()[0])
    assert 150 < cycles < 600, err  # about 300 cycles of 1 ms
