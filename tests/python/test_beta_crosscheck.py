"""Cross-check exemplar-plan's beta values, regions and F_max against spec_reference.py.

The reference is an independent implementation of docs/planar-regions.md;
both must agree to 1e-6 at random target points of several problems.
"""
import functools
import json
import math

import numpy as np
import pytest

import spec_reference as ref

TOL = 1e-6
MARGIN = ref.VERTEX_MARGIN


def box(w, h):
    return [[0, 0], [w, 0], [w, h], [0, h]]


def scaled(vertices, s):
    return [[s * x, s * y] for x, y in vertices]


PUSH_PRESS = [{"name": "push", "edge": 1, "u": 0.8}, {"name": "press", "edge": 2, "u": 0.25}]
PENTAGON = [[0, 0], [0.3, 0], [0.36, 0.22], [0.2, 0.42], [0.04, 0.3]]        # tumble angle ~97.6 deg
PENTAGON_LEAN = [[0, 0], [0.3, 0], [0.38, 0.25], [0.15, 0.45], [-0.05, 0.28]]  # ~79.9 deg
LOW_PENTAGON = [[0, 0], [0.4, 0], [0.5, 0.2], [0.2, 0.35], [-0.4, 0.2]]  # ~26.6 deg: some betas are +inf
HEXAGON = [[0, 0], [0.25, 0], [0.33, 0.2], [0.28, 0.42], [0.08, 0.5], [-0.04, 0.25]]


def problem(target, example=None, contacts=PUSH_PRESS, **kw):
    d = {
        "example": {"object": example or {"vertices": box(0.32, 0.44)}, "contacts": contacts},
        "target": target,
        "mu_hand": 0.5,
        "mu_ground": 6.0,
        "beta": 0.5,
    }
    d.update(kw)
    return d


PROBLEMS = {
    "shipped": problem({"vertices": box(0.30, 0.52)}),
    "taller": problem({"vertices": box(0.26, 0.56)}),
    "wider": problem({"vertices": box(0.40, 0.40)}),
    "pentagon": problem({"vertices": PENTAGON}),
    "pentagon_lean": problem({"vertices": PENTAGON_LEAN}, beta=0.3),
    "hexagon_com": problem({"vertices": HEXAGON, "com": [0.12, 0.22]}),
    # vertex list starting at the top right, with an extra vertex in the middle of the bottom face
    "rotated_list": problem({"vertices": [[0.3, 0.5], [0, 0.5], [0, 0], [0.12, 0], [0.3, 0]]}),
    "frictionless": problem({"vertices": box(0.30, 0.52)}, mu_hand=0.0),
    "self": problem({"vertices": box(0.32, 0.44)}),
    "shipped_x3": problem({"vertices": scaled(box(0.30, 0.52), 3)},
                          example={"vertices": scaled(box(0.32, 0.44), 3)}),
    "pentagon_example": problem({"vertices": box(0.30, 0.50)}, example={"vertices": PENTAGON},
                                contacts=[{"name": "push", "edge": 1, "u": 0.7}, {"name": "press", "edge": 3, "u": 0.2}],
                                beta=0.35),
    "points_not_edges": problem({"vertices": box(0.30, 0.52)},
                                contacts=[{"name": "push", "point": [0.3205, 0.352]},
                                          {"name": "press", "point": [0.24, 0.4404]}]),
    "plus_inf": problem({"vertices": LOW_PENTAGON}, contacts=PUSH_PRESS + [{"name": "press2", "edge": 2, "u": 0.5}]),
    "pure_grasp": problem({"vertices": box(0.30, 0.50)}, ground=False, mu_hand=0.0,
                          contacts=[{"name": "bottom", "edge": 0, "u": 0.5}, {"name": "right", "edge": 1, "u": 0.7},
                                    {"name": "top", "edge": 2, "u": 0.4}, {"name": "left", "edge": 3, "u": 0.6}]),
}
POINTS_PER_PROBLEM = 40


def as_json_beta(b):
    if b == math.inf:
        return "+inf"
    if b == -math.inf:
        return "-inf"
    return b


def beta_agrees(got, want):
    """got from the CLI (number or "+inf"/"-inf"), want a float from the reference."""
    want = as_json_beta(want)
    if isinstance(want, str) or isinstance(got, str):
        return got == want
    return abs(got - want) <= TOL * max(1.0, abs(want))


