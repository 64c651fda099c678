"""A lockstep closed loop reproduces (issue 13): the same `python -m exemplar.run` command line
gives a byte-identical truth log (the simulator's own record of every physics step), the same
clock grants (the simulated times at which the host acted) and the same verdict and check values,
on a quiet machine and beside a CPU hog on every core; and `python -m exemplar.run.replay`
re-runs a finished run from its recorded inputs and reproduces it."""
from __future__ import annotations

import json
import subprocess
import sys

import pytest

from cpu_hog import cpu_hog

pytestmark = pytest.mark.slow  # three closed loops, ~30 s; the fast tier runs one per target


def run(repo_root, out, target="box-30x52"):
    r = subprocess.run([sys.executable, "-m", "exemplar.run", str(repo_root / "data/demonstration.json"),
                        str(repo_root / "data/targets" / f"{target}.json"), "--out", str(out), "--no-plots"],
                       capture_output=True, text=True, timeout=300)
    assert (out / "result.json").exists(), r.stderr[-1500:]
    return r, json.loads((out / "result.json").read_text())


def test_two_runs_one_beside_a_cpu_hog_and_a_replay_are_identical(repo_root, tmp_path):
    quiet, a = run(repo_root, tmp_path / "quiet")
    with cpu_hog() as n:
        loaded, b = run(repo_root, tmp_path / "hog")
    assert n >= 1
    ra, rb = a["reproducibility"], b["reproducibility"]
    assert ra["clocked"] and ra["truth_log"] == "truth.lcm"
    assert len(ra["clock_grants_ms"]) >= 4, "the host acted at stated simulated times"
    assert (tmp_path / "quiet" / "truth.lcm").read_bytes() == (tmp_path / "hog" / "truth.lcm").read_bytes()
    assert ra == rb
    assert a["success"] == b["success"] and a["checks"] == b["checks"] and a["measured"] == b["measured"]

    replay = subprocess.run([sys.executable, "-m", "exemplar.run.replay", str(tmp_path / "quiet")],
                            capture_output=True, text=True, timeout=300)
    assert replay.returncode == 0, replay.stdout + replay.stderr[-1500:]
    assert "REPRODUCED" in replay.stdout
    assert (tmp_path / "quiet" / "replay" / "truth.lcm").read_bytes() == (tmp_path / "quiet" / "truth.lcm").read_bytes()


def test_a_replay_reports_a_difference(repo_root, tmp_path):
    """The check can fail: a recorded truth log that is not what the inputs give is caught."""
    _, a = run(repo_root, tmp_path / "run")
    truth = tmp_path / "run" / "truth.lcm"
    data = bytearray(truth.read_bytes())
    data[-5] ^= 0x01  # one bit of the last truth message
    truth.write_bytes(bytes(data))
    replay = subprocess.run([sys.executable, "-m", "exemplar.run.replay", str(tmp_path / "run")],
                            capture_output=True, text=True, timeout=300)
    assert replay.returncode == 1, replay.stdout + replay.stderr[-800:]
    assert "DIFFERS truth log" in replay.stdout


def test_a_real_time_run_is_not_replayed(repo_root, tmp_path):
    out = tmp_path / "rt"
    out.mkdir()
    (out / "inputs.json").write_text(json.dumps({"argv": ["d.json", "t.json", "--realtime"]}))
    (out / "result.json").write_text("{}")
    (out / "truth.lcm").write_bytes(b"")
    r = subprocess.run([sys.executable, "-m", "exemplar.run.replay", str(out)], capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "real time" in r.stderr


def test_a_can_run_is_replayed_only_where_its_buses_are_and_only_if_clocked(tmp_path):
    """A CAN run replays inside tests/vcan/run.sh; elsewhere, and for a run whose host acted at
    wall-clock moments (no clock grants), the replay says why it cannot (exit 2)."""
    import os

    out = tmp_path / "can"
    out.mkdir()
    (out / "inputs.json").write_text(json.dumps({"argv": ["d.json", "t.json", "--transport", "can"]}))
    (out / "run.lcm").write_bytes(b"")
    env = {**os.environ, "EXEMPLAR_CAN_IF": ",".join(f"nocan{i}" for i in range(5))}
    for clocked, said in ((True, "not found: run inside `tests/vcan/run.sh"), (False, "without clock grants")):
        (out / "result.json").write_text(json.dumps({"reproducibility": {"clocked": clocked, "truth_log": "run.lcm"}}))
        r = subprocess.run([sys.executable, "-m", "exemplar.run.replay", str(out)], capture_output=True, text=True,
                           timeout=60, env=env)
        assert r.returncode == 2 and said in r.stderr, r.stderr
