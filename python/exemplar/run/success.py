"""Did the task succeed? The closed loop's criteria, measured from the
simulator's ground truth (issue 6):

- the box ends rotated by the target's tumble angle within 3 deg, at rest
  (angular speed < 0.05 rad/s) on its new face 1 s after the plan ends;
- no hand slips more than 1 cm along the box surface, or leaves it for more
  than 50 ms, while its contact is active;
- the sum of hand contact forces never exceeds 1/beta times the plan's largest;
- no joint torque at its limit for more than 20 ms;
- no firmware fault.

`evaluate` works on plain numpy arrays so it can be tested without processes;
`truth_arrays` turns a list of decoded sim_truth_t messages into them.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from exemplar.formats.geometry import quat_to_matrix  # noqa: F401 (also this module's name for it)


@dataclass
class Limits:
    angle_tol: float = math.radians(3.0)   # rad
    rest_speed: float = 0.05               # rad/s
    settle: float = 1.0                    # s after the plan's end
    slip: float = 0.01                     # m along the surface
    leave: float = 0.050                   # s out of contact while active
    torque_dwell: float = 0.020            # s at a torque limit
    torque_margin: float = 1e-3            # N m: "at the limit" means within this


@dataclass
class Check:
    name: str
    ok: bool
    value: float
    limit: float
    detail: str = ""

    def __post_init__(self):  # plain Python types, so the verdict serialises as JSON
        self.ok, self.value, self.limit = bool(self.ok), float(self.value), float(self.limit)

    def line(self) -> str:
        mark = "ok  " if self.ok else "FAIL"
        return f"{mark} {self.name:<22} {self.value:10.4g} (limit {self.limit:.4g}) {self.detail}"


@dataclass
class Verdict:
    checks: list[Check] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return bool(self.checks) and all(c.ok for c in self.checks)

    def as_dict(self) -> dict:
        return {"success": self.ok,
                "checks": {c.name: {"ok": c.ok, "value": c.value, "limit": c.limit, "detail": c.detail}
                           for c in self.checks}}

    def report(self) -> str:
        return "\n".join(c.line() for c in self.checks)


def truth_arrays(msgs) -> dict:
    """Stack decoded sim_truth_t messages (sorted by time) into arrays."""
    n = len(msgs)
    if n == 0:
        raise ValueError("no sim_truth_t messages in the log")
    nj = int(msgs[0].num_joints)
    if isinstance(msgs, np.ndarray):  # judge.read_log's record array: the same numbers, at once
        return {"t": msgs.utime.astype(float) * 1e-6, "theta": msgs.box_theta.astype(float),
                "omega": msgs.box_angular_velocity.astype(float), "box_pos": msgs.box_position.astype(float),
                "box_quat": msgs.box_quaternion.astype(float), "in_contact": msgs.hand_in_contact.astype(bool),
                "hand_force": msgs.hand_force.astype(float).reshape(n, 2, 3),
                "hand_point": msgs.hand_point.astype(float).reshape(n, 2, 3),
                "joint_torque": msgs.joint_torque[:, :nj].astype(float)}
    return {
        "t": np.array([m.utime for m in msgs], float) * 1e-6,
        "theta": np.array([m.box_theta for m in msgs], float),
        "omega": np.array([m.box_angular_velocity for m in msgs], float),
        "box_pos": np.array([m.box_position for m in msgs], float),
        "box_quat": np.array([m.box_quaternion for m in msgs], float),
        "in_contact": np.array([m.hand_in_contact for m in msgs], bool),
        "hand_force": np.array([m.hand_force for m in msgs], float).reshape(n, 2, 3),
        "hand_point": np.array([m.hand_point for m in msgs], float).reshape(n, 2, 3),
        "joint_torque": np.array([[m.joint_torque[j] for j in range(nj)] for m in msgs], float),
    }


def longest_run(mask: np.ndarray, t: np.ndarray) -> float:
    """Longest duration (s) over which `mask` stays true (samples at times t)."""
    best, start = 0.0, None
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 0.0
    for i, m in enumerate(mask):
        if m and start is None:
            start = i
        if (not m or i == len(mask) - 1) and start is not None:
            end = i if m else i - 1
            best = max(best, t[end] - t[start] + dt)
            start = None
    return best


def evaluate(truth: dict, *, t_start: float, t_end: float, tumble_angle: float,
             active: list[tuple[float, float]] | None, hands: list[int] | None,
             planned_force_peak: float, beta: float, effort: np.ndarray,
             fault_bits: np.ndarray, limits: Limits = Limits()) -> Verdict:
    """`active[c]` is contact c's active interval in plan time (s from t_start) and
    `hands[c]` its hand (0 right, 1 left); `planned_force_peak` the largest sum of
    planned hand force magnitudes (N); `effort` the joints' torque limits."""
    t = truth["t"]
    v = Verdict()

    # 1. Final angle and rest, 1 s after the plan ends.
    t_check = t_end + limits.settle
    if t[-1] < t_check - 1e-9:
        v.checks.append(Check("final angle", False, float("nan"), limits.angle_tol,
                              f"log ends at {t[-1]:.3f} s, before {t_check:.3f} s"))
    else:
        k = int(np.searchsorted(t, t_check))
        k = min(k, len(t) - 1)
        err = abs(truth["theta"][k] - tumble_angle)
        v.checks.append(Check("final angle", err <= limits.angle_tol, math.degrees(err),
                              math.degrees(limits.angle_tol), f"deg off {math.degrees(tumble_angle):.1f} deg"))
        speed = float(np.linalg.norm(truth["omega"][k]))
        v.checks.append(Check("at rest", speed < limits.rest_speed, speed, limits.rest_speed, "rad/s"))

    # 2. Slip and separation while each contact is active.
    worst_slip, worst_gap, who = 0.0, 0.0, ""
    R = quat_to_matrix(truth["box_quat"])
    for c, (on, off) in enumerate(active or []):
        h = hands[c]
        sel = (t >= t_start + on) & (t <= t_start + off)
        if not sel.any():
            continue
        gap = longest_run(~truth["in_contact"][sel, h], t[sel])
        touching = sel & truth["in_contact"][:, h]
        if touching.any():
            rel = truth["hand_point"][touching, h] - truth["box_pos"][touching]
            local = np.einsum("nji,nj->ni", R[touching], rel)  # box frame
            slip = float(np.max(np.linalg.norm(local - local[0], axis=1)))
        else:
            slip = float("inf")
        if slip > worst_slip:
            worst_slip, who = slip, f"contact {c}"
        worst_gap = max(worst_gap, gap)
    v.checks.append(Check("hand slip", worst_slip <= limits.slip, worst_slip, limits.slip, f"m {who}".strip()))
    v.checks.append(Check("hand left surface", worst_gap <= limits.leave, worst_gap, limits.leave, "s"))

    # 3. Contact forces within 1/beta of the plan's largest.
    total = np.linalg.norm(truth["hand_force"], axis=2).sum(axis=1)
    bound = planned_force_peak / beta
    v.checks.append(Check("force bound", float(total.max()) <= bound, float(total.max()), bound, "N"))

    # 4. Joint torques at their limits.
    at_limit = np.abs(truth["joint_torque"]) >= np.asarray(effort)[None, :] - limits.torque_margin
    dwell = max((longest_run(at_limit[:, j], t) for j in range(at_limit.shape[1])), default=0.0)
    v.checks.append(Check("torque at limit", dwell <= limits.torque_dwell, dwell, limits.torque_dwell, "s"))

    # 5. Firmware faults.
    faults = int(np.bitwise_or.reduce(np.asarray(fault_bits, dtype=np.int64))) if len(fault_bits) else 0
    v.checks.append(Check("firmware faults", faults == 0, float(faults), 0.0, f"bits 0x{faults:x}"))
    return v
