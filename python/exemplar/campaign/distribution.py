"""The campaign's seeded distribution of objects and scenarios (docs/campaign.md
states it in words; this file is the definition).

draw(ranges, seed, i) -> the spec of object i of the campaign seeded `seed`: a
target (exemplar-target v1), a simulator scenario (exemplar-sim-scenario v1:
placement error and vision noise) and the object's features. Object i draws
from its own stream, numpy's default_rng(SeedSequence([seed, i])), so any one
object can be redrawn, and its run redone, alone; the objects of a larger
campaign with the same seed begin with those of the smaller one.

Order of the draws from that stream (part of the definition): kind, then the
shape (width, height and, for a polygon, its points; again until accepted),
mass, hand friction, placement (along, across, yaw), vision (latency, position
noise, angle noise), the simulator's noise seed.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

TARGET_FORMAT = "exemplar-target"
SCENARIO_FORMAT = "exemplar-sim-scenario"

# Polygon shape constants (docs/campaign.md, "Polygons").
OVERHANG = 0.10          # the left face leans out past the pivot, or in, by up to this fraction of the width
BOTTOM_CUT = 0.25        # the bottom's right end is cut back by up to this fraction of the bottom
MIN_EDGE_M = 0.03        # rejection: an edge shorter than this (m)
MIN_TURN_DEG = 5.0       # rejection: a vertex turning less than this (nearly collinear neighbours)
MAX_PIVOT_COM_DEG = 85.0  # rejection: the centre of mass must lie this far right of the pivot ...
MIN_PASS_DEG = 5.0       # ... and pass over it at least this far before the landing face lands
MAX_TRIES = 1000


@dataclasses.dataclass(frozen=True)
class Ranges:
    """The distribution's parameters; each is a command-line flag (cli.py) with this default."""
    width_m: tuple = (0.22, 0.47)        # x extent of the profile
    height_m: tuple = (0.30, 0.62)       # y extent
    mass_kg: tuple = (2.0, 9.0)
    depth_m: float = 0.30
    box_fraction: float = 0.5            # the rest are convex polygons with a flat bottom
    mu_hand: tuple = (0.3, 0.9)
    default_mu_fraction: float = 0.25    # objects without mu_hand: the demonstration's default
    offset_along_m: float = 0.08         # placement error, uniform in +-this
    offset_across_m: float = 0.08
    yaw_deg: float = 10.0
    vision_rate_hz: float = 60.0
    vision_latency_s: float = 0.020      # uniform in [0, this]
    vision_position_noise_m: float = 0.001  # standard deviation, uniform in [0, this]
    vision_angle_noise_deg: float = 0.5     # standard deviation, uniform in [0, this]

    def check(self) -> None:
        """ValueError naming the parameter when a range is empty or out of bounds."""
        for name in ("width_m", "height_m", "mass_kg", "mu_hand"):
            lo, hi = getattr(self, name)
            if not (0 < lo <= hi and math.isfinite(hi)):
                raise ValueError(f"{name}: need 0 < min <= max, got {lo} {hi}")
        for name in ("box_fraction", "default_mu_fraction"):
            if not 0 <= getattr(self, name) <= 1:
                raise ValueError(f"{name}: need a fraction in [0, 1], got {getattr(self, name)}")
        for name in ("depth_m", "vision_rate_hz"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name}: need > 0, got {getattr(self, name)}")
        for name in ("offset_along_m", "offset_across_m", "yaw_deg", "vision_latency_s",
                     "vision_position_noise_m", "vision_angle_noise_deg"):
            if not 0 <= getattr(self, name) < math.inf:
                raise ValueError(f"{name}: need >= 0, got {getattr(self, name)}")

    def to_dict(self) -> dict:
        return {k: list(v) if isinstance(v, tuple) else v for k, v in dataclasses.asdict(self).items()}

    @classmethod
    def from_dict(cls, d: dict) -> "Ranges":
        return cls(**{k: tuple(v) if isinstance(v, list) else v for k, v in d.items()})


def rng_of(seed: int, i: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence([int(seed), int(i)]))


# ----------------------------------------------------------------------------- geometry

