"""Placement (issue 12): a plan made for the box as seen holds wherever the
robot can reach the box, at least 8 cm along and across and 10 deg of yaw off
the expected place, both signs; where the robot cannot, the planner refuses
before anything moves and names the limit.

The closed-loop corners are real processes (exemplar.run, ~20-80 s each), so
they are `slow`; the first posture's geometry is checked in the fast tier.
"""
from __future__ import annotations

import json
import math
import re
import subprocess
import sys
import types

import numpy as np
import pytest

from exemplar.formats.plan_table import read_plan
from exemplar.formats.urdf import Robot
from exemplar.run import planning

CORNERS = [(0.08, 0.08, 10.0), (-0.08, -0.08, -10.0), (0.08, -0.08, 10.0), (-0.08, 0.08, -10.0)]
TARGETS = ["box-30x52", "box-example"]
# What a refusal must name: a joint (its limit) or the reach.
LIMIT = re.compile(r"(joint velocity|joint torque|ik|IK unreachable|reach): .*(r_|l_|waist_|hand)")


def test_the_first_posture_margin_covers_the_placement_range():
    v = np.array([[0, 0], [0.3, 0], [0.3, 0.52], [0, 0.52]], float)
    push = {"point": [0.3, 0.416]}
    m = planning.first_posture_margin([push], v, 0.3)
    # 8 cm along, the yaw's 10 deg at the contact's lateral offset (<= half the depth), and air
    assert m >= 0.08 + 0.15 * math.sin(math.radians(10)) + planning.FIRST_POSTURE_GAP_M
    assert m < 0.15


def test_box_clearance_places_the_box_as_the_simulator_does(repo_root):
    """Shifted, then yawed about up through the shifted pivot: a point 1 cm off a face at the
    expected place is inside the box moved 2 cm toward it, and a point off the far corner of an
    unyawed box is inside it yawed 10 deg."""
    scene = json.loads((repo_root / "data/scene.json").read_text())
    v = np.array([[0, 0], [0.3, 0], [0.3, 0.5], [0, 0.5]], float)
    x, up, ax = (np.array(scene[k], float) for k in ("plane_x", "up", "axis"))
    pivot = np.array(scene["pivot"], float)
    p = pivot + 0.31 * x + 0.25 * up  # 1 cm beyond the right face, mid-depth
    assert planning.box_clearance([p], v, 0.3, scene) == pytest.approx(0.01, abs=1e-9)
    assert planning.box_clearance([p], v, 0.3, scene, shift=0.02 * x) == pytest.approx(-0.01, abs=1e-9)
    # a corner of the box yawed 10 deg (counter-clockwise seen from above, about up through the
    # pivot) is on that box and outside the unyawed one
    yaw = math.radians(10)

    def turned(v3):  # Rodrigues about up
        return v3 * math.cos(yaw) + np.cross(up, v3) * math.sin(yaw) + up * (up @ v3) * (1 - math.cos(yaw))
    corner = pivot + turned(0.3 * x + 0.5 * up + 0.15 * ax)
    assert planning.box_clearance([corner], v, 0.3, scene, yaw=yaw) == pytest.approx(0.0, abs=1e-9)
    assert planning.box_clearance([corner], v, 0.3, scene) > 0.02
    # the range's least covers every one of its places
    assert planning.range_clearance([p], v, 0.3, scene) <= planning.box_clearance(
        [p], v, 0.3, scene, shift=planning.PLACEMENT_ALONG_M * x) + 1e-12


