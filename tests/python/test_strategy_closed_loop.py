"""Each strategy of the library (data/strategies/) plans and succeeds in closed loop
(real planner, firmware and simulator processes over LCM, judged by the seven success
checks from the simulator's truth) on its own demonstrated object and on two others.

12 closed loops of 4-8 s each: the slow tier."""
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


# (strategy, case, target): its own object and two others inside its coverage, none tuned on.
CASES = [
    ("push-press", "own", None), ("push-press", "30x52", box(0.30, 0.52, 5.4)),
    ("push-press", "40x40-mu0.7", box(0.40, 0.40, 6.0, 0.7)),
    ("flat-push-press", "own", None), ("flat-push-press", "44x30", box(0.44, 0.30, 6.0)),
    ("flat-push-press", "47x34-mu0.4", box(0.47, 0.34, 4.0, 0.4)),
    ("tall-push-press", "own", None), ("tall-push-press", "30x50", box(0.30, 0.50, 5.0)),
    ("tall-push-press", "22x46-mu0.4", box(0.22, 0.46, 3.0, 0.4)),
    ("one-hand-top", "own", None), ("one-hand-top", "26x46-mu0.9", box(0.26, 0.46, 2.5, 0.9)),
    ("one-hand-top", "29x50-mu0.85", box(0.29, 0.50, 3.5, 0.85)),
]


@pytest.mark.parametrize("strategy,case,target", CASES, ids=[f"{s}-{c}" for s, c, _ in CASES])
def test_strategy_succeeds_in_closed_loop(strategy, case, target, tmp_path):
    (tmp_path / "target.json").write_text(json.dumps(target or own(strategy)))
    r = subprocess.run([sys.executable, "-m", "exemplar.run", str(LIB / json_name(strategy)),
                        str(tmp_path / "target.json"), "--out", str(tmp_path / "run"), "--no-plots"],
                       capture_output=True, text=True, timeout=300)
    assert (tmp_path / "run" / "result.json").exists(), r.stdout + r.stderr
    result = json.loads((tmp_path / "run" / "result.json").read_text())
    bad = {k: c for k, c in result["checks"].items() if not c["ok"]}
    assert r.returncode == 0 and result["success"], f"{strategy} on {case}: failed {bad}\n{r.stdout[-2000:]}"
