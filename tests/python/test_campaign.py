"""The campaign runner (python -m exemplar.campaign, issue 12 item 4), with real processes:

- the distribution: deterministic for a seed, inside its stated ranges, polygons
  convex with a flat bottom from (0, 0) and accepted by the planner (cheap: no runs);
- a seeded 20-object campaign on a process pool of 2 (fast tier): every run gets a
  verdict, the summary's counts are the run files', and the issue's thresholds
  (PLANNED_MIN, SUCCESS_OF_PLANNED_MIN) -- xfail until the strategy library and the
  placement fixes land, with today's measured numbers in the reason;
- resume: delete one run's run.json, rerun the same command, only that one runs;
- a 4-object campaign on a local Ray instance (slow: Ray's start-up), whose
  verdicts are the process pool's for the same objects;
- Ray is not imported without --ray.
"""
from __future__ import annotations

import json
import math
import os
import pathlib
import subprocess
import sys
import time

import pytest

from exemplar.campaign import distribution, runner
from exemplar.campaign.cli import DEFAULT_DEMO
from exemplar.campaign.distribution import Ranges, draw

ROOT = pathlib.Path(__file__).resolve().parents[2]
SEED = 1
OBJECTS = 20
# The "done when" thresholds for the fast-tier campaign (issue 12, Tests).
PLANNED_MIN = 0.90           # of the objects, the fraction that gets a plan
SUCCESS_OF_PLANNED_MIN = 1.0  # of the planned runs, the fraction that succeeds with all seven checks
# What the library and the fixes give today (issue 12 is not done: its thresholds above are xfail
# below, with these numbers), as floors this fast-tier campaign must keep, one object under the
# measured values. Measured on seed 1 with data/strategies (six strategies, the 0.8 s pre-roll, the
# first posture clear of the whole placement range, chosen per arm among plans that only say where
# to wait, the table's edge holding an overhanging box, the plan's lead-in from the first posture,
# the landed box let go in a 0.5 s post-roll, the hands shifted up to 2 cm across the face where
# IK or a joint torque refuses the executed plan): 18 of 20 planned (refused: obj-0004 by IK
# clearance where vision saw it, one by every strategy's ground role); of the 18, 17 succeeded
# (the failure: obj-0019's hand slip). Before the shift: 17 planned (obj-0017 refused for waist
# torque), 16 succeeded. Before the post-roll and the first posture's per-arm choice: 16 planned,
# 15 succeeded; before the lead-in: 15 planned, 12 of them succeeded (3 over the force bound).
PLANNED_FLOOR = 0.85
SUCCESS_OF_PLANNED_FLOOR = 0.88
MEASURED = "18/20 planned, 17 of the 18 succeeded (seed 1, data/strategies)"
# The campaign's default DEMO: the strategy library (data/strategies).
LIBRARY_IN_USE = DEFAULT_DEMO.is_dir() or DEFAULT_DEMO.name == "library.json"
SHAPE_ONLY = {"ground role", "empty region"}  # refusals of the region stage: by the object's shape and mu_hand alone


def campaign(out, *extra, timeout=900):
    t0 = time.monotonic()
    r = subprocess.run([sys.executable, "-m", "exemplar.campaign", "--seed", str(SEED), "--out", str(out),
                        "--no-plots", *map(str, extra)], capture_output=True, text=True, timeout=timeout, cwd=ROOT)
    return r, time.monotonic() - t0


def runs_of(out) -> dict:
    return {f.parent.name: json.loads(f.read_text()) for f in sorted(pathlib.Path(out).glob("runs/*/run.json"))}


# ----------------------------------------------------------------------------- the distribution (cheap)

def test_the_distribution_is_deterministic_for_a_seed():
    R = Ranges()
    a = [draw(R, 7, i) for i in range(50)]
    assert a == [draw(R, 7, i) for i in range(50)]
    assert [s["target"] for s in a] != [draw(R, 8, i)["target"] for i in range(50)]
    # object i's own stream: the same object whether drawn alone or as part of a larger campaign
    assert draw(R, 7, 31) == a[31]
    assert len({json.dumps(s["target"]["object"]) for s in a}) == 50
    assert len({s["scenario"]["seed"] for s in a}) == 50


