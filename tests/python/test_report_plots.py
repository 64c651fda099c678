"""The report plots (exemplar.plots.forces, exemplar.plots.joints) on synthetic input.

FORCES.json is built here the way the planner builds it (Sec 3.4): the target's
orientation from the demonstration by Eq 13, then at each sample the hand
forces of least total normal force (friction pyramids, mu_hand 0.5, mu_ground
6) that hold the object in quasistatic equilibrium, the ground taking the
rest. JOINTS.json is a smooth 17-joint trajectory with limits. Each module must
write a PNG of its documented pixel size; malformed input must give a nonzero
exit status and exactly one line on stderr.
"""
import json
import math
import struct
import subprocess
import sys

import numpy as np
import pytest
from scipy.optimize import linprog

from exemplar.plots import forces as plot_forces, joints as plot_joints

G = 9.81


# ----------------------------------------------------------------------------- synthetic FORCES.json

def rot(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s], [s, c]])


def cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


def box(w, h):
    return [[0.0, 0.0], [w, 0.0], [w, h], [0.0, h]]


def edge_point(vertices, edge, u):
    a, b = np.array(vertices[edge]), np.array(vertices[(edge + 1) % len(vertices)])
    e = b - a
    n = np.array([-e[1], e[0]]) / np.linalg.norm(e)  # inward normal of a CCW polygon
    return a + u * e, n


def min_jerk_theta(t, T, a=0.2143):
    x = np.clip(t / T, 0, 1)
    w = (1 - a) * x + a * x * x
    return (math.pi / 2) * w ** 3 * (10 - 15 * w + 6 * w * w)


def retime(theta_ex, t, alpha_ex, alpha_tg, tumble_ex=math.pi / 2, tumble_tg=math.pi / 2):
    """Eq 13: theta' = [psi + t/T (phi - psi)] (theta - pi/2) + pi/2 on pivot-to-COM angles."""
    T = t[-1]
    psi = (alpha_tg - math.pi / 2) / (alpha_ex - math.pi / 2)
    phi = (alpha_tg + tumble_tg - math.pi / 2) / (alpha_ex + tumble_ex - math.pi / 2)
    com_angle = alpha_ex + theta_ex
    return (psi + t / T * (phi - psi)) * (com_angle - math.pi / 2) + math.pi / 2 - alpha_tg


def quasistatic(vertices, mass, theta, contacts, active, mu_hand=0.5, mu_ground=6.0):
    """Hand forces of least total normal force holding the object at theta (world frame)."""
    com = np.mean(np.array(vertices), axis=0)
    R = rot(theta)
    cols, torques, hand = [], [], []
    for i, (p, n) in enumerate(contacts):
        if not active[i]:
            continue
        t = np.array([-n[1], n[0]])
        for sgn in (1, -1):
            f = R @ (n + sgn * mu_hand * t)
            cols.append(f)
            torques.append(cross(R @ p, f))
            hand.append(i)
    for sgn in (1, -1):
        f = np.array([sgn * mu_ground, 1.0])
        cols.append(f)
        torques.append(0.0)
        hand.append(-1)
    A = np.vstack([np.array(cols).T, torques])
    w = R @ com
    b = np.array([0.0, mass * G, -cross(w, np.array([0.0, -mass * G]))])
    c = np.array([1.0 if h >= 0 else 1e-6 for h in hand])
    res = linprog(c, A_eq=A, b_eq=b, bounds=[(0, None)] * len(c), method="highs")
    assert res.status == 0, "synthetic plan infeasible"
    forces = [np.zeros(2) for _ in contacts]
    normals = [0.0 for _ in contacts]
    ground = np.zeros(2)
    for x, f, h in zip(res.x, cols, hand):
        if h >= 0:
            forces[h] = forces[h] + x * f
            normals[h] += x
        else:
            ground = ground + x * f
    return forces, normals, ground