def hull(points) -> list:
    """Convex hull, counter-clockwise, no collinear points (Andrew's monotone chain)."""
    pts = sorted(set(map(tuple, points)))

    def half(seq):
        out = []
        for p in seq:
            while len(out) >= 2 and cross(out[-2], out[-1], p) <= 0:
                out.pop()
            out.append(p)
        return out

    lower, upper = half(pts), half(reversed(pts))
    return lower[:-1] + upper[:-1]


def cross(o, a, b) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def centroid(v) -> tuple:
    """Area centroid of a simple polygon (uniform density: the planner's default COM)."""
    a = cx = cy = 0.0
    for k in range(len(v)):
        (x0, y0), (x1, y1) = v[k], v[(k + 1) % len(v)]
        c = x0 * y1 - x1 * y0
        a += c
        cx += (x0 + x1) * c
        cy += (y0 + y1) * c
    return cx / (3 * a), cy / (3 * a)


def shape_features(v) -> dict:
    """Pivot-to-COM angle and tumble angle (the planner's: pivot = vertex 0 at (0, 0), the
    left end of the bottom face), extents, aspect ratio."""
    cx, cy = centroid(v)
    xs, ys = [p[0] for p in v], [p[1] for p in v]
    ex, ey = v[0][0] - v[-1][0], v[0][1] - v[-1][1]  # the face that lands, into the pivot
    tumble = math.degrees(math.atan2(-ey, ex))        # exterior angle between it and the bottom (1, 0)
    w, h = max(xs) - min(xs), max(ys) - min(ys)
    return {"width_m": round(w, 4), "height_m": round(h, 4), "aspect": round(h / w, 4),
            "pivot_com_deg": round(math.degrees(math.atan2(cy, cx)), 3), "tumble_deg": round(tumble, 3),
            "com_m": [round(cx, 4), round(cy, 4)], "vertex_count": len(v)}


def rejection(v) -> str | None:
    """Why a polygon is degenerate (docs/campaign.md), or None."""
    n = len(v)
    for k in range(n):
        a, b, c = v[k], v[(k + 1) % n], v[(k + 2) % n]
        if math.dist(a, b) < MIN_EDGE_M:
            return f"edge {k} shorter than {MIN_EDGE_M} m"
        e0, e1 = (b[0] - a[0], b[1] - a[1]), (c[0] - b[0], c[1] - b[1])
        turn = math.degrees(math.atan2(e0[0] * e1[1] - e0[1] * e1[0], e0[0] * e1[0] + e0[1] * e1[1]))
        if turn < MIN_TURN_DEG:
            return f"vertex {(k + 1) % n} turns {turn:.2f} deg (< {MIN_TURN_DEG})"
    f = shape_features(v)
    if f["pivot_com_deg"] > MAX_PIVOT_COM_DEG:
        return f"centre of mass {f['pivot_com_deg']} deg from the bottom, not right of the pivot"
    if f["pivot_com_deg"] + f["tumble_deg"] < 90 + MIN_PASS_DEG:
        return "the centre of mass does not pass over the pivot within the tumble"
    return None


def polygon(rng: np.random.Generator, w: float, h: float) -> list:
    """A convex polygon with a horizontal bottom face from (0, 0), exactly w x h: the hull of
    the bottom edge and one point on each other side of its bounding box (the left side's
    leaning, with probability 1/2, up to OVERHANG of the width out or in) and, each with
    probability 1/2, one in each top corner."""
    lean = rng.uniform(-OVERHANG, OVERHANG) * w if rng.random() < 0.5 else 0.0  # > 0: the left face leans out
    xl = 0.0 - lean                 # the left side's point; the pivot is (0, 0)
    x0 = min(0.0, xl)
    x1 = x0 + w
    b = x1 * (1 - rng.uniform(0, BOTTOM_CUT))
    pts = [(0.0, 0.0), (b, 0.0),
           (xl, rng.uniform(0.35, 1.0) * h),                      # left side
           (rng.uniform(x0 + 0.1 * w, x1 - 0.1 * w), h),          # top
           (x1, rng.uniform(0.1, 0.9) * h)]                       # right side
    if rng.random() < 0.5:
        pts.append((rng.uniform(xl, xl + 0.3 * w), rng.uniform(0.7, 1.0) * h))
    if rng.random() < 0.5:
        pts.append((rng.uniform(x1 - 0.3 * w, x1), rng.uniform(0.7, 1.0) * h))
    pts = [(round(float(x), 4), round(float(y), 4)) for x, y in pts]
    v = hull(pts)
    k = v.index((0.0, 0.0))
    return [list(p) for p in v[k:] + v[:k]]


