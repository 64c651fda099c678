"""The strategy library (data/strategies/, docs/strategy-library.md): its index and every
demonstration in it are valid, quasistatically feasible and plan on their own object.

The library's files are written by tools/make_demonstration.py (test_demonstration.py checks
they are exactly what it writes); here each one is held to the demonstration format and to the
planner (real exemplar-plan processes, ~0.2 s each)."""
import json
import math
import pathlib

import numpy as np
import pytest

import test_demonstration as demo_checks

LIBRARY = pathlib.Path(__file__).resolve().parents[2] / "data" / "strategies" / "library.json"


def entries():
    return json.loads(LIBRARY.read_text())["strategies"]


def load(entry):
    return json.loads((LIBRARY.parent / entry["demonstration"]).read_text())


def test_index_names_each_strategy_once_and_every_file_exists():
    doc = json.loads(LIBRARY.read_text())
    assert doc["format"] == "exemplar-library" and doc["version"] == 1
    names = [e["name"] for e in doc["strategies"]]
    assert len(names) >= 4 and len(set(names)) == len(names)
    for e in doc["strategies"]:
        assert (LIBRARY.parent / e["demonstration"]).is_file(), e
        assert load(e)["format"] == "exemplar-demonstration"
    # the canonical demonstration is one of them, by reference (not a copy)
    assert "../demonstration.json" in [e["demonstration"] for e in doc["strategies"]]


def test_strategies_place_the_hands_differently():
    """No two strategies share both their object and their contacts; one- and two-hand strategies."""
    seen = set()
    hands = set()
    for e in entries():
        d = load(e)
        key = (json.dumps(d["object"]["vertices"]),
               tuple((c["hand"], c["edge"], c["u"]) for c in d["contacts"]))
        assert key not in seen, e["name"]
        seen.add(key)
        hands.add(len({c["hand"] for c in d["contacts"]}))
    assert hands == {1, 2}


@pytest.mark.parametrize("name", [e["name"] for e in entries()])
def test_strategy_is_a_valid_feasible_demonstration(name):
    d = load(next(e for e in entries() if e["name"] == name))
    o = d["object"]
    v = demo_checks.check_polygon(o["vertices"], "object")
    assert demo_checks.strictly_inside(v, np.array(o["com"]))
    # performed on its own object: the trajectory ends when the landing face lands (pi/2 for a box)
    tumble = demo_checks.tumble_angle(v)
    assert math.radians(75) <= tumble <= math.radians(110)
    T = d["trajectory"]["t"][-1]
    th = np.asarray(d["trajectory"]["theta"])
    assert th[0] == 0.0 and th[-1] == pytest.approx(tumble, abs=1e-9) and np.all(np.diff(th) >= 0)
    # the centre of mass passes over the pivot inside the motion, where the description says
    assert 0.0 < demo_checks.critical_time(d) < T
    for c in d["contacts"]:
        p = demo_checks.contact_point(o, c)
        assert np.all(p >= v.min(0) - 1e-12) and np.all(p <= v.max(0) + 1e-12)
        assert 0.0 <= c["active"][0] < c["active"][1] <= T
    # quasistatic equilibrium at every 6th sample, with the hands' and the ground's friction
    demo_checks.test_demonstration_is_quasistatically_feasible(d)


def test_strategies_were_performed_on_leaning_objects_too():
    """The ground role compares the target's ground cone at the end of its tumble with the example's at
    the end of the example's: box demonstrations alone (90 deg) serve tumble angles of about 84-96 deg,
    so the library holds demonstrations whose landing face leans in (> 90 deg) and out (< 90 deg)."""
    tumbles = [math.degrees(demo_checks.tumble_angle(load(e)["object"]["vertices"])) for e in entries()]
    assert min(tumbles) < 86 and max(tumbles) > 96 and any(t == pytest.approx(90) for t in tumbles)


def test_every_strategy_has_three_closed_loop_cases():
    """The slow tier runs each strategy on its own object and on two others (test_strategy_closed_loop.py)."""
    import test_strategy_closed_loop as cl

    for e in entries():
        cases = [c for c in cl.CASES if c[0] == e["name"]]
        assert len(cases) >= 3 and any(c[1] == "own" for c in cases), e["name"]


@pytest.mark.parametrize("name", [e["name"] for e in entries()])
def test_strategy_plans_on_its_own_object(name, run_plan, tmp_path):
    entry = next(e for e in entries() if e["name"] == name)
    d = load(entry)
    target = {"format": "exemplar-target", "version": 1,
              "object": {k: d["object"][k] for k in ("vertices", "mass", "depth")}, "mu_hand": d["mu_hand"]}
    (tmp_path / "t.json").write_text(json.dumps(target))
    r = run_plan("plan", LIBRARY.parent / entry["demonstration"], tmp_path / "t.json", "-o", tmp_path / "p.bin",
                 "--report", tmp_path / "r", "--no-plots")
    assert r.returncode == 0, r.stderr
    summary = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert summary["feasible"] is True
    assert [c["edge"] for c in summary["contacts"]] == [c["edge"] for c in d["contacts"]]