def motion(label, vertices, mass, t, theta, contact_specs, t_critical):
    contacts = [edge_point(vertices, e, u) for _, e, u, _ in contact_specs]
    n = len(t)
    rows = {name: {"name": name, "point": list(map(float, contacts[i][0])), "active": [], "force": [],
                   "normal_force": [], "tangential_force": []} for i, (name, _, _, _) in enumerate(contact_specs)}
    ground, torque, ratio = [], [], []
    for k in range(n):
        act = [lo <= t[k] <= hi for _, _, _, (lo, hi) in contact_specs]
        forces, normals, g = quasistatic(vertices, mass, theta[k], contacts, act)
        tau = 0.0
        for i, (name, _, _, _) in enumerate(contact_specs):
            R = rot(theta[k])
            nw = R @ contacts[i][1]
            f = forces[i]
            rows[name]["active"].append(bool(act[i]))
            rows[name]["force"].append([float(f[0]), float(f[1])])
            rows[name]["normal_force"].append(float(f @ nw))
            rows[name]["tangential_force"].append(float(cross(nw, f)))
            tau += cross(R @ contacts[i][0], f)
        ground.append([float(g[0]), float(g[1])])
        torque.append(float(tau))
        total = sum(normals)
        ratio.append(float(total / abs(tau)) if abs(tau) > 1e-6 else None)
    com = np.mean(np.array(vertices), axis=0)
    return {"label": label, "vertices": vertices, "com": list(map(float, com)), "pivot": [0.0, 0.0],
            "mass": mass, "t": list(map(float, t)), "theta": list(map(float, theta)), "t_critical": t_critical,
            "contacts": list(rows.values()), "ground_force": ground, "hand_torque": torque, "ratio": ratio}


def synthetic_forces(T=3.0, rate=30.0, target=(0.30, 0.52, 5.4)):
    t = np.arange(int(round(T * rate)) + 1) / rate
    th_ex = min_jerk_theta(t, T)
    w, h = 0.32, 0.44
    wt, ht, mt = target
    alpha_ex, alpha_tg = math.atan2(h, w), math.atan2(ht, wt)
    th_tg = retime(th_ex, t, alpha_ex, alpha_tg)
    specs = [("push", 1, 0.8, (0.0, 0.7 * T)), ("press", 2, 0.25, (0.15 * T, T))]
    return {"gravity": G,
            "example": motion("demonstration 0.32 x 0.44 m", box(w, h), 4.5, t, th_ex, specs, 0.5 * T),
            "target": motion(f"target {wt:.2f} x {ht:.2f} m", box(wt, ht), mt, t, th_tg, specs, 0.5 * T)}


# ----------------------------------------------------------------------------- synthetic JOINTS.json

JOINT_NAMES = (["waist_yaw", "waist_pitch", "waist_roll"]
               + [f"r_{j}" for j in ("shoulder_pitch", "shoulder_roll", "shoulder_yaw", "elbow", "wrist_yaw",
                                     "wrist_pitch", "wrist_roll")]
               + [f"l_{j}" for j in ("shoulder_pitch", "shoulder_roll", "shoulder_yaw", "elbow", "wrist_yaw",
                                     "wrist_pitch", "wrist_roll")])


def synthetic_joints(T=3.0, rate=100.0, violate=True):
    t = np.arange(int(round(T * rate)) + 1) / rate
    n = len(JOINT_NAMES)
    rng = np.random.default_rng(7)
    lower = -np.deg2rad(rng.uniform(40, 120, n))
    upper = np.deg2rad(rng.uniform(40, 120, n))
    x = t / T
    blend = x ** 3 * (10 - 15 * x + 6 * x * x)
    q = np.zeros((len(t), n))
    for j in range(n):
        a = rng.uniform(0.2, 0.8)
        q[:, j] = lower[j] + (upper[j] - lower[j]) * (0.5 + (a - 0.5) * np.cos(math.pi * blend)
                                                      + 0.1 * np.sin(2 * math.pi * x * (j % 3 + 1)))
    if violate:  # the right elbow runs 5 degrees past its upper limit for a moment
        q[:, 6] = upper[6] - 0.25 + (0.25 + np.deg2rad(5)) * np.exp(-((t - 1.8) / 0.3) ** 2)
    qd = np.gradient(q, t, axis=0)
    velocity = np.full(n, 3.0)
    effort = np.concatenate([[150.0] * 3, [80, 80, 60, 60, 20, 20, 20] * 2])
    tau_id = 0.4 * effort * np.sin(2 * math.pi * x[:, None] + np.arange(n)[None, :])
    tau_contact = 0.25 * effort * np.clip(np.sin(math.pi * x[:, None] * 1.3), 0, None)
    return {"t": t.tolist(), "names": JOINT_NAMES, "q": q.tolist(), "qd": qd.tolist(),
            "tau": (tau_id + tau_contact).tolist(), "tau_id": tau_id.tolist(), "tau_contact": tau_contact.tolist(),
            "lower": lower.tolist(), "upper": upper.tolist(), "velocity": velocity.tolist(),
            "effort": effort.tolist()}


# ----------------------------------------------------------------------------- helpers

