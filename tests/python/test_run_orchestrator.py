"""python -m exemplar.run: a target the planner finds infeasible is refused at
planning with exit 2 and the reason, and nothing is started (no LCM log, no
firmware output)."""
import subprocess
import sys


def test_infeasible_target_is_refused_at_planning(repo_root, tmp_path):
    out = tmp_path / "run"
    r = subprocess.run([sys.executable, "-m", "exemplar.run", str(repo_root / "data/demonstration.json"),
                        str(repo_root / "data/targets/box-flat-infeasible.json"), "--out", str(out)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2, r.stderr
    assert "ground role" in r.stderr.splitlines()[-1]
    assert not (out / "run.lcm").exists()
    assert not list(out.glob("exemplar-fw-*.log"))
    assert not (out / "plan.bin").exists()