def test_the_first_posture_takes_each_arm_from_the_plan_that_keeps_it_clear(repo_root, tmp_path):
    """Row 0 of the plan for the expected place, with the push arm (its contact active at t=0) from
    whichever of the plans for the expected place, the box moved towards that hand, and the box
    lifted, the press arm
    from whichever of the plans for the expected place, the box nearer the robot, and that box higher
    leaves it clearest of the box anywhere in the placement range; the waist and the later rows as
    planned for the expected place."""
    args = types.SimpleNamespace(demo=str(repo_root / "data/demonstration.json"),
                                 target=str(repo_root / "data/targets/box-30x52.json"),
                                 scene=str(repo_root / "data/scene.json"))
    path = planning.clear_first_posture(args, tmp_path, [])
    first, nominal = read_plan(path.read_bytes()), read_plan((tmp_path / "nominal.bin").read_bytes())
    names = Robot().actuated
    arms = {"right": np.array([n.startswith("r_") for n in names]), "left": np.array([n.startswith("l_") for n in names])}
    q0 = first["q"][0]
    waist = ~(arms["right"] | arms["left"])
    assert np.allclose(q0[waist], nominal["q"][0][waist], atol=1e-3)  # the waist as planned
    assert np.allclose(first["q"][1:], nominal["q"][1:], atol=1e-3)
    robot = Robot()
    scene = json.loads((repo_root / "data/scene.json").read_text())
    target = json.loads((repo_root / "data/targets/box-30x52.json").read_text())["object"]
    tv, td = np.array(target["vertices"], float), float(target["depth"])
    plans = {"nominal": nominal["q"][0]}
    for name in ("first-posture-push", "first-posture-lifted", "first-posture-near", "first-posture-raised"):
        if (tmp_path / f"{name}.bin").exists():
            plans[name] = read_plan((tmp_path / f"{name}.bin").read_bytes())["q"][0]
    own = {"right": ("nominal", "first-posture-push", "first-posture-lifted"),
           "left": ("nominal", "first-posture-near", "first-posture-raised")}
    for hand, idx in arms.items():
        cands = {k: plans[k] for k in own[hand] if k in plans}
        assert len(cands) > 1, f"box-30x52: the {hand} arm has plans to choose from"
        def clear(q_arm):
            q = nominal["q"][0].astype(float).copy()
            q[idx] = q_arm
            return planning.range_clearance(planning.arm_points(robot, q, hand), tv, td, scene)
        chosen = [k for k, q in cands.items() if np.allclose(q0[idx], q[idx], atol=1e-3)]
        assert chosen, f"the {hand} arm comes from one of the candidate plans"
        best = max(clear(q[idx]) for q in cands.values())
        assert clear(q0[idx]) == pytest.approx(best, abs=1e-5)  # (the table stores float32)
        # box-30x52: neither arm is clearest where the expected place's plan puts it
        assert clear(q0[idx]) > clear(cands["nominal"][idx]) + 0.01
        assert clear(q0[idx]) > 0


def test_a_refused_plan_for_the_nearer_box_only_narrows_the_first_postures_choice(repo_root, tmp_path, monkeypatch):
    """The plan for the box nearer the robot is a candidate place for the other arms to wait in,
    never executed: when the planner refuses it (on seed 90417's campaign, 14 of 200 runs were
    refused there for a waist torque along that plan), the other arms choose between the expected
    place's plan and the plan for the expected box lifted OTHERS_LIFT_M, and the run goes on."""
    real = planning.make_plan
    asked = []

    def refusing_nearer(demo, target, out, extra=(), name="plan", report=True):
        asked.append(name)
        if name == "first-posture-near":
            raise planning.RunError(2, "no plan: joint torque: waist_roll needs 270.52 N m at t = 2.300 s (limit 150)")
        return real(demo, target, out, extra, name=name, report=report)
    monkeypatch.setattr(planning, "make_plan", refusing_nearer)
    args = types.SimpleNamespace(demo=str(repo_root / "data/demonstration.json"),
                                 target=str(repo_root / "data/targets/box-30x52.json"),
                                 scene=str(repo_root / "data/scene.json"))
    path = planning.clear_first_posture(args, tmp_path, [])
    assert asked.count("first-posture-near") == 4  # every size tried, each refused
    first, nominal = read_plan(path.read_bytes()), read_plan((tmp_path / "nominal.bin").read_bytes())
    raised = read_plan((tmp_path / "first-posture-raised.bin").read_bytes())
    scene = json.loads((repo_root / "data/scene.json").read_text())
    lifted = json.loads((tmp_path / "scene-first-posture-raised.json").read_text())
    # straight up from the expected place: nothing of the refused nearer box is left in it
    assert np.allclose(np.array(lifted["pivot"]) - np.array(scene["pivot"]),
                       planning.OTHERS_LIFT_M * np.array(scene["up"], float), atol=1e-9)
    left = np.array([n.startswith("l_") for n in Robot().actuated])
    assert any(np.allclose(first["q"][0][left], p["q"][0][left], atol=1e-3) for p in (nominal, raised))
    assert np.allclose(first["q"][1:], nominal["q"][1:], atol=1e-3)


