"""Each strategy of the library (data/strategies/) plans and succeeds in closed loop
(real planner, firmware and simulator processes over LCM, judged by the seven success
checks from the simulator's truth) on its own demonstrated object and on two others.

3 closed loops per strategy (18 for the shipped six), 3-5 s wall each: the slow tier.
test_strategy_library.py (fast) checks every strategy of library.json has its three cases here.
The leaning strategies' other objects are campaign polygons (seed 1212, and seed 7 for a second
lean-out one) that every box strategy refuses by the ground role, run with their campaign scenario
(placement error and vision noise), as the campaign runs them."""
from __future__ import annotations

import json
import subprocess
import sys

import pytest

from exemplar.paths import ROOT

pytestmark = pytest.mark.slow

LIB = ROOT / "data" / "strategies"


def box(w, h, mass, mu_hand=None):
    t = {"format": "exemplar-target", "version": 1,
         "object": {"vertices": [[0, 0], [w, 0], [w, h], [0, h]], "mass": mass, "depth": 0.30}}
    if mu_hand is not None:
        t["mu_hand"] = mu_hand
    return t


def own(name):
    d = json.loads((LIB / json_name(name)).read_text())
    return {"format": "exemplar-target", "version": 1,
            "object": {k: d["object"][k] for k in ("vertices", "mass", "depth")}, "mu_hand": d["mu_hand"]}


def json_name(name):
    entry = next(e for e in json.loads((LIB / "library.json").read_text())["strategies"] if e["name"] == name)
    return entry["demonstration"]


def polygon(vertices, mass, mu_hand=None):
    t = box(1, 1, mass, mu_hand)
    t["object"]["vertices"] = vertices
    return t


def scenario(seed, along, across, yaw, latency, position_noise, angle_noise):
    return {"format": "exemplar-sim-scenario", "version": 1, "seed": seed,
            "box": {"offset_along": along, "offset_across": across, "yaw": yaw},
            "vision": {"rate": 60, "latency": latency, "position_noise": position_noise, "angle_noise": angle_noise}}


# Campaign objects (python -m exemplar.campaign --seed S: runs/obj-NNNN/{target,scenario}.json).
OBJ_1212_0004 = (polygon([[0, 0], [0.2681, 0], [0.3504, 0.0489], [0.3152, 0.3273], [0.1372, 0.3327], [0.0309, 0.2117]],
                         8.269, 0.604),  # tumble 98.3 deg, pivot-to-COM 40.0 deg
                 scenario(2041654727, 0.036, -0.07524, -0.10666, 0.004, 0.000824, 0.002409))
OBJ_1212_0035 = (polygon([[0, 0], [0.268, 0], [0.3427, 0.1599], [0.156, 0.3055], [0.0204, 0.2291]], 3.198, 0.418),
                 scenario(410282453, 0.07074, 0.02986, 0.16276, 0.0072, 0.00082, 0.001662))  # 95.1 / 40.0 deg
OBJ_1212_0188 = (polygon([[0, 0], [0.3157, 0], [0.3576, 0.1098], [0.3153, 0.3959], [0.1184, 0.4075], [-0.0287, 0.2529]],
                         4.65, 0.321),  # tumble 83.5 deg, pivot-to-COM 48.3 deg
                 scenario(1675725643, 0.07364, 0.00804, -0.12008, 0.0125, 7.8e-05, 0.006567))
OBJ_7_2424 = (polygon([[0, 0], [0.353, 0], [0.3796, 0.0616], [0.3172, 0.5611], [-0.0273, 0.2635]], 6.926),
              scenario(2035527506, 0.03157, 0.00886, -0.14061, 0.0029, 4.2e-05, 0.007419))  # 84.1 / 48.6 deg

# (strategy, case, target[, scenario]): its own object and two others inside its coverage, none tuned on.
CASES = [
    ("push-press", "own", None), ("push-press", "30x52", box(0.30, 0.52, 5.4)),
    ("push-press", "40x40-mu0.7", box(0.40, 0.40, 6.0, 0.7)),
    ("flat-push-press", "own", None), ("flat-push-press", "44x30", box(0.44, 0.30, 6.0)),
    ("flat-push-press", "47x34-mu0.4", box(0.47, 0.34, 4.0, 0.4)),
    ("tall-push-press", "own", None), ("tall-push-press", "30x50", box(0.30, 0.50, 5.0)),
    ("tall-push-press", "22x46-mu0.4", box(0.22, 0.46, 3.0, 0.4)),
    ("one-hand-top", "own", None), ("one-hand-top", "26x46-mu0.9", box(0.26, 0.46, 2.5, 0.9)),
    ("one-hand-top", "29x50-mu0.85", box(0.29, 0.50, 3.5, 0.85)),
    ("lean-in-push-press", "own", None), ("lean-in-push-press", "campaign-1212-0004", *OBJ_1212_0004),
    ("lean-in-push-press", "campaign-1212-0035", *OBJ_1212_0035),
    ("lean-out-push-press", "own", None), ("lean-out-push-press", "campaign-1212-0188", *OBJ_1212_0188),
    ("lean-out-push-press", "campaign-7-2424", *OBJ_7_2424),
]


@pytest.mark.parametrize("strategy,case,target,scenario", [(c + (None,))[:4] for c in CASES],
                         ids=[f"{c[0]}-{c[1]}" for c in CASES])
def test_strategy_succeeds_in_closed_loop(strategy, case, target, scenario, tmp_path):
    (tmp_path / "target.json").write_text(json.dumps(target or own(strategy)))
    extra = []
    if scenario is not None:
        (tmp_path / "scenario.json").write_text(json.dumps(scenario))
        extra = ["--scenario", str(tmp_path / "scenario.json")]
    r = subprocess.run([sys.executable, "-m", "exemplar.run", str(LIB / json_name(strategy)),
                        str(tmp_path / "target.json"), *extra, "--out", str(tmp_path / "run"), "--no-plots"],
                       capture_output=True, text=True, timeout=300)
    assert (tmp_path / "run" / "result.json").exists(), r.stdout + r.stderr
    result = json.loads((tmp_path / "run" / "result.json").read_text())
    bad = {k: c for k, c in result["checks"].items() if not c["ok"]}
    assert r.returncode == 0 and result["success"], f"{strategy} on {case}: failed {bad}\n{r.stdout[-2000:]}"