def as_float(b):
    return {"+inf": math.inf, "-inf": -math.inf}.get(b, b) if isinstance(b, str) else float(b)


@functools.lru_cache(maxsize=None)
def reference(name):
    return ref.load(PROBLEMS[name])


@functools.lru_cache(maxsize=None)
def random_points(name):
    """Seeded random {"edge", "u"} points on the target, with their reference betas."""
    rng = np.random.default_rng([20240607, *map(ord, name)])
    p = reference(name)
    n_edges = len(p.target.vertices)
    pts = [{"edge": int(rng.integers(n_edges)), "u": float(rng.uniform(0.01, 0.99))} for _ in range(POINTS_PER_PROBLEM)]
    return pts, [p.hand_betas(q["edge"], q["u"]) for q in pts]


def run_json(run_plan, tmp_path, *args):
    out = tmp_path / "out.json"
    r = run_plan(*args, "-o", out)
    assert r.returncode == 0, f"exemplar-plan {' '.join(map(str, args))} failed ({r.returncode}): {r.stderr}"
    return json.loads(out.read_text())


def write_problem(tmp_path, name):
    path = tmp_path / f"{name}.json"
    path.write_text(json.dumps(PROBLEMS[name], indent=1))
    return path


def cli_betas(run_plan, tmp_path, name, pts):
    pts_path = tmp_path / "points.json"
    pts_path.write_text(json.dumps(pts))
    return run_json(run_plan, tmp_path, "beta", write_problem(tmp_path, name), pts_path)


@pytest.mark.parametrize("name", PROBLEMS)
def test_beta_matches_reference(run_plan, tmp_path, name):
    pts, want = random_points(name)
    out = cli_betas(run_plan, tmp_path, name, pts)
    got = out["points"]
    assert len(got) == len(pts)
    if "ground_beta" in out:  # optional extra in the beta output
        gb = reference(name).ground_beta()
        assert out["ground_beta"] is None if gb is None else beta_agrees(out["ground_beta"], gb)
    bad = []
    for q, g, w in zip(pts, got, want):
        assert g["edge"] == q["edge"] and abs(g["u"] - q["u"]) < 1e-12
        assert len(g["beta"]) == len(w)
        for i, (gb, wb) in enumerate(zip(g["beta"], w)):
            if not beta_agrees(gb, wb):
                bad.append(f"edge {q['edge']} u {q['u']!r} contact {i}: cli {gb} reference {as_json_beta(wb)}")
    assert not bad, f"{len(bad)} of {len(pts) * len(want[0])} betas disagree:\n" + "\n".join(bad[:15])


def test_points_cover_finite_and_infinite_betas():
    """Guard against a vacuous cross-check: the random points must hit finite, -inf and +inf betas."""
    bs = [b for name in PROBLEMS for row in random_points(name)[1] for b in row]
    assert sum(map(math.isfinite, bs)) > 150
    assert bs.count(-math.inf) > 50 and bs.count(math.inf) > 5


def in_intervals(intervals, edge, u):
    return any(iv["edge"] == edge and iv["u0"] - 1e-12 <= u <= iv["u1"] + 1e-12 for iv in intervals)


def near_endpoint(intervals, edge, u, eps):
    return any(iv["edge"] == edge and min(abs(u - iv["u0"]), abs(u - iv["u1"])) < eps for iv in intervals)


