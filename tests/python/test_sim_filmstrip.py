"""Test of exemplar.plots.filmstrip (issue 5): on a real simulator log (a tilted box
falling onto its next face, the robot held by the lockstep peer of
test_sim_lockstep.py) it writes a PNG filmstrip and an animated GIF; its URDF
forward kinematics puts the hands where the simulator says they are; bad input
gives exit 1 and one line on stderr."""
import json
import pathlib
import subprocess
import sys

import pytest

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(ROOT / "tools"))
sys.path.insert(0, str(HERE))

from exemplar.plots import filmstrip  # noqa: E402
import test_sim_lockstep as lockstep  # noqa: E402  (the peer and the namespace runner)

PY = sys.executable


@pytest.fixture(scope="module")
def falling_box_log(tmp_path_factory):
    work = tmp_path_factory.mktemp("filmstrip")
    plan = work / "plan.bin"
    subprocess.run([str(lockstep.PLANNER), "plan", str(ROOT / "data/demonstration.json"),
                    str(ROOT / "data/targets/box-30x52.json"), "-o", str(plan)], check=True, capture_output=True, timeout=60)
    scenario = work / "tilted.json"
    scenario.write_text(json.dumps({"format": "exemplar-sim-scenario", "version": 1, "box": {"theta": 0.6},
                                    "contacts": {"arms_with_box": False}}))
    r = lockstep.run_in_netns("lockstep", {"steps": 900, "plan": str(plan), "scenario": str(scenario),
                                           "workdir": str(work), "tag": "fall"})
    assert r["rc"] == 0, r["stderr"]
    return work / "truth-fall.lcm"


def test_forward_kinematics_matches_the_simulators_hands(falling_box_log):
    robot = filmstrip.Robot(filmstrip.DEFAULT_ROBOT)
    msgs = filmstrip.read_truth(falling_box_log)
    assert len(msgs) == 901 and msgs[0].num_joints == len(robot.actuated) == 17
    worst = 0.0
    for m in msgs[::50]:
        for h, c in enumerate(robot.hand_centres(list(m.joint_position[:m.num_joints]))):
            worst = max(worst, max(abs(c[i] - m.hand_center[3 * h + i]) for i in range(3)))
    assert worst < 1e-5, f"{worst} m"
    assert abs(msgs[-1].box_theta - 1.5708) < 0.02, "the tilted box fell onto its next face"


def test_filmstrip_png_and_gif(falling_box_log, tmp_path):
    png, gif = tmp_path / "strip.png", tmp_path / "strip.gif"
    p = subprocess.run([PY, "-m", "exemplar.plots.filmstrip", str(falling_box_log), str(png), "--gif", str(gif), "--every-s", "0.3"],
                       capture_output=True, text=True, timeout=120, cwd=ROOT)
    assert p.returncode == 0, p.stderr
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 30_000
    width, height = int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
    assert width > 2 * height, "a strip: 4 frames (0, 0.3, 0.6, 0.9 s) side by side"
    from PIL import Image
    with Image.open(gif) as im:
        assert im.n_frames >= 10


@pytest.mark.parametrize("make, message", [
    (lambda d: d / "missing.lcm", "no such log file"),
    (lambda d: (d / "empty.lcm").write_bytes(b"") or d / "empty.lcm", "no EXEMPLAR_SIM_TRUTH events"),
])
def test_bad_input_is_one_line_and_exit_1(tmp_path, make, message):
    log = make(tmp_path)
    p = subprocess.run([PY, "-m", "exemplar.plots.filmstrip", str(log), str(tmp_path / "out.png")],
                       capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert p.returncode == 1
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("exemplar.plots.filmstrip: error:") and message in lines[0], p.stderr
    assert not (tmp_path / "out.png").exists()
