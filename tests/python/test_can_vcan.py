"""CAN FD on real (virtual) buses: tests/vcan/run.sh boots one VM (or opens one
network namespace where the kernel has vcan) for this whole module and runs
tests/vcan/exchange.py in it; the tests check what it left behind.
Load tolerated: any that lets the boot finish within run.sh's --timeout-s 240;
nothing here is timed but the C round trip, whose median must stay under 20 ms
(200-450 us measured quiet). Seen passing beside one CPU hog per core (make test-can-hog).
Never skipped: if vcan cannot be had, the fixture fails with run.sh's reason."""
import json
import os
import pathlib
import re
import subprocess
import sys

import pytest

from exemplar.paths import BIN

pytestmark = pytest.mark.vm  # the CAN tier: vcan, or Debian's kernel under QEMU (make test-all)

ROOT = pathlib.Path(__file__).resolve().parents[2]
RUN = ROOT / "tests" / "vcan" / "run.sh"
PING = BIN / "exemplar-can-ping"
CUT_FRAMES = 10  # tests/vcan/exchange.py cuts its second upload after this many UPLOAD_DATA frames


def upload_frames(size):
    """UPLOAD_DATA frames of a plan of size bytes: the DBC's UploadFrameBytes a frame, the last one short."""
    from exemplar.canbus.layout import Layout
    return -(-size // Layout.default().upload_frame_bytes)


@pytest.fixture(scope="module")
def out(tmp_path_factory):
    if not PING.is_file():
        pytest.fail(f"{PING} is missing: build with `make` first", pytrace=False)
    d = tmp_path_factory.mktemp("vcan")
    r = subprocess.run([str(RUN), "--buses", "2", "--rw", str(d), "--timeout-s", "240", "--",
                        sys.executable, str(ROOT / "tests" / "vcan" / "exchange.py"), str(d)],
                       capture_output=True, text=True, timeout=300)
    (d / "run.log").write_text(r.stdout + r.stderr)
    if r.returncode != 0:
        pytest.fail(f"tests/vcan/run.sh exchange.py exited {r.returncode}:\n{r.stdout}\n{r.stderr}", pytrace=False)
    return d


def test_torque_commands_cross_the_bus(out):
    fw = json.loads((out / "fw.json").read_text())
    drive = json.loads((out / "drive.json").read_text())
    assert len(fw["sent"]) == len(drive) == 20
    for sent, got in zip(fw["sent"], drive):
        assert got["id"] == 0x001 and got["fd"] and got["brs"] and got["len"] == 8
        assert got["signals"].keys() == sent["signals"].keys()
        for k, v in sent["signals"].items():
            assert got["signals"][k] == pytest.approx(v, abs=1e-9), k


def test_the_drive_answers_each_command(out):
    fw = json.loads((out / "fw.json").read_text())
    for sent, ans in zip(fw["sent"], fw["answers"]):
        assert ans["id"] == 0x029
        assert ans["signals"]["seq"] == sent["signals"]["seq"]
        assert ans["signals"]["torque"] == pytest.approx(sent["signals"]["waist_yaw_torque"], abs=1e-9)
        assert ans["signals"]["position"] == pytest.approx(0.123456, abs=1e-6)


def test_candump_log_decodes_with_the_dbc(out):
    fw = json.loads((out / "fw.json").read_text())
    logs = list(out.glob("candump-*.log"))
    assert len(logs) == 1, logs
    r = subprocess.run([sys.executable, "-m", "exemplar.canbus.decode", str(logs[0])], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    summary = re.search(r"(\d+) frames: (\d+) decoded, 0 unknown id, 0 bad length, 0 on a wrong bus, 0 error frames",
                        r.stderr)
    assert summary and summary.group(1) == summary.group(2), r.stderr
    lines = r.stdout.splitlines()
    size = json.loads((out / "upload.json").read_text())["size"]
    assert sum(" UPLOAD_DATA upload_id=1, frame_index=" in ln for ln in lines) == upload_frames(size)  # the clean upload
    servo = [ln for ln in r.stdout.splitlines() if " SERVO_TORSO " in ln]
    assert len(servo) == 20
    for ln, sent in zip(servo, fw["sent"]):
        assert ln.split()[1] == "vcan0"
        for k, v in sent["signals"].items():
            if k.endswith("_torque"):
                assert f"{k}={v:.9g} Nm" in ln, (k, ln)
        assert f"seq={sent['signals']['seq']}," in ln
        assert ("mode=TORQUE" if sent["signals"]["mode"] else "mode=LIMP") in ln
    assert sum(" WAIST_YAW_FEEDBACK " in ln for ln in r.stdout.splitlines()) == 20


def test_c_round_trip(out):
    lines = (out / "ping.txt").read_text().splitlines()
    assert len(lines) == 2
    for ln in lines:
        assert ln.split()[1] == "rc=0", ln
        assert "300 round trips" in ln and "lost 0, wrong 0" in ln, ln
        median = float(re.search(r"median ([0-9.]+) us", ln).group(1))
        assert 0 < median < 20000, ln
    print("\n" + "\n".join(lines))


def test_run_sh_in_a_kernel_with_vcan_uses_a_namespace(out):
    """Inside the VM the kernel has vcan: run.sh takes the netns way; exit status and streams pass through."""
    nested = json.loads((out / "nested.json").read_text())
    assert nested["rc"] == 3, nested
    assert nested["stdout"] == "3\n", nested
    assert nested["stderr"] == "to-stderr\n", nested


def test_run_sh_says_why_it_cannot_run():
    r = subprocess.run([str(RUN), "--buses", "99", "--", "true"], capture_output=True, text=True)
    assert r.returncode == 125 and "CANNOT RUN" in r.stderr and "--buses" in r.stderr
    r = subprocess.run([str(RUN)], capture_output=True, text=True)
    assert r.returncode == 125 and "no command given" in r.stderr
    has_vcan = subprocess.run(["unshare", "--net", "--", "ip", "link", "add", "dev", "vcan0", "type", "vcan"],
                              capture_output=True).returncode == 0
    if not has_vcan:
        r = subprocess.run([str(RUN), "--", "true"], capture_output=True, text=True,
                           env={**os.environ, "EXEMPLAR_VCAN_MODE": "netns"})
        assert r.returncode == 125 and "cannot create vcan interfaces" in r.stderr, r.stderr


def test_a_user_mode_linux_that_cannot_boot_falls_back_to_tcg_once_chosen_by_auto():
    """A UML kernel that dies before the command (here /bin/false as the kernel) is run.sh's
    problem, not the command's: auto retries the command under TCG; a forced uml says why
    it cannot run (125). Where the kernel has vcan, auto takes netns and never boots UML."""
    env = {k: v for k, v in os.environ.items() if k != "EXEMPLAR_VCAN_MODE"}
    if subprocess.run([str(RUN), "--print-way"], capture_output=True, text=True, env=env).stdout.strip() != "uml":
        pytest.skip("run.sh's auto does not take user-mode Linux on this machine")
    env["EXEMPLAR_VCAN_UML"] = "/bin/false"
    r = subprocess.run([str(RUN), "--", "bash", "-c", "echo $EXEMPLAR_VCAN_WAY; exit 3"],
                       capture_output=True, text=True, env=env, timeout=120)
    assert r.returncode == 3 and r.stdout == "tcg\n", (r.returncode, r.stdout, r.stderr)
    assert "did not start the command" in r.stderr and "taking tcg" in r.stderr, r.stderr
    r = subprocess.run([str(RUN), "--", "true"], capture_output=True, text=True,
                       env={**env, "EXEMPLAR_VCAN_MODE": "uml"}, timeout=60)
    assert r.returncode == 125 and "CANNOT RUN" in r.stderr, r.stderr


def test_plan_upload_over_can(out):
    """Block transfer over vcan: clean, cut (never complete, probe says how far) and resumed, corrupt (refused)."""
    from exemplar.canbus.layout import Layout
    frame_bytes = Layout.default().upload_frame_bytes
    up = json.loads((out / "upload.json").read_text())
    rx = json.loads((out / "upload_rx.json").read_text())
    assert up["size"] == 2000
    n = upload_frames(up["size"])  # an ack at every UPLOAD_BLOCK_BYTES and at the end
    assert up["clean"]["ack"]["status"] == 2 and up["clean"]["frames"] == n
    assert up["cut"]["ret"] is None and up["cut"]["frames"] == CUT_FRAMES
    assert up["probe"]["status"] == 0 and up["probe"]["next_offset"] == CUT_FRAMES * frame_bytes  # in progress
    assert up["resumed"]["ack"]["status"] == 2 and up["resumed"]["frames"] == n - CUT_FRAMES
    assert up["corrupt"]["status"] == 3 and up["corrupt"]["reason"] == 4  # CRC_MISMATCH
    assert [e["status"] for e in rx["ends"]] == [2, 2, 3]
    assert rx["ends"][0]["sha"] == rx["ends"][1]["sha"] == up["sha"]