def check_in_ranges(specs, R: Ranges):
    eps = 1e-4  # vertices are rounded to 0.1 mm
    for s in specs:
        f, v, sc = s["features"], s["target"]["object"]["vertices"], s["scenario"]
        xs, ys = [p[0] for p in v], [p[1] for p in v]
        assert R.width_m[0] - eps <= max(xs) - min(xs) <= R.width_m[1] + eps, s["id"]
        assert R.height_m[0] - eps <= max(ys) - min(ys) <= R.height_m[1] + eps, s["id"]
        assert R.mass_kg[0] <= s["target"]["object"]["mass"] <= R.mass_kg[1]
        assert s["target"]["object"]["depth"] == R.depth_m
        mu = s["target"].get("mu_hand")
        assert mu == f["mu_hand"] and (mu is None or R.mu_hand[0] <= mu <= R.mu_hand[1])
        assert abs(sc["box"]["offset_along"]) <= R.offset_along_m + 1e-9
        assert abs(sc["box"]["offset_across"]) <= R.offset_across_m + 1e-9
        assert abs(sc["box"]["yaw"]) <= math.radians(R.yaw_deg) + 1e-5
        vis = sc["vision"]
        assert vis["rate"] == R.vision_rate_hz and 0 <= vis["latency"] <= R.vision_latency_s
        assert 0 <= vis["position_noise"] <= R.vision_position_noise_m
        assert 0 <= vis["angle_noise"] <= math.radians(R.vision_angle_noise_deg) + 1e-6
        # a convex polygon, counter-clockwise, with its bottom face from (0, 0) and nothing else on y = 0
        assert v[0] == [0.0, 0.0] and v[1][1] == 0.0 and v[1][0] > 0 and all(y > 0 for _, y in v[2:])
        n = len(v)
        assert all(distribution.cross(v[k], v[(k + 1) % n], v[(k + 2) % n]) > 0 for k in range(n))
        assert distribution.rejection(v) is None
        assert f["kind"] == "box" and n == 4 or f["kind"] == "polygon" and n >= 4


def test_the_distribution_respects_its_ranges():
    R = Ranges()
    specs = [draw(R, seed, i) for seed in (1, 2) for i in range(1000)]
    check_in_ranges(specs, R)
    kinds = [s["features"]["kind"] for s in specs]
    assert 0.45 < kinds.count("box") / len(kinds) < 0.55
    defaults = sum(s["features"]["mu_hand"] is None for s in specs) / len(specs)
    assert 0.2 < defaults < 0.3
    polys = [s for s in specs if s["features"]["kind"] == "polygon"]
    assert {5, 6, 7} <= {len(s["target"]["object"]["vertices"]) for s in polys}
    tumble = [s["features"]["tumble_deg"] for s in polys]
    assert min(tumble) < 85 and max(tumble) > 95  # landing faces that lean out and in
    # the extremes of the ranges are reached (uniform draws, 2000 of them)
    w = [s["features"]["width_m"] for s in specs]
    assert min(w) < 0.23 and max(w) > 0.46
    # other ranges, from the flags' names
    narrow = Ranges(width_m=(0.3, 0.31), height_m=(0.5, 0.5), mass_kg=(3, 3), mu_hand=(0.4, 0.5), box_fraction=0.0,
                    default_mu_fraction=0.0, offset_along_m=0.0, offset_across_m=0.01, yaw_deg=0.0)
    specs = [draw(narrow, 3, i) for i in range(300)]
    check_in_ranges(specs, narrow)
    assert all(s["features"]["kind"] == "polygon" and s["features"]["mu_hand"] is not None for s in specs)
    assert all(s["scenario"]["box"]["offset_along"] == 0 and s["scenario"]["box"]["yaw"] == 0 for s in specs)


def test_bad_ranges_are_refused_by_name():
    with pytest.raises(ValueError, match="mass_kg"):
        Ranges(mass_kg=(5, 2)).check()
    with pytest.raises(ValueError, match="box_fraction"):
        Ranges(box_fraction=1.5).check()
    r = subprocess.run([sys.executable, "-m", "exemplar.campaign", "--mass-kg", "5", "2"], capture_output=True,
                       text=True, timeout=60)
    assert r.returncode == 2 and "--mass-kg" in r.stderr, r.stderr


