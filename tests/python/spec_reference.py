"""Independent reference implementation of docs/planar-regions.md.

Used only by the tests to cross-check `exemplar-plan`: it recomputes, from the
same PROBLEM dict, the example grasps' hulls (Eqs 1, 7), rho (Eq 8), d' (Eq 3),
F_max (Eq 4) and the beta LPs (Eqs 9-11, b free, min over pyramid edges and
over both example grasps). It shares no code with the C++ planner: hulls come
from scipy.spatial.ConvexHull, LPs from scipy.optimize.linprog, and d' is the
closed-form maximum of s.n over the task arc. Straightforward, not fast.
"""
import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linprog
from scipy.spatial import ConvexHull

INF = math.inf
VERTEX_MARGIN = 1e-6  # candidates closer than this (in u) to a vertex are excluded


class SpecError(ValueError):
    """Bad input or a grasp that cannot resist the task; `field` as the CLI names it."""

    def __init__(self, field, what):
        super().__init__(f"{field}: {what}")
        self.field = field


def cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


@dataclass
class Obj:
    vertices: np.ndarray  # (N, 2), counter-clockwise
    com: np.ndarray
    pivot: np.ndarray
    tumble: float         # Theta
    ell: float            # |com - pivot|

    def point(self, edge, u):
        a, b = self.vertices[edge], self.vertices[(edge + 1) % len(self.vertices)]
        return a + u * (b - a)

    def inward_normal(self, edge):
        a, b = self.vertices[edge], self.vertices[(edge + 1) % len(self.vertices)]
        e = (b - a) / np.linalg.norm(b - a)
        return np.array([-e[1], e[0]])

    def wrench(self, p, f):
        return np.array([f[0], f[1], cross(p - self.com, f) / self.ell])


def make_object(d, field):
    v = np.asarray(d["vertices"], float)
    n = len(v)
    nxt = np.roll(v, -1, axis=0)
    area2 = float(np.sum(v[:, 0] * nxt[:, 1] - nxt[:, 0] * v[:, 1]))
    if n < 3 or area2 <= 0:
        raise SpecError(f"{field}.vertices", "not counter-clockwise with positive area")
    for i in range(n):
        if cross(v[(i + 1) % n] - v[i], v[(i + 2) % n] - v[(i + 1) % n]) < 0:
            raise SpecError(f"{field}.vertices", "not convex")
    ymin = v[:, 1].min()
    tol = 1e-9 * max(1.0, float(np.abs(v).max()))
    on_ground = [i for i in range(n) if abs(v[i, 1] - ymin) <= tol]
    if not any((i + 1) % n in on_ground for i in on_ground):
        raise SpecError(f"{field}.vertices", "no horizontal bottom face")
    k = min(on_ground, key=lambda i: v[i, 0])  # pivot: the left end of the bottom face
    pivot = v[k]
    a, b = v[(k + 1) % n] - pivot, v[k - 1] - pivot
    interior = math.atan2(abs(cross(a, b)), float(np.dot(a, b)))
    if d.get("com") is not None:
        com = np.asarray(d["com"], float)
    else:  # area centroid
        c = v[:, 0] * nxt[:, 1] - nxt[:, 0] * v[:, 1]
        com = np.array([np.sum((v[:, 0] + nxt[:, 0]) * c), np.sum((v[:, 1] + nxt[:, 1]) * c)]) / (3 * area2)
    return Obj(v, com, pivot, math.pi - interior, float(np.linalg.norm(com - pivot)))


def pyramid(obj, p, normal, mu):
    """Wrenches of the friction-pyramid edges n + mu t, n - mu t (just n when mu = 0)."""
    t = np.array([-normal[1], normal[0]])
    forces = [normal] if mu == 0 else [normal + mu * t, normal - mu * t]
    return [obj.wrench(p, f) for f in forces]


def up(theta):
    return np.array([math.sin(theta), math.cos(theta)])


def task_max(nj, theta_max):
    """max over theta in [0, theta_max] of [sin, cos, 0].n  (exact)."""
    a, b = nj[0], nj[1]
    vals = [b, a * math.sin(theta_max) + b * math.cos(theta_max)]
    star = math.atan2(a, b)
    if 0.0 <= star <= theta_max:
        vals.append(math.hypot(a, b))
    return max(vals)


@dataclass
class Grasp:
    name: str
    wrenches: dict      # contact key -> list of pyramid-edge wrenches (example frame)
    n: np.ndarray       # (H, 3) outward unit facet normals
    d: np.ndarray       # (H,)
    dprime: np.ndarray  # (H,)
    fmax: float

    def rho(self, g):
        tol = 1e-7 * max(1.0, float(np.abs(g).max()))
        return np.nonzero(np.abs(self.n @ g - self.d) <= tol)[0]


