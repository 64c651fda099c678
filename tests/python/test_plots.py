"""Tests of the plotting tools exemplar.plots.regions and exemplar.plots.sweep.

Both are run as subprocesses (the way exemplar-plan --plot runs them) on
synthetic REGIONS / SWEEP documents in the CLI's schema. The example grasps'
facets, d', rho and F_max are computed here with scipy's ConvexHull so that the
documents are self-consistent; the regions themselves are hand-made. Checked:
a PNG of the advertised pixel size is written, and bad input gives a nonzero
exit with exactly one line on stderr.
"""
import json
import math
import os
import pathlib
import struct
import subprocess
import sys
import warnings

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from exemplar.paths import BIN

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tools"))

with warnings.catch_warnings():  # matplotlib 3.8 on pyparsing >= 3.2 warns about camelCase names at import
    warnings.simplefilter("ignore", DeprecationWarning)
    from exemplar.plots import regions as plot_regions, sweep as plot_sweep  # noqa: E402

MIN_BYTES = 20_000  # a blank or near-blank figure of this size compresses to far less


# ----------------------------------------------------------------------------- synthetic documents

def box(w, h):
    return [[0.0, 0.0], [w, 0.0], [w, h], [0.0, h]]


def cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


def obj(vertices, com=None):
    v = np.asarray(vertices, float)
    com = np.asarray(com if com is not None else v.mean(0), float)  # boxes only: centroid = vertex mean
    pivot = v[0]
    return {"vertices": v.tolist(), "com": com.tolist(), "pivot": pivot.tolist(), "pivot_index": 0,
            "tumble_angle": math.pi / 2, "ell": float(np.linalg.norm(com - pivot))}


def inward_normal(o, edge):
    v = np.asarray(o["vertices"])
    e = v[(edge + 1) % len(v)] - v[edge]
    e = e / np.linalg.norm(e)
    return np.array([-e[1], e[0]])


def point(o, edge, u):
    v = np.asarray(o["vertices"])
    return v[edge] + u * (v[(edge + 1) % len(v)] - v[edge])


def pyramid(o, p, n, mu):
    c, ell = np.asarray(o["com"]), o["ell"]
    t = np.array([-n[1], n[0]])
    forces = [n] if mu == 0 else [n + mu * t, n - mu * t]
    return [np.array([f[0], f[1], cross(p - c, f) / ell]) for f in forces]


def task_max(nj, theta_max, samples=721):
    th = np.linspace(0.0, theta_max, samples)
    return float(np.max(nj[0] * np.sin(th) + nj[1] * np.cos(th)))


def grasp(name, theta, wrench_lists, theta_target):
    """One example grasp as the CLI writes it: hull facets with d', F_max and rho (Eqs 3, 4, 7, 8)."""
    pts = np.vstack([np.zeros(3)] + [w for ws in wrench_lists for w in ws])
    hull = ConvexHull(pts)
    n, d = hull.equations[:, :3], -hull.equations[:, 3]
    dprime = np.array([max(0.0, task_max(nj, theta_target)) for nj in n])
    assert not np.any((d <= 1e-9) & (dprime > 1e-9)), f"{name}: the synthetic grasp cannot resist the task"
    fmax = float(np.max(dprime[d > 1e-9] / d[d > 1e-9]))
    rho = [[[int(j) for j in np.nonzero(np.abs(n @ g - d) <= 1e-7 * max(1.0, np.abs(g).max()))[0]] for g in ws]
           for ws in wrench_lists]
    facets = [{"n": n[j].tolist(), "d": float(d[j]), "dprime": float(dprime[j])} for j in range(len(d))]
    return {"name": name, "theta": theta, "fmax": fmax, "facets": facets, "rho": rho}


