"""The canonical demonstration (data/demonstration.json) and the example targets (data/targets/).

They must be exactly what tools/make_demonstration.py writes, and be what
docs/demonstration-format.md promises: 120 Hz, about 3 s, a 90 degree tumble
with a smooth, monotone theta(t) at rest at both ends, the critical point in
the middle of the motion, contacts on the box's faces, and valid targets
(convex, counter-clockwise, horizontal bottom face, centre of mass inside).
"""
import json
import math
import subprocess
import sys

import numpy as np
import pytest
from scipy.optimize import linprog

EXPECTED_TARGETS = {  # name: (width, height) for boxes or None, mass
    "box-30x52": ((0.30, 0.52), 5.4),
    "box-tall": ((0.30, 0.50), 5.0),
    "box-wide": ((0.40, 0.40), 6.0),
    "box-flat-infeasible": ((0.60, 0.3464), 5.0),
    "prism-pentagon": (None, 5.0),
    "box-heavy": ((0.32, 0.44), 9.0),
    "box-example": ((0.32, 0.44), 4.5),
    "box-slippery-hands": ((0.32, 0.44), 4.5),
}


@pytest.fixture(scope="module")
def script(repo_root):
    return repo_root / "tools" / "make_demonstration.py"


@pytest.fixture(scope="module")
def demo_path(repo_root):
    return repo_root / "data" / "demonstration.json"


@pytest.fixture(scope="module")
def demo(demo_path):
    assert demo_path.is_file(), f"{demo_path} is missing: run tools/make_demonstration.py"
    return json.loads(demo_path.read_text(encoding="utf-8"))


def run_script(script, *args):
    return subprocess.run([sys.executable, str(script), *map(str, args)], capture_output=True, text=True,
                          timeout=120)


# ----------------------------------------------------------------------------- geometry helpers

def cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


def area2(v):
    return sum(cross(v[i], v[(i + 1) % len(v)]) for i in range(len(v)))


def centroid(v):
    v = np.asarray(v, float)
    nxt = np.roll(v, -1, axis=0)
    c = v[:, 0] * nxt[:, 1] - nxt[:, 0] * v[:, 1]
    return np.array([((v[:, 0] + nxt[:, 0]) * c).sum(), ((v[:, 1] + nxt[:, 1]) * c).sum()]) / (3 * c.sum())


def check_polygon(v, where):
    v = np.asarray(v, float)
    n = len(v)
    assert n >= 3, where
    assert area2(v) > 0, f"{where}: not counter-clockwise"
    for i in range(n):
        e0, e1 = v[i] - v[i - 1], v[(i + 1) % n] - v[i]
        assert cross(e0, e1) > 1e-9, f"{where}: not strictly convex at vertex {i}"
    ymin = v[:, 1].min()
    bottom = [i for i in range(n) if abs(v[i, 1] - ymin) < 1e-12 and abs(v[(i + 1) % n, 1] - ymin) < 1e-12]
    assert len(bottom) == 1, f"{where}: no horizontal bottom face"
    return v


def pivot_of(v):
    v = np.asarray(v, float)
    return v[np.lexsort((v[:, 0], v[:, 1]))[0]]


def tumble_angle(v):
    v = np.asarray(v, float)
    k = int(np.lexsort((v[:, 0], v[:, 1]))[0])
    e_in, e_out = v[k] - v[k - 1], v[(k + 1) % len(v)] - v[k]
    return math.atan2(cross(e_in, e_out), float(e_in @ e_out))


def strictly_inside(v, p):
    v = np.asarray(v, float)
    return all(cross(v[(i + 1) % len(v)] - v[i], p - v[i]) > 1e-9 for i in range(len(v)))


def contact_point(obj, c):
    v = np.asarray(obj["vertices"], float)
    if "point" in c:
        return np.asarray(c["point"], float)
    return v[c["edge"]] + c["u"] * (v[(c["edge"] + 1) % len(v)] - v[c["edge"]])


def critical_time(demo):
    v = np.asarray(demo["object"]["vertices"], float)
    r = np.asarray(demo["object"]["com"], float) - pivot_of(v)
    t = np.asarray(demo["trajectory"]["t"])
    th = np.asarray(demo["trajectory"]["theta"])
    x = np.cos(th) * r[0] - np.sin(th) * r[1]  # world x of the centre of mass
    k = int(np.flatnonzero(x <= 0)[0])
    return t[k - 1] + (t[k] - t[k - 1]) * x[k - 1] / (x[k - 1] - x[k])


# ----------------------------------------------------------------------------- the script

def test_script_has_help(script):
    r = run_script(script, "--help")
    assert r.returncode == 0
    assert "--critical-fraction" in r.stdout and "--out" in r.stdout