def make_grasp(name, wrenches, theta_target):
    pts = np.vstack([np.zeros(3)] + [w for ws in wrenches.values() for w in ws])
    hull = ConvexHull(pts)
    n, d = hull.equations[:, :3], -hull.equations[:, 3]
    dprime = np.array([max(0.0, task_max(nj, theta_target)) for nj in n])
    if np.any((d <= 1e-9) & (dprime > 1e-9)):
        raise SpecError("example", f"{name} grasp cannot resist the task; split the demonstration")
    fmax = float(np.max(dprime[d > 1e-9] / d[d > 1e-9]))
    return Grasp(name, wrenches, n, d, dprime, fmax)


def contact_location(obj, c, k):
    """(edge, u) of example contact k: given directly, or projected from "point"."""
    if "point" in c:
        p = np.asarray(c["point"], float)
        best = None
        for e in range(len(obj.vertices)):
            a = obj.vertices[e]
            ab = obj.vertices[(e + 1) % len(obj.vertices)] - a
            u = min(1.0, max(0.0, float(np.dot(p - a, ab) / np.dot(ab, ab))))
            dist = float(np.linalg.norm(a + u * ab - p))
            if best is None or dist < best[0]:
                best = (dist, e, u)
        if best[0] > 1e-3:
            raise SpecError(f"example.contacts[{k}].point", "more than 1 mm from the surface")
        return best[1], best[2]
    return int(c["edge"]), float(c["u"])


class Problem:
    def __init__(self, d):
        self.example = make_object(d["example"]["object"], "example.object")
        self.target = make_object(d["target"], "target")
        self.mu_hand = float(d.get("mu_hand", 0.5))
        self.mu_ground = float(d.get("mu_ground", 6.0))
        self.beta = float(d.get("beta", 0.5))
        self.ground = bool(d.get("ground", True))
        ex = self.example
        self.names, hands = [], {}
        for k, c in enumerate(d["example"]["contacts"]):
            edge, u = contact_location(ex, c, k)
            self.names.append(c.get("name", f"c{k}"))
            hands[k] = pyramid(ex, ex.point(edge, u), ex.inward_normal(edge), self.mu_hand)
        th = self.target.tumble
        if self.ground:
            self.grasps = [
                make_grasp(label, {**hands, "ground": pyramid(ex, ex.pivot, up(angle), self.mu_ground)}, th)
                for label, angle in (("start", 0.0), ("end", ex.tumble))
            ]
        else:
            self.grasps = [make_grasp("grasp", hands, th)]

    def fmax(self):
        return {g.name: g.fmax for g in self.grasps}

    def candidate(self, edge, u):
        t = self.target
        return pyramid(t, t.point(edge, u), t.inward_normal(edge), self.mu_hand)

    def target_ground(self, grasp):
        angle = 0.0 if grasp.name == "start" else self.target.tumble
        return pyramid(self.target, self.target.pivot, up(angle), self.mu_ground)

    def hand_betas(self, edge, u):
        cand = self.candidate(edge, u)
        return [min(beta_il(g, gil, cand) for g in self.grasps for gil in g.wrenches[k])
                for k in range(len(self.names))]

    def ground_beta(self):
        if not self.ground:
            return None
        return min(beta_il(g, gil, self.target_ground(g)) for g in self.grasps for gil in g.wrenches["ground"])


def beta_il(grasp, g_il, cand):
    """Eqs 9-11: max b s.t. (sum_m a_m g'_m).n_j >= b d'_j / F_max (j in rho), sum a = 1, a >= 0."""
    rho = grasp.rho(g_il)
    if len(rho) == 0:
        return INF
    G = np.array(cand)                     # (M, 3)
    M = len(G)
    coef = G @ grasp.n[rho].T              # (M, |rho|): g'_m . n_j
    scaled = grasp.dprime[rho] / grasp.fmax
    # variables [a_1..a_M, b]; constraint rows: -sum_m a_m coef_mj + b scaled_j <= 0
    A_ub = np.hstack([-coef.T, scaled[:, None]])
    A_eq = np.array([[1.0] * M + [0.0]])
    bounds = [(0, None)] * M + [(None, None)]
    opts = {"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10}
    if np.all(scaled == 0):
        res = linprog(np.zeros(M + 1), A_ub=A_ub, b_ub=np.zeros(len(rho)), A_eq=A_eq, b_eq=[1.0],
                      bounds=bounds[:M] + [(0, 0)], method="highs", options=opts)
        return INF if res.status == 0 else -INF
    c = np.zeros(M + 1)
    c[-1] = -1.0
    res = linprog(c, A_ub=A_ub, b_ub=np.zeros(len(rho)), A_eq=A_eq, b_eq=[1.0],
                  bounds=bounds, method="highs", options=opts)
    if res.status == 2:
        return -INF
    if res.status == 3:
        return INF
    assert res.status == 0, res.message
    return -float(res.fun)


def load(d):
    """PROBLEM dict -> Problem (objects, example grasps, hulls, d', F_max)."""
    return Problem(d)


def hand_betas(problem, edge, u):
    return problem.hand_betas(edge, u)


def ground_beta(problem):
    return problem.ground_beta()
