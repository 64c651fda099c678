"""The closed loop's success criteria (python/exemplar/run/success.py) on synthetic
truth: a clean tumble passes, and each way to fail is caught by its own check."""
import math

import numpy as np
import pytest

from exemplar.run.success import Limits, evaluate, longest_run, quat_to_matrix


def clean_truth(T=3.0, settle=1.5, rate=1000):
    t = np.arange(0, T + settle, 1 / rate)
    s = np.clip(t / T, 0, 1)
    theta = math.pi / 2 * s ** 3 * (10 - 15 * s + 6 * s * s)
    n = len(t)
    # Box rotating about the world -x axis (the tumble axis), COM at the origin.
    quat = np.stack([np.cos(theta / 2), -np.sin(theta / 2), 0 * t, 0 * t], 1)
    R = quat_to_matrix(quat)
    local = np.array([[0.0, -0.15, 0.1], [0.0, 0.05, 0.22]])  # hand points in the box frame
    points = np.einsum("nij,hj->nhi", R, local)
    omega = np.zeros((n, 3))
    omega[:, 0] = -np.gradient(theta, t)
    return {
        "t": t, "theta": theta, "omega": omega, "box_pos": np.zeros((n, 3)), "box_quat": quat,
        "in_contact": np.ones((n, 2), bool), "hand_force": np.full((n, 2, 3), 5.0),
        "hand_point": points, "joint_torque": np.zeros((n, 17)),
    }


def run(truth, **kw):
    args = dict(t_start=0.0, t_end=3.0, tumble_angle=math.pi / 2, active=[(0.0, 2.1), (0.45, 3.0)],
                hands=[0, 1], planned_force_peak=40.0, beta=0.5, effort=np.full(17, 20.0),
                fault_bits=np.zeros(10, int))
    args.update(kw)
    return evaluate(truth, **args)


def test_clean_tumble_succeeds():
    v = run(clean_truth())
    assert v.ok, v.report()
    assert v.checks[0].value < 1e-6


def test_each_failure_is_caught_by_its_check():
    tr = clean_truth()
    tr["theta"] = tr["theta"] * 0.9
    assert not {c.name: c.ok for c in run(tr).checks}["final angle"]

    tr = clean_truth()
    tr["omega"][:, 0] = 0.2
    assert not {c.name: c.ok for c in run(tr).checks}["at rest"]

    tr = clean_truth()
    k = tr["t"] > 1.0
    tr["hand_point"][k, 0, 1] += 0.02  # 2 cm slide of the right hand (world y ~ along the face)
    checks = {c.name: c for c in run(tr).checks}
    assert not checks["hand slip"].ok and checks["hand slip"].value == pytest.approx(0.02, rel=0.05)

    tr = clean_truth()
    tr["in_contact"][1000:1080, 1] = False  # left hand away 80 ms while active
    assert not {c.name: c.ok for c in run(tr).checks}["hand left surface"]
    tr = clean_truth()
    tr["in_contact"][1000:1030, 1] = False  # 30 ms: tolerated
    assert {c.name: c.ok for c in run(tr).checks}["hand left surface"]

    tr = clean_truth()
    tr["hand_force"][2000] = 60.0
    assert not {c.name: c.ok for c in run(tr).checks}["force bound"]

    tr = clean_truth()
    tr["joint_torque"][500:530, 4] = 20.0  # 30 ms at the limit
    assert not {c.name: c.ok for c in run(tr).checks}["torque at limit"]

    v = run(clean_truth(), fault_bits=np.array([0, 0, 4, 4]))
    assert not {c.name: c.ok for c in v.checks}["firmware faults"]


def test_log_too_short_fails_clearly():
    tr = clean_truth(settle=0.5)
    c = run(tr).checks[0]
    assert not c.ok and "before" in c.detail


def test_longest_run():
    t = np.arange(10) * 0.001
    assert longest_run(np.array([0, 1, 1, 0, 1, 1, 1, 0, 0, 1], bool), t) == pytest.approx(0.003)
    assert longest_run(np.zeros(10, bool), t) == 0.0


def test_a_slowed_plan_is_judged_on_its_slowed_contact_windows(repo_root):
    """The judge's contact intervals follow the plan's time scale: the demonstration's own at 1,
    each time times 1.64 for a plan slowed that much (its press hand lands later)."""
    from exemplar.run.judge import judged_windows

    demo = repo_root / "data" / "demonstration.json"
    hands, plain = judged_windows({"time_scale": 1.0}, demo)
    assert hands == [0, 1] and plain == [(0.0, 2.1), (0.45, 3.0)]
    _, slowed = judged_windows({"time_scale": 1.64}, demo)
    assert slowed == pytest.approx([(0.0, 2.1 * 1.64), (0.45 * 1.64, 3.0 * 1.64)])
    assert judged_windows({}, demo)[1] == plain  # a summary from before time scaling