def test_committed_files_are_what_the_script_writes(script, repo_root, tmp_path):
    out = tmp_path / "demonstration.json"
    r = run_script(script, "--out", out)
    assert r.returncode == 0, r.stderr
    assert out.read_bytes() == (repo_root / "data" / "demonstration.json").read_bytes(), \
        "data/demonstration.json is stale: rerun tools/make_demonstration.py"
    for name in EXPECTED_TARGETS:
        mine = tmp_path / "targets" / f"{name}.json"
        assert mine.read_bytes() == (repo_root / "data" / "targets" / f"{name}.json").read_bytes(), \
            f"data/targets/{name}.json is stale: rerun tools/make_demonstration.py"
    shipped = sorted(p.stem for p in (repo_root / "data" / "targets").glob("*.json"))
    assert shipped == sorted(EXPECTED_TARGETS)
    lib = repo_root / "data" / "strategies"
    for name in sorted(p.name for p in lib.glob("*.json")):
        assert (tmp_path / "strategies" / name).read_bytes() == (lib / name).read_bytes(), \
            f"data/strategies/{name} is stale: rerun tools/make_demonstration.py"
    assert sorted(p.name for p in (tmp_path / "strategies").glob("*.json")) == \
        sorted(p.name for p in lib.glob("*.json"))


def test_script_is_deterministic(script, tmp_path):
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    for p in (a, b):
        assert run_script(script, "--out", p, "--no-targets", "--no-library").returncode == 0
    assert a.read_bytes() == b.read_bytes()
    assert not (tmp_path / "targets").exists()


def test_critical_fraction_option_moves_the_critical_point(script, tmp_path):
    out = tmp_path / "d.json"
    r = run_script(script, "--out", out, "--no-targets", "--critical-fraction", "0.45")
    assert r.returncode == 0, r.stderr
    d = json.loads(out.read_text())
    assert critical_time(d) == pytest.approx(0.45 * 3.0, abs=1.0 / 120)


@pytest.mark.parametrize("args", [["--critical-fraction", "1.5"], ["--critical-fraction", "0.05"],
                                  ["--duration-s", "-1"], ["--duration-s", "3.001"]])
def test_script_rejects_bad_options(script, tmp_path, args):
    r = run_script(script, "--out", tmp_path / "d.json", "--no-targets", *args)
    assert r.returncode != 0
    assert len(r.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "d.json").exists()


# ----------------------------------------------------------------------------- the demonstration

def test_header_and_key_order(demo):
    assert list(demo) == ["format", "version", "description", "object", "capture_rate", "trajectory",
                          "contacts", "mu_hand", "mu_ground"]
    assert demo["format"] == "exemplar-demonstration" and demo["version"] == 1
    assert "make_demonstration.py" in demo["description"] and "marker" in demo["description"]
    assert "joints" not in demo
    assert demo["mu_hand"] == 0.5 and demo["mu_ground"] == 6.0


def test_object_is_the_papers_box(demo):
    o = demo["object"]
    assert o["vertices"] == [[0, 0], [0.32, 0], [0.32, 0.44], [0, 0.44]]
    assert o["com"] == pytest.approx([0.16, 0.22])
    assert o["mass"] == 4.5 and o["depth"] == 0.30
    v = check_polygon(o["vertices"], "object")
    assert strictly_inside(v, np.array(o["com"]))
    assert tumble_angle(v) == pytest.approx(math.pi / 2)


def test_sampled_at_120_hz_for_about_3_s(demo):
    assert demo["capture_rate"] == 120.0
    t = np.asarray(demo["trajectory"]["t"])
    assert t[0] == 0.0
    assert np.allclose(np.diff(t), 1 / 120, atol=1e-9)
    assert 2.5 <= t[-1] <= 3.5 and t[-1] == pytest.approx(3.0)
    assert len(demo["trajectory"]["theta"]) == len(t) == 361


def test_theta_is_a_smooth_monotone_90_degree_tumble(demo):
    t = np.asarray(demo["trajectory"]["t"])
    th = np.asarray(demo["trajectory"]["theta"])
    assert th[0] == 0.0
    assert th[-1] == pytest.approx(math.pi / 2, abs=1e-9)
    assert np.all(np.diff(th) >= 0), "theta must be non-decreasing"
    h = t[1] - t[0]
    v = np.gradient(th, h)
    acc = np.diff(th, 2) / h ** 2
    # at rest at both ends: one-sided velocities a tiny fraction of the peak (and accelerations too: C2)
    assert (th[1] - th[0]) / h < 1e-3 * v.max()
    assert (th[-1] - th[-2]) / h < 1e-3 * v.max()
    # acc[k] is the acceleration at sample k + 1: extrapolated linearly to the end samples it must vanish
    amax = np.abs(acc).max()
    assert abs(2 * acc[0] - acc[1]) < 1e-3 * amax and abs(2 * acc[-1] - acc[-2]) < 1e-3 * amax
    # smooth: jerk within twice a plain minimum-jerk profile's peak (60 Theta / T^3), and continuous
    jerk = np.diff(th, 3) / h ** 3
    assert np.abs(jerk).max() < 2 * 60 * th[-1] / t[-1] ** 3
    assert np.abs(np.diff(jerk)).max() < 0.05 * np.abs(jerk).max()
    assert 0.5 < v.max() < 2.0  # rad/s: a human-paced tumble