def regions_doc(contacts, target_vertices, mu_hand=0.5, mu_ground=6.0, beta=0.5, ground=True,
                regions=None, ground_beta=0.76):
    """A REGIONS.json dict. contacts: [(name, edge, u)] on the 0.32 x 0.44 example box;
    regions: {name: [(edge, u0, u1)]} on the target (default: around the mapped example contact)."""
    ex = obj(box(0.32, 0.44))
    tg = obj(target_vertices)
    ex["contacts"] = [{"name": nm, "edge": e, "u": u, "point": point(ex, e, u).tolist()} for nm, e, u in contacts]
    hands = [pyramid(ex, point(ex, e, u), inward_normal(ex, e), mu_hand) for _, e, u in contacts]
    if ground:
        g_start = pyramid(ex, np.zeros(2), np.array([0.0, 1.0]), mu_ground)
        g_end = pyramid(ex, np.zeros(2), np.array([1.0, 0.0]), mu_ground)
        grasps = [grasp("start", 0.0, hands + [g_start], math.pi / 2),
                  grasp("end", math.pi / 2, hands + [g_end], math.pi / 2)]
    else:
        grasps = [grasp("grasp", 0.0, hands, math.pi / 2)]
    scale = (np.ptp(np.asarray(tg["vertices"]), 0) / np.ptp(np.asarray(ex["vertices"]), 0))
    out = []
    for nm, e, u in contacts:
        mapped = scale * point(ex, e, u)
        ivs = regions.get(nm, []) if regions is not None else [(e, max(1e-6, u - 0.3), min(1 - 1e-6, u + 0.2))]
        chosen = None
        if ivs:
            e0, u0, u1 = ivs[0]
            uc = min(max(u, u0), u1)
            chosen = {"edge": e0, "u": uc, "point": point(tg, e0, uc).tolist()}
        length = sum((u1 - u0) * float(np.linalg.norm(point(tg, k, 1.0) - point(tg, k, 0.0))) for k, u0, u1 in ivs)
        out.append({"name": nm, "intervals": [{"edge": k, "u0": u0, "u1": u1} for k, u0, u1 in ivs],
                    "chosen": chosen, "mapped_example": mapped.tolist(), "length": length})
    feasible = all(c["intervals"] for c in out) and (not ground or (isinstance(ground_beta, (int, float))
                                                                  and ground_beta >= beta))
    return {"feasible": feasible, "fmax": {g["name"]: g["fmax"] for g in grasps},
            "ground_beta": ground_beta if ground else None, "contacts": out,
            "quality": {"beta": beta, "mu_hand": mu_hand, "mu_ground": mu_ground, "ground": ground,
                        "select": "nearest"},
            "target": tg, "example": ex, "grasps": grasps}


SHIPPED = [("push", 1, 0.8), ("press", 2, 0.25)]
TARGET = box(0.30, 0.52)


def sweep_doc(vary, xs, feasible, names=("push", "press"), x_label=None):
    labels = {"aspect": "pivot-to-COM angle (deg)", "mu": "hand friction coefficient mu_hand",
              "beta": "force bound 1/beta (x example)"}
    pts = []
    for k, (x, ok) in enumerate(zip(xs, feasible)):
        lengths = [0.1 + 0.02 * k + 0.05 * m for m in range(len(names))]
        pts.append({"x": x, "feasible": ok, "ground_beta": (0.6 + 0.01 * k) if ok else "-inf",
                    "lengths": lengths, "fractions": [v / 1.64 for v in lengths]})
    return {"vary": vary, "x_label": x_label or labels[vary], "contacts": list(names),
            "quality": {"beta": 0.5, "mu_hand": 0.5, "mu_ground": 6.0, "ground": True, "select": "nearest"},
            "points": pts}


# ----------------------------------------------------------------------------- helpers

def run_module(module, *args):
    env = dict(os.environ, MPLBACKEND="Agg")
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT / "tools")] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
    return subprocess.run([sys.executable, "-m", module, *map(str, args)], capture_output=True, text=True,
                          timeout=120, env=env)


def png_size(path):
    data = pathlib.Path(path).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
    assert data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


def plot_ok(tmp_path, module, doc, expected_pixels, *extra):
    src, out = tmp_path / "in.json", tmp_path / "out.png"
    src.write_text(json.dumps(doc))
    r = run_module(module, src, out, *extra)
    assert r.returncode == 0, r.stderr
    assert r.stderr == "", r.stderr
    assert out.is_file()
    assert out.stat().st_size > MIN_BYTES, f"{out} is only {out.stat().st_size} bytes"
    assert png_size(out) == expected_pixels
    return out