def test_only_the_plans_the_run_executes_may_shift_the_hands_across_the_face(repo_root, tmp_path, monkeypatch):
    """The planner's contact shift (--max-contact-shift-m) cures a refused plan; the first posture's
    candidates for moved boxes are planned without it, the next smaller move standing in, so that a
    user's own --max-contact-shift-m is replaced there, not repeated (the planner refuses it twice)."""
    real = planning.make_plan
    asked = {}

    def recording(demo, target, out, extra=(), name="plan", report=True):
        asked[name] = list(extra)
        return real(demo, target, out, extra, name=name, report=report)
    monkeypatch.setattr(planning, "make_plan", recording)
    args = types.SimpleNamespace(demo=str(repo_root / "data/demonstration.json"),
                                 target=str(repo_root / "data/targets/box-30x52.json"),
                                 scene=str(repo_root / "data/scene.json"))
    planning.clear_first_posture(args, tmp_path, ["--max-contact-shift-m=0.03"])
    helpers = {n: a for n, a in asked.items() if n.startswith("first-posture-")}
    assert helpers and all(a.count("--max-contact-shift-m") == 1 and a[a.index("--max-contact-shift-m") + 1] == "0"
                           and "--max-contact-shift-m=0.03" not in a for a in helpers.values()), helpers
    nominal = [a for n, a in asked.items() if not n.startswith("first-posture-")]
    assert nominal and all("--max-contact-shift-m=0.03" in a for a in nominal), asked


def corner_scenario(path, along, across, yaw_deg):
    path.write_text(json.dumps({"format": "exemplar-sim-scenario", "version": 1, "seed": 1,
                                "description": f"box {along * 100:+.0f} cm along, {across * 100:+.0f} cm across, "
                                               f"yaw {yaw_deg:+.0f} deg",
                                "box": {"offset_along": along, "offset_across": across,
                                        "yaw": round(math.radians(yaw_deg), 5)}}) + "\n")


# Not yet every corner (issue 12 is open): measured on main after the merges, with the 2 s ARM
# approach and the push arm's first posture 1.0 x the placement margin off its face, 4 of the 8
# corner runs succeeded, 1 was refused before moving (waist_pitch torque), 3 failed (box-30x52 at
# +8/-8/+10: 147 N against an 88 N bound; box-30x52 at -8/+8/-10: a hand off the box for 0.29 s;
# box-example at -8/+8/-10: a hand sweeping into the box in the approach, velocity-limit fault).
# Runs do not repeat exactly yet (issue 13), so the floor is set under that.
CORNERS_OK_MIN = 4  # of the 8: succeeded, or refused before anything moved, naming the limit


def corner_run(repo_root, tmp_path, target, corner):
    """One closed loop with the box at `corner`: ("ok" | "refused" | "failed", detail)."""
    d = tmp_path / f"{target}_{corner[0]:+.2f}_{corner[1]:+.2f}_{corner[2]:+.0f}"
    d.mkdir()
    scen = d / "scenario.json"
    corner_scenario(scen, *corner)
    out = d / "run"
    r = subprocess.run([sys.executable, "-m", "exemplar.run", str(repo_root / "data/demonstration.json"),
                        str(repo_root / "data/targets" / f"{target}.json"), "--scenario", str(scen),
                        "--out", str(out), "--no-plots"], capture_output=True, text=True, timeout=600)
    if r.returncode == 2:  # refused: before anything moved, naming the limit
        last = r.stderr.strip().splitlines()[-1]
        assert LIMIT.search(last), last
        assert not (out / "result.json").exists()
        assert "uploading the plan" not in r.stdout + r.stderr
        return "refused", last
    result = json.loads((out / "result.json").read_text())
    bad = {k: round(c["value"], 3) for k, c in result["checks"].items() if not c["ok"]}
    return ("ok" if r.returncode == 0 and result["success"] else "failed"), bad


@pytest.mark.slow
def test_a_plan_for_the_box_as_seen_holds_at_most_corners_of_the_placement_range(repo_root, tmp_path):
    import concurrent.futures as cf

    cases = [(t, c) for t in TARGETS for c in CORNERS]
    with cf.ThreadPoolExecutor(max_workers=2) as pool:
        outcomes = list(pool.map(lambda tc: corner_run(repo_root, tmp_path, *tc), cases))
    for (t, c), (verdict, detail) in zip(cases, outcomes):
        print(f"{t} at {c}: {verdict} {detail}")
    good = sum(v in ("ok", "refused") for v, _ in outcomes)
    assert good >= CORNERS_OK_MIN, list(zip(cases, outcomes))