def png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    assert head[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
    return struct.unpack(">II", head[16:24])


def run_module(module, *args):
    return subprocess.run([sys.executable, "-m", module, *map(str, args)], capture_output=True, text=True,
                          timeout=300)


def write_json(path, doc):
    path.write_text(json.dumps(doc))
    return path


# ----------------------------------------------------------------------------- plot_forces

@pytest.fixture(scope="module")
def forces_doc():
    return synthetic_forces()


def test_synthetic_forces_are_consistent(forces_doc):
    """The fixture itself: equilibrium holds and the hands' torque changes sign at the critical time."""
    for key in ("example", "target"):
        m = forces_doc[key]
        n = len(m["t"])
        assert all(len(m[k]) == n for k in ("theta", "ground_force", "hand_torque", "ratio"))
        for c in m["contacts"]:
            assert all(len(c[k]) == n for k in ("active", "force", "normal_force", "tangential_force"))
        for k in range(n):
            total = np.array(m["ground_force"][k]) + sum(np.array(c["force"][k]) for c in m["contacts"])
            assert total == pytest.approx([0.0, m["mass"] * G], abs=1e-6)
        tau = np.array(m["hand_torque"])
        t = np.array(m["t"])
        assert np.all(tau[t < m["t_critical"] - 0.1] > 0) and np.all(tau[t > m["t_critical"] + 0.1] < 0)


def test_plot_forces_writes_a_png_of_the_documented_size(tmp_path, forces_doc):
    src = write_json(tmp_path / "forces.json", forces_doc)
    out = tmp_path / "forces.png"
    r = run_module("exemplar.plots.forces", src, out)
    assert r.returncode == 0, r.stderr
    assert r.stderr == ""
    assert png_size(out) == plot_forces.PIXELS


def test_plot_forces_other_shapes(tmp_path):
    """A wide target, a slow (6 s) motion with fewer/longer snapshot steps, and an example-only file."""
    docs = {"wide": synthetic_forces(target=(0.45, 0.40, 6.0)),
            "slow": synthetic_forces(T=6.0, rate=10.0)}
    only = synthetic_forces(rate=10.0)
    del only["target"]
    for c in only["example"]["contacts"]:  # optional per-contact components and derived fields
        del c["normal_force"], c["tangential_force"]
    del only["example"]["hand_torque"], only["example"]["t_critical"], only["gravity"]
    docs["example-only"] = only
    for name, doc in docs.items():
        out = tmp_path / f"{name}.png"
        r = run_module("exemplar.plots.forces", write_json(tmp_path / f"{name}.json", doc), out)
        assert r.returncode == 0, f"{name}: {r.stderr}"
        assert png_size(out) == plot_forces.PIXELS


def test_plot_forces_in_process(tmp_path, forces_doc):
    F = plot_forces.Forces(forces_doc)
    assert [r.where for r in F.rows] == ["example", "target"]
    assert F.rows[0].find_critical() == pytest.approx(1.5, abs=1 / 30)
    times, step = plot_forces.snapshot_times(F.rows)
    assert step == pytest.approx(1 / 3)
    assert [tm for tm, crit in times if crit] == [1.5]
    assert len(times) == 11  # 0, 1/3, ..., 3 and the critical instant
    assert plot_forces.main([str(write_json(tmp_path / "f.json", forces_doc)), str(tmp_path / "f.png")]) == 0


def forces_mutations():
    def drop(path):
        def f(d):
            for k in path[:-1]:
                d = d[k]
            del d[path[-1]]
        return f

    def setv(path, value):
        def f(d):
            for k in path[:-1]:
                d = d[k]
            d[path[-1]] = value
        return f

    return [
        ("missing-example", drop(["example"]), "example"),
        ("missing-vertices", drop(["target", "vertices"]), "target.vertices"),
        ("missing-theta", drop(["example", "theta"]), "example.theta"),
        ("short-theta", lambda d: d["example"]["theta"].pop(), "example.theta"),
        ("short-force", lambda d: d["target"]["contacts"][0]["force"].pop(), "target.contacts[0].force"),
        ("bad-active", setv(["example", "contacts", 1, "active", 3], "yes"), "example.contacts[1].active[3]"),
        ("bad-point", setv(["example", "contacts", 0, "point"], [0.3]), "example.contacts[0].point"),
        ("string-mass", setv(["target", "mass"], "5.4"), "target.mass"),
        ("zero-mass", setv(["target", "mass"], 0), "target.mass"),
        ("decreasing-t", lambda d: d["example"]["t"].reverse(), "example.t"),
        ("contacts-not-list", setv(["example", "contacts"], {}), "example.contacts"),
        ("top-level-list", None, "top level"),
    ]


@pytest.mark.parametrize("case", forces_mutations(), ids=lambda c: c[0])
def test_plot_forces_rejects_malformed_input(tmp_path, forces_doc, case):
    _, mutate, field = case
    doc = json.loads(json.dumps(forces_doc))
    if mutate is None:
        doc = [doc]
    else:
        mutate(doc)
    out = tmp_path / "out.png"
    r = run_module("exemplar.plots.forces", write_json(tmp_path / "bad.json", doc), out)
    assert r.returncode != 0
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert lines[0].startswith("plot_forces: error: ") and field in lines[0]
    assert not out.exists()


@pytest.mark.parametrize("module", ["exemplar.plots.forces", "exemplar.plots.joints"])
@pytest.mark.parametrize("content", ["{not json", None], ids=["not-json", "missing-file"])
def test_unreadable_input(tmp_path, module, content):
    src = tmp_path / "in.json"
    if content is not None:
        src.write_text(content)
    out = tmp_path / "out.png"
    r = run_module(module, src, out)
    assert r.returncode != 0
    assert len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert "error" in r.stderr and not out.exists()


# ----------------------------------------------------------------------------- plot_joints

@pytest.fixture(scope="module")
def joints_doc():
    return synthetic_joints()


def test_plot_joints_writes_both_pngs(tmp_path, joints_doc):
    out = tmp_path / "joints.png"
    r = run_module("exemplar.plots.joints", write_json(tmp_path / "joints.json", joints_doc), out)
    assert r.returncode == 0, r.stderr
    assert r.stderr == ""
    size = plot_joints.pixels(17, JOINT_NAMES)
    assert png_size(out) == size
    assert png_size(tmp_path / "joints-torque.png") == size
    assert [label for label, _ in plot_joints.grid(JOINT_NAMES)] == ["waist", "right arm", "left arm"]


def test_plot_joints_without_torques_or_velocities(tmp_path, joints_doc):
    doc = {k: v for k, v in joints_doc.items() if k not in ("qd", "tau", "tau_id", "tau_contact", "effort")}
    doc["velocity"] = [None] * len(doc["names"])
    doc["lower"][0] = "-inf"
    out = tmp_path / "q.png"
    r = run_module("exemplar.plots.joints", write_json(tmp_path / "q.json", doc), out)
    assert r.returncode == 0, r.stderr
    assert png_size(out) == plot_joints.pixels(17, JOINT_NAMES)
    assert not (tmp_path / "q-torque.png").exists()


def test_plot_joints_generic_names(tmp_path):
    """Names that are not waist/arm joints: seven to a row; tau from tau_id + tau_contact."""
    t = np.linspace(0, 2, 41)
    n = 10
    q = np.sin(t[:, None] + np.arange(n)[None, :])
    doc = {"t": t.tolist(), "names": [f"joint{j}" for j in range(n)], "q": q.tolist(),
           "lower": [-1.2] * n, "upper": [1.2] * n, "tau_id": (5 * q).tolist(), "tau_contact": (2 * q).tolist(),
           "effort": [6.0] * n}
    out = tmp_path / "g.png"
    r = run_module("exemplar.plots.joints", write_json(tmp_path / "g.json", doc), out)
    assert r.returncode == 0, r.stderr
    assert len(plot_joints.grid(doc["names"])) == 2
    assert png_size(out) == plot_joints.pixels(n, doc["names"])
    assert png_size(tmp_path / "g-torque.png") == plot_joints.pixels(n, doc["names"])


def joints_mutations():
    def setv(key, value):
        def f(d):
            d[key] = value
        return f

    return [
        ("missing-q", lambda d: d.pop("q"), "q"),
        ("missing-names", lambda d: d.pop("names"), "names"),
        ("short-q", lambda d: d["q"].pop(), "q"),
        ("ragged-q", lambda d: d["q"][5].pop(), "q[5]"),
        ("string-in-q", lambda d: d["q"][2].__setitem__(3, "x"), "q[2][3]"),
        ("short-lower", lambda d: d["lower"].pop(), "lower"),
        ("lower-above-upper", lambda d: d["lower"].__setitem__(4, 10.0), "lower[4]"),
        ("short-tau", lambda d: d["tau"].pop(), "tau"),
        ("t-not-increasing", lambda d: d["t"].__setitem__(3, d["t"][1]), "t"),
        ("names-not-strings", setv("names", list(range(17))), "names"),
    ]


@pytest.mark.parametrize("case", joints_mutations(), ids=lambda c: c[0])
def test_plot_joints_rejects_malformed_input(tmp_path, joints_doc, case):
    _, mutate, field = case
    doc = json.loads(json.dumps(joints_doc))
    mutate(doc)
    out = tmp_path / "out.png"
    r = run_module("exemplar.plots.joints", write_json(tmp_path / "bad.json", doc), out)
    assert r.returncode != 0
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert lines[0].startswith("plot_joints: error: ") and field in lines[0]
    assert not out.exists() and not (tmp_path / "out-torque.png").exists()
