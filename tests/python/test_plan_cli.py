"""exemplar-plan plan/inspect, run as a process on the shipped demonstration.

Checks the planned contact forces at every sample against an independent LP
(scipy.optimize.linprog on the same instant), equilibrium and friction cones
recomputed here, the plan table read back by the Python reader against the
report, and the refusals (exit 2 with the failed check or the bad field).
"""
import json
import math
import subprocess

import numpy as np
import pytest
from scipy.optimize import linprog

from exemplar.formats.plan_table import read_plan, robot_identity

G = 9.81


@pytest.fixture(scope="module")
def planned(repo_root, cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("plan")
    demo = repo_root / "data" / "demonstration.json"
    target = repo_root / "data" / "targets" / "box-30x52.json"
    r = subprocess.run([str(cli), "plan", str(demo), str(target), "-o", str(out / "plan.bin"),
                        "--report", str(out / "report")], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    return out, json.loads(demo.read_text()), json.loads(target.read_text())


def rot(v, th):
    c, s = math.cos(th), math.sin(th)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


def cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


def inertial_wrench(track, k):
    """The box's m a_com and I_pivot alpha at sample k (zero when the track is quasistatic)."""
    if not track["theta_ddot"]:
        return np.zeros(2), 0.0
    th, w, a = track["theta"][k], track["theta_dot"][k], track["theta_ddot"][k]
    rc = rot(np.array(track["com"]) - np.array(track["pivot"]), th)
    m = track["mass"]
    acc = a * np.array([-rc[1], rc[0]]) - w * w * rc
    return m * acc, (track["inertia"] + m * rc @ rc) * a


def lp_optimum(track, k, mu, mu_ground, g=G):
    """min sum of hand normal forces at sample k, by linprog on cone-edge weights
    (each edge n +- mu t has unit normal part, so a hand's normal force is the sum
    of its two weights, which must reach its min_normal)."""
    th = track["theta"][k]
    pivot = np.array(track["pivot"])
    com = np.array(track["com"])
    cols, cost, least = [], [], []
    for c in track["contacts"]:
        if not c["active"][k]:
            continue
        n = rot(c["normal"], th)
        t = np.array([-n[1], n[0]])
        r = rot(np.array(c["point"]) - pivot, th)
        for s in (1, -1):
            f = n + s * mu * t
            cols.append([f[0], f[1], cross(r, f)])
            cost.append(1.0)
        least.append(c["min_normal"][k])
    for s in (1, -1):
        f = np.array([s * mu_ground, 1.0])
        cols.append([f[0], f[1], 0.0])
        cost.append(0.0)
    W = track["mass"] * g
    rc = rot(com - pivot, th)
    ma, ia = inertial_wrench(track, k)
    rhs = [ma[0], W + ma[1], ia - cross(rc, [0.0, -W])]
    A_ub = np.zeros((len(least), len(cols)))
    for h in range(len(least)):
        A_ub[h, 2 * h] = A_ub[h, 2 * h + 1] = -1.0
    res = linprog(cost, A_ub=A_ub if least else None, b_ub=-np.array(least) if least else None,
                  A_eq=np.array(cols).T, b_eq=rhs, bounds=[(0, None)] * len(cols), method="highs")
    assert res.status == 0, res.message
    return res.fun


def test_forces_at_every_sample_match_an_independent_lp(planned):
    out, demo, target = planned
    forces = json.loads((out / "report" / "forces.json").read_text())
    for name in ("target", "example"):
        tr = forces[name]
        m, mg = tr["mu_hand"], tr["mu_ground"]
        # the plan's forces carry the box's inertia; the demonstration's own (Fig 3 top) are quasistatic
        assert bool(tr["theta_ddot"]) == (name == "target") and (tr["inertia"] > 0) == (name == "target")
        assert mg == target.get("mu_ground", demo["mu_ground"]) if name == "target" else mg == demo["mu_ground"]
        assert m < target.get("mu_hand", demo["mu_hand"]) if name == "target" else m < demo["mu_hand"]  # conservative
        W = tr["mass"] * G
        pivot, com = np.array(tr["pivot"]), np.array(tr["com"])
        assert len(tr["t"]) > 250
        landed = 0
        for k in range(len(tr["t"])):
            th = tr["theta"][k]
            ma, ia = inertial_wrench(tr, k)
            fsum = np.array(tr["ground_force"][k]) + [0.0, -W] - ma
            tau = cross(rot(com - pivot, th), [0.0, -W]) - ia
            normals = 0.0
            for c in tr["contacts"]:
                f = np.array(c["force"][k])
                n = rot(c["normal"], th)
                fn, ft = f @ n, cross(n, f)
                assert fn >= -1e-9 and abs(ft) <= m * fn + 1e-9, (name, k, c["name"])
                if not c["active"][k]:
                    assert np.linalg.norm(f) == 0.0
                else:
                    assert fn >= c["min_normal"][k] - 1e-9, (name, k, c["name"])
                fsum += f
                tau += cross(rot(np.array(c["point"]) - pivot, th), f)
                normals += fn
            gx, gy = tr["ground_force"][k]
            assert gy >= -1e-9 and abs(gx) <= mg * gy + 1e-9
            best = lp_optimum(tr, k, m, mg)
            if name == "target" and th >= tr["tumble_angle"] - 1e-6:
                # landed (the post-roll): at rest, the table's resultant anywhere on the face the box
                # landed on (from the pivot to the vertex before it, turned by the tumble), and the
                # hands letting go of the LP's forces, which hold it up about the pivot alone
                assert np.abs(fsum + ma).max() < 1e-6, (name, k, fsum)
                v = np.array(tr["vertices"], float)
                face = rot(v[(tr["pivot_index"] - 1) % len(v)] - pivot, tr["tumble_angle"])
                x_cop = -tau / gy
                assert min(face[0], 0.0) - 1e-9 <= x_cop <= max(face[0], 0.0) + 1e-9, (k, x_cop, face)
                assert normals <= best + 1e-6, (name, k)
                landed += 1
                continue
            assert np.abs(fsum).max() < 1e-6 and abs(tau) < 1e-6, (name, k, fsum, tau)
            assert normals == pytest.approx(best, rel=1e-6, abs=1e-7), (name, k)
        if name == "target":
            assert landed >= 40, "the 0.5 s post-roll at 100 Hz"


def test_table_read_by_python_matches_the_report(planned, repo_root):
    out, _, _ = planned
    plan = read_plan(out / "plan.bin", expected_identity=robot_identity(repo_root / "data/robot/humanoid.urdf"))
    joints = json.loads((out / "report" / "joints.json").read_text())
    summary = json.loads((out / "report" / "summary.json").read_text())
    q = np.array(joints["q"])
    assert plan["q"].shape == q.shape
    err = summary["table"]["quantisation_error"]
    assert np.abs(plan["q"] - q).max() <= err["q"] * (1 + 1e-6) + 1e-12
    assert np.abs(plan["tau_id"] - np.array(joints["tau_id"])).max() <= err["tau_id"] * (1 + 1e-6) + 1e-12
    assert summary["table"]["bytes"] == (out / "plan.bin").stat().st_size <= 64 * 1024
    assert summary["stage_ms"]["total"] > 0
    for png in ("regions.png", "fig3-forces.png", "joints.png"):
        assert (out / "report" / png).stat().st_size > 10_000


def test_inspect_reports_the_header_and_checks(planned, cli, repo_root):
    out, _, _ = planned
    r = subprocess.run([str(cli), "inspect", str(out / "plan.bin"), "--robot", str(repo_root / "data/robot/humanoid.urdf")],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "EXPL" in r.stdout or "magic" in r.stdout.lower()
    csv = subprocess.run([str(cli), "inspect", str(out / "plan.bin"), "--csv"], capture_output=True, text=True)
    assert csv.returncode == 0
    lines = csv.stdout.strip().splitlines()
    assert len(lines) == read_plan(out / "plan.bin").sample_count + 1


def test_corrupt_table_is_refused_by_inspect(planned, cli, tmp_path):
    out, _, _ = planned
    data = bytearray((out / "plan.bin").read_bytes())
    data[len(data) // 2] ^= 0x10
    bad = tmp_path / "bad.bin"
    bad.write_bytes(bytes(data))
    r = subprocess.run([str(cli), "inspect", str(bad)], capture_output=True, text=True)
    assert r.returncode == 2
    assert "crc" in (r.stdout + r.stderr).lower()


def run_plan(cli, demo, target, tmp_path):
    d, t = tmp_path / "demo.json", tmp_path / "target.json"
    d.write_text(json.dumps(demo))
    t.write_text(json.dumps(target))
    out = tmp_path / "plan.bin"
    r = subprocess.run([str(cli), "plan", str(d), str(t), "-o", str(out)], capture_output=True, text=True, timeout=60)
    return r, out


def test_infeasible_target_fails_at_planning_with_the_reason(planned, cli, tmp_path):
    _, demo, target = planned
    w = 0.6
    h = w * math.tan(math.radians(30))  # pivot-to-COM angle 30 deg
    target = dict(target, object=dict(target["object"], vertices=[[0, 0], [w, 0], [w, h], [0, h]]))
    target["object"].pop("com", None)
    r, out = run_plan(cli, demo, target, tmp_path)
    assert r.returncode == 2
    errors = [l for l in r.stderr.splitlines() if l.startswith("exemplar-plan:")]
    assert len(errors) == 1 and "ground role" in errors[0], r.stderr
    assert not out.exists()


@pytest.mark.parametrize("mutate, field", [
    (lambda d, t: d.update(version=7), "version"),
    (lambda d, t: d["trajectory"]["theta"].__setitem__(3, "x"), "trajectory.theta[3]"),
    (lambda d, t: d["contacts"][0].update(hand="middle"), "contacts[0].hand"),
    (lambda d, t: d["contacts"][1].update(active=[2.0, 1.0]), "contacts[1].active"),
    (lambda d, t: d["object"].update(mass=-1), "object.mass"),
    (lambda d, t: t["object"].update(vertices=[[0, 0], [0, 1], [1, 1], [1, 0]]), "object.vertices"),
    (lambda d, t: t.update(mu_hand=-0.2), "mu_hand"),
], ids=["version", "theta", "hand", "active", "mass", "clockwise-target", "mu"])
def test_bad_input_exits_2_naming_the_field(planned, cli, tmp_path, mutate, field):
    _, demo, target = planned
    demo, target = json.loads(json.dumps(demo)), json.loads(json.dumps(target))
    mutate(demo, target)
    r, out = run_plan(cli, demo, target, tmp_path)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and field in lines[0], lines
    assert not out.exists()


def test_unslowed_plan_reports_time_scale_one(planned):
    out, demo, _ = planned
    summary = json.loads((out / "report" / "summary.json").read_text())
    assert summary["time_scale"] == 1.0
    assert summary["postroll_s"] == pytest.approx(0.5)
    assert summary["duration"] == pytest.approx(demo["trajectory"]["t"][-1] - demo["trajectory"]["t"][0] + summary["postroll_s"])


def test_too_fast_for_a_joint_is_slowed_and_says_why(repo_root, cli, tmp_path):
    # A 0.354 x 0.604 m, 6.3 kg box from the random campaign: at the demonstration's
    # pace l_shoulder_yaw needs 5.43 rad/s (limit 5); refused before issue 12.
    target = tmp_path / "tall.json"
    target.write_text(json.dumps({"format": "exemplar-target", "version": 1, "mu_hand": 0.53, "object": {
        "vertices": [[0, 0], [0.3542, 0], [0.3542, 0.6037], [0, 0.6037]], "mass": 6.3, "depth": 0.3}}))
    demo = repo_root / "data" / "demonstration.json"
    r = subprocess.run([str(cli), "plan", str(demo), str(target), "-o", str(tmp_path / "plan.bin"),
                        "--report", str(tmp_path / "report"), "--no-plots"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    summary = json.loads((tmp_path / "report" / "summary.json").read_text())
    assert 1.05 < summary["time_scale"] < 1.2
    assert "l_shoulder_yaw needs 5.4" in summary["time_scale_reason"]
    assert f"time scale {summary['time_scale']:.3f}" in r.stderr
    plan = read_plan((tmp_path / "plan.bin").read_bytes())
    assert (plan.sample_count - 1) * plan.period_us * 1e-6 == pytest.approx(summary["duration"], abs=0.011)
    assert all(j["peak_velocity"] <= j["velocity"] for j in summary["joints"])
    r = subprocess.run([str(cli), "plan", str(demo), str(target), "-o", str(tmp_path / "strict.bin"),
                        "--max-time-scale", "1"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2
    assert "no plan: joint velocity: l_shoulder_yaw needs 5.4" in r.stderr and "(limit 5)" in r.stderr


def test_unshifted_plan_reports_contact_shift_zero(planned):
    out, _, _ = planned
    summary = json.loads((out / "report" / "summary.json").read_text())
    assert summary["contact_shift_m"] == 0.0
    assert "where the demonstration put them" in summary["contact_shift_reason"]


def test_a_box_too_near_for_the_arms_is_planned_with_the_hands_shifted_and_says_why(repo_root, cli, tmp_path):
    # box-30x52 placed 8 cm nearer the robot than the scene expects (vision would say so):
    # with the hands where the demonstration put them the waist needs more torque than
    # its limit; 2 cm along the pivot axis, across the face, it plans (--max-contact-shift-m).
    scene = json.loads((repo_root / "data" / "scene.json").read_text())
    scene["pivot"] = [p + 0.08 * a for p, a in zip(scene["pivot"], scene["axis"])]
    (tmp_path / "scene.json").write_text(json.dumps(scene))
    demo, target = repo_root / "data" / "demonstration.json", repo_root / "data" / "targets" / "box-example.json"
    base = [str(cli), "plan", str(demo), str(target), "--scene", str(tmp_path / "scene.json"), "--no-plots"]
    r = subprocess.run(base + ["-o", str(tmp_path / "plan.bin"), "--report", str(tmp_path / "report")],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    summary = json.loads((tmp_path / "report" / "summary.json").read_text())
    assert 0 < abs(summary["contact_shift_m"]) <= 0.02 + 1e-12
    assert summary["contact_shift_reason"].startswith("joint torque: waist_roll needs")
    assert f"contacts shifted {summary['contact_shift_m'] * 100:.1f} cm along the pivot axis because joint torque" in r.stderr
    r = subprocess.run(base + ["-o", str(tmp_path / "fixed.bin"), "--max-contact-shift-m", "0"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "no plan: joint torque: waist_roll needs" in r.stderr and "shifted" not in r.stderr
    assert not (tmp_path / "fixed.bin").exists()
    r = subprocess.run(base + ["-o", str(tmp_path / "short.bin"), "--max-contact-shift-m", "0.005",
                               "--contact-shift-step-m", "0.005"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "with the hands shifted up to 0.5 cm across the face" in r.stderr, r.stderr