def plot_fails(tmp_path, module, text):
    src, out = tmp_path / "bad.json", tmp_path / "bad.png"
    src.write_text(text)
    r = run_module(module, src, out)
    assert r.returncode != 0
    lines = r.stderr.strip("\n").split("\n")
    assert len(lines) == 1 and lines[0], f"expected one line on stderr, got {r.stderr!r}"
    assert not out.exists()
    return lines[0]


# ----------------------------------------------------------------------------- plot_regions

def test_synthetic_document_is_consistent():
    doc = regions_doc(SHIPPED, TARGET)
    assert [g["name"] for g in doc["grasps"]] == ["start", "end"]
    for g in doc["grasps"]:
        assert len(g["rho"]) == 3  # push, press, ground
        assert all(len(per_l) == 2 and all(per_l) for per_l in g["rho"])  # mu > 0: two pyramid edges
        assert 1.0 < g["fmax"] < 2.0


def test_regions_plot(tmp_path):
    plot_ok(tmp_path, "exemplar.plots.regions", regions_doc(SHIPPED, TARGET), plot_regions.PIXELS)


def test_regions_plot_frictionless_with_infinities(tmp_path):
    doc = regions_doc(SHIPPED, TARGET, mu_hand=0.0, ground_beta="+inf")
    doc["fmax"] = {k: v for k, v in doc["fmax"].items()}
    plot_ok(tmp_path, "exemplar.plots.regions", doc, plot_regions.PIXELS)


def test_regions_plot_empty_region(tmp_path):
    doc = regions_doc(SHIPPED, TARGET, regions={"push": [(1, 0.4, 0.999999)], "press": []}, ground_beta="-inf")
    assert doc["contacts"][1]["chosen"] is None and not doc["feasible"]
    plot_ok(tmp_path, "exemplar.plots.regions", doc, plot_regions.PIXELS)


def test_regions_plot_all_regions_empty_and_no_grasps(tmp_path):
    doc = regions_doc(SHIPPED, TARGET, regions={}, ground_beta=0.2)
    del doc["grasps"]  # the middle panel says so instead of crashing
    plot_ok(tmp_path, "exemplar.plots.regions", doc, plot_regions.PIXELS)


def test_regions_plot_without_ground(tmp_path):
    # The paper's Fig 7 case: four frictionless contacts hold the box, no ground.
    four = [("c1", 0, 0.2), ("c2", 0, 0.8), ("c3", 3, 0.3), ("c4", 3, 0.8)]
    pent = [[0, 0], [0.30, 0], [0.34, 0.30], [0.20, 0.46], [0.0, 0.42]]
    doc = regions_doc(four, pent, mu_hand=0.0, ground=False,
                      regions={"c1": [(0, 1e-6, 0.2)], "c2": [(0, 0.83, 0.999999)], "c3": [(4, 1e-6, 0.28)],
                               "c4": [(4, 0.8, 0.999999)]})
    assert list(doc["fmax"]) == ["grasp"] and doc["ground_beta"] is None
    assert abs(doc["fmax"]["grasp"] - math.sqrt(2)) < 1e-3  # the paper's Fig 6/7 value
    plot_ok(tmp_path, "exemplar.plots.regions", doc, plot_regions.PIXELS)


def test_regions_malformed_json(tmp_path):
    line = plot_fails(tmp_path, "exemplar.plots.regions", '{"feasible": true, "contacts": [')
    assert "plot_regions" in line and "JSON" in line


def test_regions_missing_field(tmp_path):
    doc = regions_doc(SHIPPED, TARGET)
    del doc["target"]
    assert "target" in plot_fails(tmp_path, "exemplar.plots.regions", json.dumps(doc))


def test_regions_bad_values(tmp_path):
    doc = regions_doc(SHIPPED, TARGET)
    doc["contacts"][0]["intervals"][0]["edge"] = 7
    assert "contacts[0].intervals[0].edge" in plot_fails(tmp_path, "exemplar.plots.regions", json.dumps(doc))
    doc = regions_doc(SHIPPED, TARGET)
    doc["quality"]["beta"] = "lots"
    assert "quality.beta" in plot_fails(tmp_path, "exemplar.plots.regions", json.dumps(doc))