@pytest.mark.parametrize("name", PROBLEMS)
def test_regions_match_reference(run_plan, tmp_path, name):
    p = reference(name)
    out = run_json(run_plan, tmp_path, "regions", write_problem(tmp_path, name))
    quality = p.beta
    n_edges = len(p.target.vertices)

    want_fmax = p.fmax()
    assert set(out["fmax"]) == set(want_fmax)
    for k, f in want_fmax.items():
        assert out["fmax"][k] == pytest.approx(f, rel=1e-9, abs=0), f"fmax {k}"

    gb = p.ground_beta()
    if gb is None:
        assert out["ground_beta"] is None
    else:
        assert beta_agrees(out["ground_beta"], gb), f"ground_beta cli {out['ground_beta']} reference {gb}"

    assert [c["name"] for c in out["contacts"]] == p.names
    problems = []
    for i, c in enumerate(out["contacts"]):
        ivs = c["intervals"]
        beta_i = lambda e, u: p.hand_betas(e, u)[i]  # noqa: E731
        for iv in ivs:
            e, u0, u1 = iv["edge"], iv["u0"], iv["u1"]
            assert 0 <= e < n_edges and MARGIN - 1e-12 <= u0 <= u1 <= 1 - MARGIN + 1e-12, iv
            for u, inward in ((u0, +1), (u1, -1)):
                if u <= MARGIN + 1e-9 or u >= 1 - MARGIN - 1e-9:
                    continue  # region runs into the vertex margin
                b = beta_i(e, u)
                if math.isfinite(b) and abs(b - quality) <= TOL:
                    continue
                # Otherwise beta must jump across the endpoint (e.g. an LP turning infeasible).
                inside, outside = beta_i(e, u + inward * 1e-7), beta_i(e, u - inward * 1e-7)
                if not (inside >= quality - TOL and outside < quality and inside - outside > 1e-3):
                    problems.append(f"{c['name']} endpoint edge {e} u {u!r}: reference beta {b} "
                                    f"(inside {inside}, outside {outside}), quality {quality}")
            for u in (u0 + 0.25 * (u1 - u0), 0.5 * (u0 + u1), u0 + 0.75 * (u1 - u0)):
                if beta_i(e, u) < quality:
                    problems.append(f"{c['name']} inside point edge {e} u {u!r}: reference beta {beta_i(e, u)}")
        # Gaps between intervals (and edges without any) must be outside the region.
        for e in range(n_edges):
            cuts = sorted([(iv["u0"], iv["u1"]) for iv in ivs if iv["edge"] == e])
            lo = MARGIN
            for a, b in cuts + [(1 - MARGIN, 1 - MARGIN)]:
                if a - lo > 1e-5:
                    for u in (lo + 0.5 * (a - lo), lo + 0.1 * (a - lo), lo + 0.9 * (a - lo)):
                        if beta_i(e, u) >= quality:
                            problems.append(f"{c['name']} gap point edge {e} u {u!r}: reference beta {beta_i(e, u)}")
                lo = max(lo, b)
        # The random points must be classified the same way (away from endpoints).
        pts, want = random_points(name)
        for q, w in zip(pts, want):
            if near_endpoint(ivs, q["edge"], q["u"], 1e-5):
                continue
            if in_intervals(ivs, q["edge"], q["u"]) != (w[i] >= quality):
                problems.append(f"{c['name']} random point {q}: reference beta {w[i]}, in region per cli: "
                                f"{in_intervals(ivs, q['edge'], q['u'])}")
        if ivs:
            ch = c["chosen"]
            assert in_intervals(ivs, ch["edge"], ch["u"]), ch
            assert np.allclose(ch["point"], p.target.point(ch["edge"], ch["u"]), atol=1e-9), ch
            assert beta_i(ch["edge"], ch["u"]) >= quality - TOL
    assert not problems, "\n".join(problems[:15])

    feasible = all(c["intervals"] for c in out["contacts"]) and (gb is None or gb >= quality)
    assert out["feasible"] == feasible


def test_example_contacts_on_example_object_have_beta_at_least_one(run_plan, tmp_path):
    """Spec check: each example contact evaluated on the example itself has beta >= 1."""
    for name in ("self", "pure_grasp"):
        d = PROBLEMS[name]
        d = {**d, "target": d["example"]["object"]}
        tmp = tmp_path / name
        tmp.mkdir()
        (tmp / "p.json").write_text(json.dumps(d))
        pts = [{"edge": c["edge"], "u": c["u"]} for c in d["example"]["contacts"]]
        (tmp / "pts.json").write_text(json.dumps(pts))
        out = run_json(run_plan, tmp, "beta", tmp / "p.json", tmp / "pts.json")
        p = ref.load(d)
        for i, q in enumerate(out["points"]):
            assert as_float(q["beta"][i]) >= 1 - TOL, (name, q)
            assert p.hand_betas(q["edge"], q["u"])[i] >= 1 - TOL, (name, q)
        if p.ground:
            assert p.ground_beta() >= 1 - TOL


def test_uniform_scaling_changes_no_beta(run_plan, tmp_path):
    pts, _ = random_points("shipped")
    a = cli_betas(run_plan, tmp_path, "shipped", pts)["points"]
    b = cli_betas(run_plan, tmp_path, "shipped_x3", pts)["points"]
    for qa, qb in zip(a, b):
        for x, y in zip(qa["beta"], qb["beta"]):
            assert beta_agrees(x, as_float(y)), (qa, qb)