def test_critical_point_in_the_middle(demo):
    T = demo["trajectory"]["t"][-1]
    tc = critical_time(demo)
    assert 0.4 * T <= tc <= 0.6 * T
    assert tc == pytest.approx(0.5 * T, abs=1.0 / 120)  # the script puts it at T/2
    th_c = math.pi / 2 - math.atan2(0.44, 0.32)
    assert float(np.interp(tc, demo["trajectory"]["t"], demo["trajectory"]["theta"])) == pytest.approx(th_c, abs=1e-4)


def test_contacts_on_the_box_faces(demo):
    o = demo["object"]
    v = np.asarray(o["vertices"], float)
    cs = demo["contacts"]
    assert [c["name"] for c in cs] == ["push", "press"]
    assert len({c["name"] for c in cs}) == len(cs)
    T = demo["trajectory"]["t"][-1]
    for c in cs:
        assert c["hand"] in ("right", "left")
        assert ("point" in c) != ("edge" in c and "u" in c)
        if "edge" in c:
            assert isinstance(c["edge"], int) and 0 <= c["edge"] < len(v)
            assert 0.0 < c["u"] < 1.0
        p = contact_point(o, c)
        dist = min(abs(cross(v[(i + 1) % len(v)] - v[i], p - v[i])) / np.linalg.norm(v[(i + 1) % len(v)] - v[i])
                   for i in range(len(v)))
        assert dist < 1e-9, f"{c['name']} is not on a face"
        assert np.all(p >= v.min(0) - 1e-12) and np.all(p <= v.max(0) + 1e-12)
        assert abs(c["lateral"]) <= o["depth"] / 2
        t0, t1 = c["active"]
        assert 0.0 <= t0 < t1 <= T
    push, press = cs
    assert push["hand"] == "right" and press["hand"] == "left"
    assert contact_point(o, push) == pytest.approx([0.32, 0.8 * 0.44])
    assert contact_point(o, press) == pytest.approx([0.24, 0.44])
    tc = critical_time(demo)
    assert push["active"][0] == 0.0 and push["active"][1] > tc  # pushes until after the critical point
    assert press["active"][0] < tc and press["active"][1] == T   # presses from before it to the end


def test_demonstration_is_quasistatically_feasible(demo):
    """At every sample, the active hands (pyramids, mu_hand) and the ground (mu_ground) can hold the box."""
    o = demo["object"]
    v = np.asarray(o["vertices"], float)
    com = np.asarray(o["com"], float)
    mg = o["mass"] * 9.81
    mu_h, mu_g = demo["mu_hand"], demo["mu_ground"]
    contacts = []
    for c in demo["contacts"]:
        a, b = v[c["edge"]], v[(c["edge"] + 1) % len(v)]
        e = (b - a) / np.linalg.norm(b - a)
        contacts.append((contact_point(o, c), np.array([-e[1], e[0]]), c["active"]))
    for t, th in list(zip(demo["trajectory"]["t"], demo["trajectory"]["theta"]))[::6]:
        R = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
        cols = []
        for p, n, (t0, t1) in contacts:
            if t0 <= t <= t1:
                tan = np.array([-n[1], n[0]])
                for s in (1, -1):
                    f = R @ (n + s * mu_h * tan)
                    cols.append([f[0], f[1], cross(R @ p, f)])
        for s in (1, -1):
            cols.append([s * mu_g, 1.0, 0.0])
        A = np.array(cols).T
        w = R @ com
        b = [0.0, mg, -cross(w, [0.0, -mg])]
        res = linprog(np.ones(A.shape[1]), A_eq=A, b_eq=b, bounds=[(0, None)] * A.shape[1], method="highs")
        assert res.status == 0, f"no quasistatic contact forces at t = {t:.3f} s"


# ----------------------------------------------------------------------------- the targets

@pytest.mark.parametrize("name", sorted(EXPECTED_TARGETS))
def test_target_is_valid(repo_root, name):
    d = json.loads((repo_root / "data" / "targets" / f"{name}.json").read_text(encoding="utf-8"))
    assert d["format"] == "exemplar-target" and d["version"] == 1
    assert set(d) <= {"format", "version", "description", "object", "mu_hand", "mu_ground"}
    o = d["object"]
    assert set(o) <= {"vertices", "com", "mass", "depth"}
    v = check_polygon(o["vertices"], name)
    com = np.asarray(o["com"], float) if "com" in o else centroid(v)
    assert strictly_inside(v, com), f"{name}: centre of mass outside"
    assert np.allclose(pivot_of(v), [0.0, 0.0])
    dims, mass = EXPECTED_TARGETS[name]
    assert o["mass"] == mass
    assert o["depth"] == 0.30
    if dims is not None:
        w, h = dims
        assert np.allclose(o["vertices"], [[0, 0], [w, 0], [w, h], [0, h]])
        assert tumble_angle(v) == pytest.approx(math.pi / 2)
    else:
        assert len(v) == 5
        assert math.radians(75) <= tumble_angle(v) <= math.radians(105)
    for key in ("mu_hand", "mu_ground"):
        if key in d:
            assert d[key] >= 0