def test_the_planner_takes_every_drawn_shape(cli, tmp_path):
    """No drawn object is bad input: the planner plans it or refuses it with a reason (exit 2, 'no plan')."""
    R = Ranges(box_fraction=0.0)
    for i in range(16):
        t = tmp_path / f"{i}.json"
        t.write_text(json.dumps(draw(R, 11, i)["target"]))
        r = subprocess.run([str(cli), "plan", str(ROOT / "data" / "demonstration.json"), str(t), "-o",
                            str(tmp_path / "p.bin")], capture_output=True, text=True, timeout=60)
        assert r.returncode == 0 or (r.returncode == 2 and "no plan:" in r.stderr), (i, r.stderr[-400:])


def test_refusal_reasons_are_classed_by_stage():
    cls = runner.reason_class
    assert cls("no plan: ground role: the target's ground contact cannot play the example's ground role "
               "(beta -inf < 0.5)") == "ground role"
    assert cls("no plan: joint velocity: l_shoulder_yaw needs 5.06 rad/s at t = 1.2 s (limit 5)") == "joint velocity"
    assert cls("no plan: forces: force optimisation infeasible at t = 0.000 s: no contact forces") == "forces"
    assert cls("no plan: strategy: none of the 3 strategies is feasible (push-press: ground role; squat: ground "
               "role; slim: joint velocity)") == "no strategy: ground role, joint velocity"
    assert runner.message("[03:11] planning\nexemplar run: exemplar-plan: no plan: ik: x\n") == "no plan: ik: x"


def test_ray_is_not_imported_without_ray():
    code = ("import sys; from exemplar.campaign import cli, runner, summary; runner.ProcessPool(1).close(); "
            "assert 'ray' not in sys.modules, 'ray imported'")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr


# ----------------------------------------------------------------------------- a real campaign (fast tier)

@pytest.fixture(scope="module")
def pool_campaign(tmp_path_factory):
    out = tmp_path_factory.mktemp("campaign")
    r, wall = campaign(out, "-n", OBJECTS, "--jobs", 2)
    print(f"{OBJECTS}-object campaign on 2 jobs: {wall:.1f} s wall\n{r.stdout}")
    summary = json.loads((out / "summary.json").read_text()) if (out / "summary.json").exists() else None
    return {"out": out, "r": r, "wall": wall, "summary": summary, "runs": runs_of(out)}


def test_a_seeded_campaign_gives_every_object_a_verdict(pool_campaign):
    r, s, runs = pool_campaign["r"], pool_campaign["summary"], pool_campaign["runs"]
    assert s is not None, r.stderr[-2000:]
    assert r.returncode in (0, 1), r.stderr[-2000:]
    assert s["runs"] == OBJECTS and len(runs) == OBJECTS
    assert s["counts"]["error"] == 0, s["errors"]
    assert r.returncode == 0
    # one progress line per run, with counts and an ETA
    progress = [l for l in r.stdout.splitlines() if l.startswith("[")]
    assert len(progress) == OBJECTS and all("ETA" in l for l in progress) and progress[-1].endswith("ETA done")
    # the summary is the run files'
    for v in runner.VERDICTS:
        assert s["counts"][v] == sum(x["verdict"] == v for x in runs.values())
    assert s["planned"] == s["counts"]["success"] + s["counts"]["failed"]
    for cls, e in s["refused_by_reason"].items():
        assert all(runs[i]["reason_class"] == cls and "no plan" in runs[i]["reason"] for i in e["ids"])
    assert s["refused_only_as_seen"] == [i for i, x in runs.items()
                                         if x["verdict"] == "refused" and x["planned_at_expected_place"]]
    assert all(x["planned_at_expected_place"] for x in runs.values() if x["verdict"] in ("success", "failed"))
    for check, e in s["failed_by_check"].items():
        assert all(check in runs[i]["failed_checks"] for i in e["ids"])
    for x in runs.values():
        assert x["spec"]["target"] == draw(Ranges(), SEED, x["index"])["target"]
        if x["verdict"] in ("success", "failed"):
            assert len(x["checks"]) == 7 and "force bound" in x["checks"]
            assert (x["verdict"] == "success") == all(c["ok"] for c in x["checks"].values())
            assert x["cpu_s"] > 0.5  # the run's processes' CPU time, not just the waiting worker's
        else:
            assert x["reason"] and x["reason_class"]
    # the distribution's variety reaches the runs: both kinds, and both a plan and a refusal
    assert {x["features"]["kind"] for x in runs.values()} == {"box", "polygon"}
    assert s["planned"] >= 1 and s["counts"]["refused"] + s["planned"] == OBJECTS