def test_regions_missing_input_file(tmp_path):
    r = run_module("exemplar.plots.regions", tmp_path / "nope.json", tmp_path / "out.png")
    assert r.returncode != 0 and len(r.stderr.strip().split("\n")) == 1


def test_window_keeps_wrapping_region_together():
    # occupied around +/-180 only: the window must not split it at the seam
    occ = np.zeros(360, dtype=bool)
    occ[:20] = True    # -180 .. -160
    occ[-20:] = True   # 160 .. 180
    lo, hi = plot_regions.choose_window(occ)
    assert hi - lo <= 360.0
    assert lo <= 160.0 and hi >= 200.0 or lo <= -200.0 and hi >= -160.0


# ----------------------------------------------------------------------------- plot_sweep

@pytest.mark.parametrize("vary, xs", [
    ("aspect", list(range(10, 86, 5))),
    ("mu", [0.1 * k for k in range(13)]),
    ("beta", [1.0, 1.25, 1.5, 2.0, 3.0, 4.0]),
])
def test_sweep_plot(tmp_path, vary, xs):
    feasible = [0.3 < k / len(xs) < 0.8 for k in range(len(xs))]
    plot_ok(tmp_path, "exemplar.plots.sweep", sweep_doc(vary, xs, feasible), plot_sweep.pixels(vary))


def test_sweep_plot_fraction_and_beta_given_directly(tmp_path):
    doc = sweep_doc("beta", [1.0, 0.8, 0.5, 0.25], [False, True, True, True], x_label="quality beta")
    plot_ok(tmp_path, "exemplar.plots.sweep", doc, plot_sweep.pixels("beta"), "--fraction")


def test_sweep_plot_nothing_feasible_one_contact(tmp_path):
    doc = sweep_doc("aspect", [20.0, 40.0, 60.0], [False] * 3, names=("push",))
    plot_ok(tmp_path, "exemplar.plots.sweep", doc, plot_sweep.pixels("aspect"))


def test_sweep_plot_without_ground(tmp_path):
    doc = sweep_doc("mu", [0.0, 0.5, 1.0], [True] * 3)
    doc["quality"]["ground"] = False
    for p in doc["points"]:
        p["ground_beta"] = None
    plot_ok(tmp_path, "exemplar.plots.sweep", doc, plot_sweep.pixels("mu"))


def test_sweep_malformed(tmp_path):
    assert "JSON" in plot_fails(tmp_path, "exemplar.plots.sweep", "[1, 2")
    doc = sweep_doc("mu", [0.0, 0.5], [True, True])
    doc["vary"] = "colour"
    assert "vary" in plot_fails(tmp_path, "exemplar.plots.sweep", json.dumps(doc))
    doc = sweep_doc("mu", [0.0, 0.5], [True, True])
    doc["points"][1]["lengths"] = [0.1]
    assert "points[1].lengths" in plot_fails(tmp_path, "exemplar.plots.sweep", json.dumps(doc))


# ----------------------------------------------------------------------------- with the real planner

CLI = BIN / "exemplar-plan"


def test_plot_of_real_planner_output(tmp_path):
    if not CLI.is_file():  # never skipped: a missing build is a failure that says so
        pytest.fail(f"{CLI} is missing: build it with `make` first", pytrace=False)
    problem = {"example": {"object": {"vertices": box(0.32, 0.44)},
                           "contacts": [{"name": n, "edge": e, "u": u} for n, e, u in SHIPPED]},
               "target": {"vertices": TARGET}, "mu_hand": 0.5, "mu_ground": 6.0, "beta": 0.5, "ground": True}
    src, regions = tmp_path / "problem.json", tmp_path / "regions.json"
    src.write_text(json.dumps(problem))
    r = subprocess.run([str(CLI), "regions", str(src), "-o", str(regions)], capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 0, r.stderr
    plot_ok(tmp_path, "exemplar.plots.regions", json.loads(regions.read_text()), plot_regions.PIXELS)