def box(w: float, h: float) -> list:
    w, h = round(float(w), 4), round(float(h), 4)
    return [[0.0, 0.0], [w, 0.0], [w, h], [0.0, h]]


# ----------------------------------------------------------------------------- the draw

def draw(ranges: Ranges, seed: int, i: int) -> dict:
    """The spec of object i: {"id", "index", "seed", "target", "scenario", "features"}."""
    rng = rng_of(seed, i)
    kind = "box" if rng.random() < ranges.box_fraction else "polygon"
    rejected = 0
    for _ in range(MAX_TRIES):
        w, h = rng.uniform(*ranges.width_m), rng.uniform(*ranges.height_m)
        v = box(w, h) if kind == "box" else polygon(rng, w, h)
        if rejection(v) is None:
            break
        rejected += 1
    else:
        raise ValueError(f"object {i}: no acceptable {kind} in {MAX_TRIES} draws (ranges too narrow?)")
    mass = round(float(rng.uniform(*ranges.mass_kg)), 3)
    mu = None if rng.random() < ranges.default_mu_fraction else round(float(rng.uniform(*ranges.mu_hand)), 3)
    along = round(float(rng.uniform(-1, 1) * ranges.offset_along_m), 5)
    across = round(float(rng.uniform(-1, 1) * ranges.offset_across_m), 5)
    yaw = round(float(rng.uniform(-1, 1) * math.radians(ranges.yaw_deg)), 5)
    latency = round(float(rng.uniform(0, ranges.vision_latency_s)), 4)
    pos_noise = round(float(rng.uniform(0, ranges.vision_position_noise_m)), 6)
    ang_noise = round(float(rng.uniform(0, math.radians(ranges.vision_angle_noise_deg))), 6)
    sim_seed = int(rng.integers(0, 2**31 - 1))

    feats = shape_features(v)
    ident = f"obj-{i:04d}"
    what = (f"{kind} {feats['width_m']:.3f} x {feats['height_m']:.3f} m, {len(v)} vertices, {mass} kg, "
            f"mu_hand {'default' if mu is None else mu}, pivot-to-COM {feats['pivot_com_deg']:.1f} deg")
    target = {"format": TARGET_FORMAT, "version": 1,
              "description": f"campaign seed {seed} object {i}: {what}",
              "object": {"vertices": v, "mass": mass, "depth": ranges.depth_m}}
    if mu is not None:
        target["mu_hand"] = mu
    scenario = {"format": SCENARIO_FORMAT, "version": 1, "seed": sim_seed,
                "description": (f"box {along * 100:+.2f} cm along, {across * 100:+.2f} cm across, yaw "
                                f"{math.degrees(yaw):+.2f} deg; vision {pos_noise * 1000:.2f} mm / "
                                f"{math.degrees(ang_noise):.2f} deg, {latency * 1000:.1f} ms latency"),
                "box": {"offset_along": along, "offset_across": across, "yaw": yaw},
                "vision": {"rate": ranges.vision_rate_hz, "latency": latency, "position_noise": pos_noise,
                           "angle_noise": ang_noise}}
    feats.update(kind=kind, mass_kg=mass, mu_hand=mu, offset_along_m=along, offset_across_m=across,
                 yaw_deg=round(math.degrees(yaw), 3), vision_latency_s=latency, vision_position_noise_m=pos_noise,
                 vision_angle_noise_deg=round(math.degrees(ang_noise), 4), rejected_shapes=rejected)
    return {"id": ident, "index": i, "seed": int(seed), "target": target, "scenario": scenario, "features": feats}
