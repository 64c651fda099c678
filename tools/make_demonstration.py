#!/usr/bin/env python3
"""Write Exemplar's canonical demonstration (data/demonstration.json) and the example targets.

The demonstration is the paper's tumbling example (Pollard & Hodgins, Fig 3 top,
Figs 5 and 8): a 0.32 m x 0.44 m, 4.5 kg box tumbled 90 degrees to the left
about the left end of its bottom face in 3 s, sampled at 120 Hz, with a
right-hand push on the right face and a left-hand press on the top. It is
synthesised, noise-free, from a closed-form orientation profile (below), not
captured; the format is documented in docs/demonstration-format.md.

Orientation profile. With tau = t/T and Theta the tumble angle (pi/2),

    s(x)     = 10 x^3 - 15 x^4 + 6 x^5           (minimum-jerk blend, 0 -> 1)
    w(tau)   = (1 - a) tau + a tau^2              (monotone time warp, |a| < 1)
    theta(t) = Theta s(w(t/T))

s has zero first and second derivatives at 0 and 1, so theta has zero velocity
and zero acceleration at both ends and is C-infinity in between; w' > 0, so
theta is strictly increasing inside (0, T). The warp parameter a is solved so
the critical point (centre of mass straight above the pivot, theta_c =
pi/2 - atan(h/w), 36.03 deg for this box) is crossed at --critical-fraction of
T (default 0.5): w(f) = s^-1(theta_c / Theta) gives a = (f - s^-1(...)) / (f - f^2).
a > 0 slows the approach to the critical point and quickens the settle after
it, as a human does.

A strategy of the library may instead be performed on a given convex polygon (Strategy.vertices,
pivot (0, 0), bottom face along +x): Theta is then that polygon's tumble angle (the exterior angle
at the pivot) and theta_c = pi/2 - atan2(c_y, c_x) with c its centroid.

The same run also writes the example TARGET objects into data/targets/
(or --targets-dir), one JSON per object.

    tools/make_demonstration.py                 # rewrite data/demonstration.json and data/targets/
    tools/make_demonstration.py -o /tmp/d.json --no-targets

The output is deterministic: same arguments, same bytes.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
FORMAT = "exemplar-demonstration"
TARGET_FORMAT = "exemplar-target"
VERSION = 1
DIGITS = 10  # decimals kept for times and angles (1e-10 rad, far below any capture's resolution)

# The demonstrated object and its contacts (the paper's example).
BOX_W, BOX_H = 0.32, 0.44
MASS = 4.5
DEPTH = 0.30
MU_HAND = 0.5
MU_GROUND = 6.0


# ----------------------------------------------------------------------------- profile

def min_jerk(x: float) -> float:
    """The minimum-jerk blend s(x) = 10x^3 - 15x^4 + 6x^5 on [0, 1]."""
    return x * x * x * (10.0 + x * (-15.0 + 6.0 * x))


def min_jerk_inverse(y: float) -> float:
    """x in [0, 1] with min_jerk(x) = y (bisection; min_jerk is strictly increasing)."""
    lo, hi = 0.0, 1.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if min_jerk(mid) < y:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def warp_parameter(critical_fraction: float, critical_angle: float, tumble: float) -> float:
    """a such that theta(critical_fraction * T) = critical_angle."""
    f = critical_fraction
    x = min_jerk_inverse(critical_angle / tumble)
    return (f - x) / (f - f * f)


def theta_profile(t: float, duration: float, tumble: float, a: float) -> float:
    tau = min(max(t / duration, 0.0), 1.0)
    return tumble * min_jerk((1.0 - a) * tau + a * tau * tau)


# ----------------------------------------------------------------------------- objects

def box(w: float, h: float) -> list:
    return [[0.0, 0.0], [w, 0.0], [w, h], [0.0, h]]


def tumble_angle(vertices: list) -> float:
    """The exterior angle at the pivot, vertex 0 at (0, 0) (docs: the rotation after which the
    face before the pivot lands; pi/2 for a box)."""
    (xp, yp), (xa, ya), (xb, yb) = vertices[-1], vertices[0], vertices[1]
    if (xa, ya) != (0.0, 0.0) or ya != yb or not xb > xa or min(y for _, y in vertices) < 0.0:
        raise ValueError("a strategy's polygon starts with its pivot (0, 0) and the bottom face along +x")
    e_in, e_out = (xa - xp, ya - yp), (xb - xa, yb - ya)
    return math.atan2(e_in[0] * e_out[1] - e_in[1] * e_out[0], e_in[0] * e_out[0] + e_in[1] * e_out[1])


def centroid(vertices: list) -> list:
    a = cx = cy = 0.0
    n = len(vertices)
    for i in range(n):
        x0, y0 = vertices[i]
        x1, y1 = vertices[(i + 1) % n]
        c = x0 * y1 - x1 * y0
        a += c
        cx += (x0 + x1) * c
        cy += (y0 + y1) * c
    return [cx / (3.0 * a), cy / (3.0 * a)]


def r(x: float, digits: int = DIGITS) -> float:
    """Round for the file; -0.0 becomes 0.0 so the text is stable."""
    v = round(float(x), digits)
    return 0.0 if v == 0.0 else v


@dataclasses.dataclass(frozen=True)
class Contact:
    """One demonstrated hand contact: `u` along edge `edge`, active from start to end (fractions of T)."""
    name: str
    hand: str
    edge: int
    u: float
    lateral: float
    start: float
    end: float


@dataclasses.dataclass(frozen=True)
class Strategy:
    """One demonstration: the object it was performed on, its timing and its hand contacts.

    `header` and `contacts_text` are the description's own sentences (format fields: {T}, and
    {start_<name>} / {end_<name>} in s); the profile and capture sentences are shared."""
    name: str
    header: str
    contacts_text: str
    width: float
    height: float
    mass: float
    depth: float
    mu_hand: float
    contacts: tuple
    duration: float = 3.0
    critical_fraction: float = 0.5
    # A convex polygon (counter-clockwise, bottom face from the pivot (0, 0) along +x) to perform the
    # strategy on instead of the width x height box; its tumble angle and centre of mass then set the
    # trajectory's end angle and critical point.
    vertices: tuple = None

    def polygon(self) -> list:
        return box(self.width, self.height) if self.vertices is None else [list(p) for p in self.vertices]


CAPTURE_TEXT = (
    "A real capture is processed into the same "
    "fields: the box markers give the box pose per frame (rigid fit to the markers' rest "
    "layout), theta is its rotation about the pivot edge projected on the tumble plane, "
    "zero-phase low-pass filtered and trimmed to the motion; each hand's markers, expressed in "
    "the box frame, give a contact while they stay within a few millimetres of a face, its "
    "point (median over the contact, projected on the face) as edge/u and lateral offset, and "
    "its active interval."
)

# The paper's example (Fig 3 top): the canonical demonstration, data/demonstration.json.
CANONICAL = Strategy(
    name="push-press",
    header=("Canonical tumbling demonstration for Exemplar, after Pollard & Hodgins, 'Generalizing "
            "Demonstrated Manipulation Tasks' (Fig 3 top): a 0.32 m wide x 0.44 m high, 4.5 kg box, "
            "0.30 m deep, tumbled 90 deg counter-clockwise (to the left) about the left end of its "
            "bottom face. "),
    contacts_text=("Contacts: the right hand pushes on the right "
                   "face at 0.8 of its height from 0 to {end_push:g} s, the left hand presses on the top at "
                   "x = 0.24 m from {start_press:g} s to the end. "),
    width=BOX_W, height=BOX_H, mass=MASS, depth=DEPTH, mu_hand=MU_HAND,
    contacts=(Contact("push", "right", 1, 0.8, -0.06, 0.0, 0.7),
              Contact("press", "left", 2, 0.25, 0.06, 0.15, 1.0)),
)


def demonstration(duration: float, rate: float, critical_fraction: float, spec: Strategy = CANONICAL) -> dict:
    """The demonstration file of `spec`, performed in `duration` s, sampled at `rate` Hz."""
    vertices = spec.polygon()
    com = centroid(vertices)
    if spec.vertices is None:
        tumble = math.pi / 2.0
        critical = math.pi / 2.0 - math.atan2(spec.height, spec.width)
    else:
        tumble = tumble_angle(vertices)
        critical = math.pi / 2.0 - math.atan2(com[1], com[0])
        if not 0.0 < critical < tumble:
            raise ValueError(f"strategy {spec.name}: the centre of mass does not pass over the pivot "
                             f"within the tumble ({math.degrees(tumble):.2f} deg)")
    a = warp_parameter(critical_fraction, critical, tumble)
    if not abs(a) < 1.0:
        raise ValueError(f"--critical-fraction {critical_fraction}: needs a time warp a = {a:.3f}, "
                         "outside (-1, 1) where the profile stays monotone")
    n = int(round(duration * rate))
    if abs(n - duration * rate) > 1e-9:
        raise ValueError(f"--duration-s {duration} is not a whole number of samples at {rate} Hz")
    t = [k / rate for k in range(n + 1)]
    theta = [theta_profile(tk, duration, tumble, a) for tk in t]
    theta[-1] = tumble  # exact end value
    times = {}
    for c in spec.contacts:
        times[f"start_{c.name}"] = r(c.start * duration)
        times[f"end_{c.name}"] = r(c.end * duration)
    description = (
        spec.header
        + "SYNTHESISED, noise-free, by tools/make_demonstration.py: "
        + ("theta(t) = (pi/2) s(w(t/T)), " if spec.vertices is None else
           f"theta(t) = Theta s(w(t/T)), Theta = {math.degrees(tumble):.2f} deg (the polygon's tumble angle), ")
        + f"s(x) = 10x^3 - 15x^4 + 6x^5, w(x) = (1-a)x + a x^2, "
        f"T = {duration:g} s, a = {a:.6f}, so the centre of mass passes over the pivot "
        f"(theta = {math.degrees(critical):.2f} deg) at t = {critical_fraction * duration:g} s; "
        "zero velocity and acceleration at both ends. "
        + spec.contacts_text.format(T=duration, **times)
        + CAPTURE_TEXT
    )
    return {
        "format": FORMAT,
        "version": VERSION,
        "description": description,
        "object": {
            "vertices": [[r(x), r(y)] for x, y in vertices] if spec.vertices is not None else vertices,
            "com": [r(com[0]), r(com[1])],
            "mass": spec.mass,
            "depth": spec.depth,
        },
        "capture_rate": float(rate),
        "trajectory": {
            "t": [r(x) for x in t],
            "theta": [r(x) for x in theta],
        },
        "contacts": [
            {"name": c.name, "hand": c.hand, "edge": c.edge, "u": c.u, "lateral": c.lateral,
             "active": [times[f"start_{c.name}"], times[f"end_{c.name}"]]}
            for c in spec.contacts
        ],
        "mu_hand": spec.mu_hand,
        "mu_ground": MU_GROUND,
    }


# The strategy library (data/strategies/, docs/strategy-library.md): demonstrations that differ the
# way the subjects of the paper's Fig 2 do, each performed on its own object, so that together they
# cover the objects the robot can tumble. The canonical one is the first; the others are written into
# the library folder beside library.json. Bands below: the pivot-to-COM angles whose region stage is
# feasible at beta 0.5 (exemplar-plan sweep --vary aspect, mu_hand 0.3 .. 0.9); for the two leaning
# ones, the tumble angles at their own pivot-to-COM angle (data/strategies/README.md tables both).
LIBRARY = (
    CANONICAL,  # far face high + top: 43-59 deg at mu 0.3, 40-61 deg at mu 0.9
    Strategy(
        name="flat-push-press",
        header=("Strategy 'flat-push-press' of Exemplar's library: a flat 0.46 m wide x 0.30 m high, 5 kg box, "
                "0.30 m deep, tumbled 90 deg counter-clockwise (to the left) about the left end of its bottom "
                "face. The centre of mass passes over the pivot late (57 deg), so the push lasts longer and the "
                "press starts later than in the canonical demonstration. "),
        contacts_text=("Contacts: the right hand pushes on the right face at 0.7 of its height from 0 to "
                       "{end_push:g} s, the left hand presses on the top at x = 0.276 m from {start_press:g} s "
                       "to the end. "),
        width=0.46, height=0.30, mass=5.0, depth=0.30, mu_hand=0.5,
        contacts=(Contact("push", "right", 1, 0.7, -0.06, 0.0, 0.8),
                  Contact("press", "left", 2, 0.4, 0.06, 0.35, 1.0)),
        duration=3.5, critical_fraction=0.6),
    Strategy(
        name="tall-push-press",
        header=("Strategy 'tall-push-press' of Exemplar's library: a tall 0.24 m wide x 0.50 m high, 4 kg box, "
                "0.30 m deep, tumbled 90 deg counter-clockwise (to the left) about the left end of its bottom "
                "face. The centre of mass passes over the pivot early (25.6 deg), so the push is short and the "
                "press on the top, from a quarter of the motion on, carries most of it. "),
        contacts_text=("Contacts: the right hand pushes on the right face at 0.7 of its height from 0 to "
                       "{end_push:g} s, the left hand presses on the top at x = 0.18 m from {start_press:g} s "
                       "to the end. "),
        width=0.24, height=0.50, mass=4.0, depth=0.30, mu_hand=0.5,
        contacts=(Contact("push", "right", 1, 0.7, -0.06, 0.0, 0.55),
                  # The press from 0.25 T, not 0.1 T: its plan window then opens 0.65 s in, time enough for
                  # the hand to land slowly (planner/src/standoff.hpp). From 0.1 T the squeezed approach met
                  # the box at 0.1-0.2 m/s (over the force bound in 4 of 22 campaign runs, seed 1212); from
                  # 0.25 T 15 of those 22 succeeded (14 before), 3 failed (8), 4 were refused (0).
                  Contact("press", "left", 2, 0.25, 0.06, 0.25, 1.0)),
        duration=3.0, critical_fraction=0.4),
    Strategy(
        name="one-hand-top",
        header=("Strategy 'one-hand-top' of Exemplar's library: a 0.28 m wide x 0.50 m high, 3 kg box, 0.30 m "
                "deep, with a grippy surface (mu_hand 0.9), tumbled 90 deg counter-clockwise (to the left) about "
                "the left end of its bottom face with ONE hand on its top face: friction drags it over, and the "
                "same contact holds it back once the centre of mass has passed the pivot. "),
        contacts_text="Contacts: the left hand presses on the top at x = 0.196 m from 0 to the end. ",
        width=0.28, height=0.50, mass=3.0, depth=0.30, mu_hand=0.9,
        contacts=(Contact("press", "left", 2, 0.3, 0.06, 0.0, 1.0),),
        duration=3.0, critical_fraction=0.5),
    # The ground role compares the target's ground cone at the end of ITS tumble with the example's at
    # the end of the example's, so a strategy demonstrated on a box (tumble 90 deg) serves tumble
    # angles of about 84-96 deg only; these two are the canonical contacts and timing performed on
    # objects whose landing face leans in (tumble 99 deg: 91-102 deg at pivot-to-COM 42.5 deg,
    # mu_hand 0.5) and out (84 deg: 76-87 deg at 57.5 deg).
    Strategy(
        name="lean-in-push-press",
        header=("Strategy 'lean-in-push-press' of Exemplar's library: a 0.38 m wide x 0.38 m high, 5 kg "
                "trapezoidal prism, 0.30 m deep, whose left face leans in (its top-left corner is 0.0602 m "
                "right of the pivot), tumbled 99 deg counter-clockwise (to the left) about the left end of its "
                "bottom face until that face lands. "),
        contacts_text=("Contacts: the right hand pushes on the right face at 0.8 of its height from 0 to "
                       "{end_push:g} s, the left hand presses on the top at x = 0.300 m from {start_press:g} s "
                       "to the end. "),
        width=0.38, height=0.38, mass=5.0, depth=0.30, mu_hand=0.5,
        contacts=CANONICAL.contacts,  # the canonical contacts and timing on a leaning object
        duration=3.0, critical_fraction=0.5,
        vertices=((0.0, 0.0), (0.38, 0.0), (0.38, 0.38), (0.0602, 0.38))),
    Strategy(
        name="lean-out-push-press",
        header=("Strategy 'lean-out-push-press' of Exemplar's library: a trapezoidal prism 0.32 m wide at its "
                "bottom, 0.44 m high, 4.5 kg, 0.30 m deep, whose left face leans out (its top-left corner is "
                "0.0462 m left of the pivot), tumbled 84 deg counter-clockwise (to the left) about the left end "
                "of its bottom face until that face lands. "),
        contacts_text=("Contacts: the right hand pushes on the right face at 0.8 of its height from 0 to "
                       "{end_push:g} s, the left hand presses on the top at x = 0.228 m from {start_press:g} s "
                       "to the end. "),
        width=0.32, height=0.44, mass=4.5, depth=0.30, mu_hand=0.5,
        contacts=CANONICAL.contacts,  # the canonical contacts and timing on a leaning object
        duration=3.0, critical_fraction=0.5,
        vertices=((0.0, 0.0), (0.32, 0.0), (0.32, 0.44), (-0.0462, 0.44))),
)
LIBRARY_FORMAT = "exemplar-library"


def library(demo_path: pathlib.Path, folder: pathlib.Path, rate: float) -> dict:
    """library.json for `folder`; the canonical strategy points at `demo_path`, the others are files in `folder`."""
    entries = []
    for spec in LIBRARY:
        path = demo_path if spec is CANONICAL else folder / f"{spec.name}.json"
        entries.append({"name": spec.name,
                        "demonstration": os.path.relpath(path, folder),
                        "description": spec.header.strip()})
    return {"format": LIBRARY_FORMAT, "version": VERSION,
            "description": ("Exemplar's strategy library (docs/strategy-library.md): demonstrations that place the "
                            "hands differently, each on its own object; the planner plans with each and uses the "
                            "best. Written by tools/make_demonstration.py."),
            # One friction for a target that gives none, whichever strategy plans it: the
            # canonical demonstration's (docs/strategy-library.md).
            "target_mu_hand": CANONICAL.mu_hand,
            "strategies": entries}


def pentagon() -> list:
    """A convex, irregular 'house' pentagon: horizontal bottom face, left face leaning in (tumble 95.7 deg)."""
    return [[0.0, 0.0], [0.32, 0.0], [0.36, 0.22], [0.18, 0.44], [0.03, 0.30]]


TARGETS = {
    "box-30x52": ("The Fig 3 / Fig 8 target: a taller, narrower box (0.30 x 0.52 m).",
                  box(0.30, 0.52), None, 5.4, 0.30),
    "box-tall": ("A taller box (0.30 x 0.50 m): the centre of mass passes over the pivot early (31.0 deg); "
                 "its pivot-to-COM angle, 59.0 deg, is near the top of the range this demonstration "
                 "generalises to at beta 0.5 (about 43-60 deg, Fig 8).",
                 box(0.30, 0.50), None, 5.0, 0.30),
    "box-wide": ("A wider, squat box (0.40 x 0.40 m): the critical point comes late (45 deg) and the push "
                 "must lift more weight; pivot-to-COM angle 45 deg, near the bottom of the range.",
                 box(0.40, 0.40), None, 6.0, 0.30),
    "box-flat-infeasible": ("A flat box (0.60 x 0.346 m, pivot-to-COM angle 30 deg): outside the range this "
                            "demonstration generalises to at beta 0.5 (about 43-60 deg, Fig 8). The planner "
                            "must refuse it: the target's ground contact cannot play the example's ground role.",
                            box(0.60, round(0.60 * math.tan(math.radians(30)), 4)), None, 5.0, 0.30),
    "prism-pentagon": ("A pentagonal prism (irregular 'house' profile) with a horizontal bottom face; its left "
                       "face leans in, so it tumbles 95.7 deg before that face lands.",
                       pentagon(), None, 5.0, 0.30),
    "box-heavy": ("The demonstrated box geometry (0.32 x 0.44 m) at twice the mass (9 kg), uniformly filled "
                  "(the centre of mass is given explicitly, at the centroid).",
                  box(0.32, 0.44), [0.16, 0.22], 9.0, 0.30),
    "box-example": ("The demonstrated box itself (0.32 x 0.44 m, 4.5 kg, 0.30 m deep): the plan reproduces the "
                    "demonstration on its own object.",
                    box(0.32, 0.44), None, 4.5, 0.30),
    "box-slippery-hands": ("The demonstrated box (0.32 x 0.44 m, 4.5 kg) with lower hand friction, mu_hand 0.35 "
                           "instead of the demonstration's 0.5 (a smoother surface); the planner and the simulator "
                           "both take it from here. (On the slimmer 0.30 x 0.52 m box, mu_hand 0.35 fails the "
                           "spec's ground role: beta -inf.)",
                           box(0.32, 0.44), None, 4.5, 0.30),
}
# Targets whose surface friction differs from the demonstration's.
TARGET_MU_HAND = {"box-slippery-hands": 0.35}


def target(name: str) -> dict:
    description, vertices, com, mass, depth = TARGETS[name]
    obj = {"vertices": [[r(x), r(y)] for x, y in vertices]}
    if com is not None:
        obj["com"] = [r(com[0]), r(com[1])]
    obj["mass"] = mass
    obj["depth"] = depth
    out = {"format": TARGET_FORMAT, "version": VERSION, "description": description, "object": obj}
    if name in TARGET_MU_HAND:
        out["mu_hand"] = TARGET_MU_HAND[name]
    return out


# ----------------------------------------------------------------------------- output

def dumps(value, indent: int = 0) -> str:
    """JSON with keys in insertion order, lists of numbers (and of number pairs) on one line."""
    pad = "  " * indent
    inner = "  " * (indent + 1)
    if isinstance(value, dict):
        if not value:
            return "{}"
        items = [f"{inner}{json.dumps(k)}: {dumps(v, indent + 1)}" for k, v in value.items()]
        return "{\n" + ",\n".join(items) + "\n" + pad + "}"
    if isinstance(value, list):
        flat = all(not isinstance(v, (dict, list)) for v in value)
        pairs = all(isinstance(v, list) and all(not isinstance(x, (dict, list)) for x in v) for v in value)
        if flat or pairs:
            return "[" + ", ".join(dumps(v, indent + 1) for v in value) + "]"
        return "[\n" + ",\n".join(inner + dumps(v, indent + 1) for v in value) + "\n" + pad + "]"
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError("non-finite number")
        return repr(value)
    return json.dumps(value)


def write(path: pathlib.Path, doc: dict) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(dumps(doc) + "\n", encoding="utf-8")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(allow_abbrev=False,
        prog="make_demonstration.py",
        description="Write the canonical tumbling demonstration (exemplar-demonstration v1) and the "
                    "example targets (exemplar-target v1). Deterministic. Format: docs/demonstration-format.md.")
    ap.add_argument("-o", "--out", type=pathlib.Path, default=ROOT / "data" / "demonstration.json",
                    help="demonstration file to write (default: data/demonstration.json)")
    ap.add_argument("--targets-dir", type=pathlib.Path, default=None,
                    help="folder for the target files (default: targets/ beside --out)")
    ap.add_argument("--no-targets", action="store_true", help="write the demonstration only")
    ap.add_argument("--library-dir", type=pathlib.Path, default=None,
                    help="folder for the strategy library (default: strategies/ beside --out)")
    ap.add_argument("--no-library", action="store_true", help="do not write the strategy library")
    ap.add_argument("--duration-s", type=float, default=3.0, help="motion time T in s (default 3)")
    ap.add_argument("--rate-hz", type=float, default=120.0, help="capture rate in Hz (default 120)")
    ap.add_argument("--critical-fraction", type=float, default=0.5,
                    help="fraction of T at which the centre of mass passes over the pivot, dimensionless (default 0.5)")
    args = ap.parse_args(argv)
    try:
        if not (args.duration_s > 0 and args.rate_hz > 0):
            raise ValueError("--duration-s and --rate-hz must be positive")
        if not 0.0 < args.critical_fraction < 1.0:
            raise ValueError("--critical-fraction must be inside (0, 1)")
        write(args.out, demonstration(args.duration_s, args.rate_hz, args.critical_fraction))
        written = [args.out]
        if not args.no_library:
            folder = args.library_dir if args.library_dir is not None else args.out.parent / "strategies"
            for spec in LIBRARY[1:]:
                write(folder / f"{spec.name}.json",
                      demonstration(spec.duration, args.rate_hz, spec.critical_fraction, spec))
                written.append(folder / f"{spec.name}.json")
            write(folder / "library.json", library(args.out, folder, args.rate_hz))
            written.append(folder / "library.json")
        if not args.no_targets:
            folder = args.targets_dir if args.targets_dir is not None else args.out.parent / "targets"
            for name in TARGETS:
                write(folder / f"{name}.json", target(name))
                written.append(folder / f"{name}.json")
    except (ValueError, OSError) as e:
        print(f"make_demonstration: error: {e}", file=sys.stderr)
        return 1
    for p in written:
        print(p)
    return 0


if __name__ == "__main__":
    sys.exit(main())