def test_a_seeded_campaign_keeps_todays_floors(pool_campaign):
    s = pool_campaign["summary"]
    assert LIBRARY_IN_USE
    assert s["planned_fraction"] >= PLANNED_FLOOR, (s["planned"], s["refused_by_reason"].keys())
    assert s["success_of_planned"] >= SUCCESS_OF_PLANNED_FLOOR, s["failed_by_check"]


@pytest.mark.xfail(strict=False, reason=f"the library covers 25-70 deg of pivot-to-COM angle and 76-105 deg of tumble; the rest is refused by reach, torque and IK clearance: {MEASURED}")
def test_a_seeded_campaign_plans_most_objects(pool_campaign):
    s = pool_campaign["summary"]
    assert s["planned_fraction"] >= PLANNED_MIN, (s["planned"], s["refused_by_reason"].keys())


@pytest.mark.xfail(strict=False, reason=f"hand slip and the force bound still fail some runs: {MEASURED}")
def test_every_planned_run_succeeds_with_all_checks(pool_campaign):
    s = pool_campaign["summary"]
    assert s["success_of_planned"] is not None and s["success_of_planned"] >= SUCCESS_OF_PLANNED_MIN, s["failed_by_check"]
    assert not s["force_bound_exceeded"]


def test_a_campaign_resumes_running_only_what_is_missing(pool_campaign):
    out, runs = pool_campaign["out"], pool_campaign["runs"]
    # the cheapest run to redo: a refusal by shape alone (the region stage: not the perceived pose), else any
    victim = next((i for i, x in runs.items() if x["reason_class"] in SHAPE_ONLY), next(iter(runs)))
    mtimes = {i: (out / "runs" / i / "run.json").stat().st_mtime_ns for i in runs}
    (out / "runs" / victim / "run.json").unlink()
    r, wall = campaign(out, "-n", OBJECTS, "--jobs", 2)
    assert r.returncode == 0, r.stderr[-2000:]
    assert f"1 to run ({OBJECTS - 1} already done)" in r.stdout
    progress = [l for l in r.stdout.splitlines() if l.startswith("[")]
    assert len(progress) == 1 and f"] {victim} " in progress[0], progress
    after = runs_of(out)
    assert set(after) == set(runs)
    assert [i for i in runs if (out / "runs" / i / "run.json").stat().st_mtime_ns != mtimes[i]] == [victim]
    if runs[victim]["reason_class"] in SHAPE_ONLY:
        assert after[victim]["reason"] == runs[victim]["reason"]
    assert json.loads((out / "summary.json").read_text())["runs"] == OBJECTS
    # a different distribution in the same folder is refused, not mixed in
    r = subprocess.run([sys.executable, "-m", "exemplar.campaign", "--seed", str(SEED + 1), "--out", str(out),
                        "-n", "1"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "seed" in r.stderr, r.stderr


# ----------------------------------------------------------------------------- Ray

@pytest.mark.slow  # a local Ray instance takes 20-30 s to start on a loaded 2-core machine
def test_a_campaign_on_a_local_ray_instance(pool_campaign, tmp_path):
    r, wall = campaign(tmp_path, "-n", 4, "--ray", "--jobs", 2, timeout=900)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    assert "Ray started in" in r.stdout
    s = json.loads((tmp_path / "summary.json").read_text())
    print(f"Ray: start-up {s['campaign']['session']['ray_startup_s']} s, 4 runs in {wall:.1f} s wall")
    assert s["runs"] == 4 and s["counts"]["error"] == 0 and s["campaign"]["session"]["backend"] == "ray"
    ray_runs, pool_runs = runs_of(tmp_path), pool_campaign["runs"]
    for i, x in ray_runs.items():
        # the same objects as the pool's, so the same refusals by shape (the region stage does not
        # depend on the perceived pose, which varies a little from run to run: issue 13)
        assert x["spec"] == pool_runs[i]["spec"]
        if SHAPE_ONLY & {x["reason_class"], pool_runs[i]["reason_class"]}:
            assert x["reason"] == pool_runs[i]["reason"], i
        assert x["host"] == os.uname().nodename
