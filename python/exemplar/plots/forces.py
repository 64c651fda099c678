"""Plot one FORCES.json (contact forces over a tumble, example and target) like the paper's Fig 3.

    python -m exemplar.plots.forces FORCES.json OUT.png

One row per motion (the example on top, the target below). Left: a filmstrip of
snapshots at 1/3 s intervals (a multiple of it when the motion is long), each
object rotated about its pivot and drawn in the planar world frame on one
ground line. Every active hand contact's force is an arrow whose tip is at the
contact point (the force the hand applies to the object); the ground reaction
is an arrow whose tip is at the pivot; the weight hangs from the centre of mass
(thin, grey). All arrows in both rows use one scale (N per metre of drawing),
shown by the scale bar. The critical instant (centre of mass over the pivot)
is an extra snapshot, dashed and tinted, with the vertical through the pivot
(or replaces a regular one within 0.05 s of it). Right: each contact's normal force
(solid) and force magnitude (dashed) against time, the ground reaction's
magnitude, the contact's active interval as a bar, and below it the hands'
torque about the pivot; the critical time is the dotted line, snapshot times
are the ticks along the top. Both rows share the time and force axes.

FORCES.json (written by the planner):
  {"gravity": 9.81,
   "example": {"label", "vertices", "com", "pivot", "mass", "t", "theta", "t_critical",
               "contacts": [{"name", "point" (object frame), "active": [bool],
                             "force": [[fx, fy]] (world), "normal_force", "tangential_force"}],
               "ground_force": [[fx, fy]], "hand_torque": [...], "ratio": [...]},
   "target": {same keys}}
The world planar frame has its origin at the pivot, x right, y up; the object at
rotation theta has point p at R(theta) (p - pivot). Optional: "gravity" (9.81),
"label", "com" (area centroid), "pivot" (left end of the bottom face),
"t_critical" (found from theta), per contact "normal_force"/"tangential_force",
"hand_torque" (computed from the forces), "ratio" (not plotted); "target" (one
row). A force sample may be null (no force).

On bad input it prints one line on stderr and exits with status 1.
"""
from __future__ import annotations

import argparse
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import FancyArrowPatch, Polygon, Rectangle  # noqa: E402
from matplotlib.path import Path  # noqa: E402

from exemplar.plots.common import CONTACT_COLOURS, GROUND_COLOUR, InputError, load_json, num, req  # noqa: E402
from exemplar.plots import common  # noqa: E402

FIGSIZE = (24.0, 8.0)  # inches
DPI = 100
PIXELS = (int(FIGSIZE[0] * DPI), int(FIGSIZE[1] * DPI))  # (width, height) of the PNG
SNAPSHOT_INTERVAL = 1.0 / 3.0  # s, as in the paper's Fig 3
MAX_SNAPSHOTS = 12
WEIGHT_COLOUR = "#7f7f7f"
OBJECT_FACE = "#f2f2f2"
NICE = [1, 1.25, 1.5, 2, 2.5, 3, 4, 5, 6, 8]  # mantissas of round numbers


# ----------------------------------------------------------------------------- input

def vec2(v, where):
    if not isinstance(v, (list, tuple)) or len(v) != 2:
        raise InputError(f"{where}: expected a list of 2 numbers, got {v!r}")
    return np.array([num(x, f"{where}[{k}]") for k, x in enumerate(v)])


def series(d, key, where, n=None, optional=False):
    """A list of numbers (null -> nan) of length n."""
    if optional and d.get(key) is None:
        return None
    v = req(d, key, where)
    if not isinstance(v, list):
        raise InputError(f"{where}.{key}: expected a list of numbers")
    out = np.array([math.nan if x is None else num(x, f"{where}.{key}[{k}]") for k, x in enumerate(v)])
    if n is not None and len(out) != n:
        raise InputError(f"{where}.{key}: has {len(out)} samples, t has {n}")
    return out


def vectors(d, key, where, n):
    v = req(d, key, where)
    if not isinstance(v, list):
        raise InputError(f"{where}.{key}: expected a list of [fx, fy] pairs")
    if len(v) != n:
        raise InputError(f"{where}.{key}: has {len(v)} samples, t has {n}")
    return np.array([[math.nan, math.nan] if p is None else vec2(p, f"{where}.{key}[{k}]")
                     for k, p in enumerate(v)]).reshape(n, 2)


def rot(theta):
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s], [s, c]])


def centroid(v):
    nxt = np.roll(v, -1, axis=0)
    c = v[:, 0] * nxt[:, 1] - nxt[:, 0] * v[:, 1]
    a3 = 3.0 * c.sum()
    if abs(a3) < 1e-15:
        raise InputError("vertices: zero area")
    return np.array([((v[:, 0] + nxt[:, 0]) * c).sum(), ((v[:, 1] + nxt[:, 1]) * c).sum()]) / a3


class Contact:
    def __init__(self, d, where, n):
        self.name = str(d.get("name", where))
        self.point = vec2(req(d, "point", where), f"{where}.point")
        act = req(d, "active", where)
        if not isinstance(act, list) or len(act) != n:
            raise InputError(f"{where}.active: expected {n} booleans (one per sample)")
        for k, a in enumerate(act):
            if not isinstance(a, (bool, int)) or isinstance(a, float):
                raise InputError(f"{where}.active[{k}]: expected a boolean, got {a!r}")
        self.active = np.array([bool(a) for a in act])
        self.force = vectors(d, "force", where, n)
        self.force[~self.active] = 0.0
        self.force = np.nan_to_num(self.force)
        self.magnitude = np.hypot(self.force[:, 0], self.force[:, 1])
        self.normal = series(d, "normal_force", where, n, optional=True)
        self.tangential = series(d, "tangential_force", where, n, optional=True)


class Motion:
    """One row of FORCES.json: the object, its rotation over time and its contact forces."""

    def __init__(self, d, where, gravity):
        if not isinstance(d, dict):
            raise InputError(f"{where}: expected an object")
        self.where = where
        self.label = str(d.get("label", where))
        v = req(d, "vertices", where)
        if not isinstance(v, list) or len(v) < 3:
            raise InputError(f"{where}.vertices: expected at least 3 [x, y] vertices")
        self.vertices = np.array([vec2(p, f"{where}.vertices[{k}]") for k, p in enumerate(v)])
        self.com = (vec2(d["com"], f"{where}.com") if d.get("com") is not None else centroid(self.vertices))
        if d.get("pivot") is not None:
            self.pivot = vec2(d["pivot"], f"{where}.pivot")
        else:
            self.pivot = self.vertices[np.lexsort((self.vertices[:, 0], self.vertices[:, 1]))[0]]
        self.mass = num(req(d, "mass", where), f"{where}.mass")
        if not self.mass > 0:
            raise InputError(f"{where}.mass: must be positive")
        self.t = series(d, "t", where)
        n = len(self.t)
        if n < 2:
            raise InputError(f"{where}.t: needs at least 2 samples")
        if not np.all(np.isfinite(self.t)) or np.any(np.diff(self.t) <= 0):
            raise InputError(f"{where}.t: must be finite and strictly increasing")
        self.theta = series(d, "theta", where, n)
        if not np.all(np.isfinite(self.theta)):
            raise InputError(f"{where}.theta: must be finite")
        cs = req(d, "contacts", where)
        if not isinstance(cs, list):
            raise InputError(f"{where}.contacts: expected a list")
        self.contacts = [Contact(c, f"{where}.contacts[{i}]", n) for i, c in enumerate(cs)]
        self.ground = np.nan_to_num(vectors(d, "ground_force", where, n))
        self.weight = self.mass * gravity
        ht = series(d, "hand_torque", where, n, optional=True)
        if ht is None:
            ht = np.zeros(n)
            for c in self.contacts:
                for k in range(n):
                    r = rot(self.theta[k]) @ (c.point - self.pivot)
                    ht[k] += r[0] * c.force[k, 1] - r[1] * c.force[k, 0]
        self.hand_torque = ht
        if d.get("t_critical") is not None:
            self.t_critical = num(d["t_critical"], f"{where}.t_critical")
        else:
            self.t_critical = self.find_critical()

    def find_critical(self):
        """First time the centre of mass crosses the vertical through the pivot (None if never)."""
        x = np.array([(rot(th) @ (self.com - self.pivot))[0] for th in self.theta])
        for k in range(len(x) - 1):
            if x[k] > 0 >= x[k + 1]:
                return float(self.t[k] + (self.t[k + 1] - self.t[k]) * x[k] / (x[k] - x[k + 1]))
        return None

    def world(self, p, k):
        return rot(self.theta[k]) @ (np.asarray(p) - self.pivot)

    def polygon(self, k):
        return np.array([self.world(p, k) for p in self.vertices])

    def sample(self, time):
        return int(np.argmin(np.abs(self.t - time)))

    @property
    def duration(self):
        return float(self.t[-1] - self.t[0])

    def arrows(self, k, scale):
        """(tail, tip, colour, kind) of every force drawn at sample k, with `scale` N per metre."""
        out = []
        for i, c in enumerate(self.contacts):
            if c.active[k] and c.magnitude[k] > 1e-9:
                tip = self.world(c.point, k)
                out.append((tip - c.force[k] / scale, tip, CONTACT_COLOURS[i % len(CONTACT_COLOURS)], "hand"))
        g = self.ground[k]
        if np.hypot(*g) > 1e-9:
            out.append((-g / scale, np.zeros(2), GROUND_COLOUR, "ground"))
        com = self.world(self.com, k)
        out.append((com, com + np.array([0.0, -self.weight / scale]), WEIGHT_COLOUR, "weight"))
        return out


class Forces:
    def __init__(self, doc):
        if not isinstance(doc, dict):
            raise InputError("top level: expected an object")
        self.gravity = num(doc.get("gravity", 9.81), "gravity")
        if not self.gravity > 0:
            raise InputError("gravity: must be positive")
        self.rows = [Motion(req(doc, "example", ""), "example", self.gravity)]
        if doc.get("target") is not None:
            self.rows.append(Motion(doc["target"], "target", self.gravity))


# ----------------------------------------------------------------------------- drawing

def nice_ceil(x):
    """The smallest round number (a NICE mantissa x 10^k) at or above x."""
    if not x > 0:
        return 1.0
    e = math.floor(math.log10(x))
    for m in NICE + [10]:
        if m * 10 ** e >= x * (1 - 1e-12):
            return m * 10 ** e
    return 10 ** (e + 1)


def nice_floor(x):
    """The largest round number (a NICE mantissa x 10^k) at or below x."""
    e = math.floor(math.log10(x))
    best = 10 ** e
    for m in NICE + [10]:
        if m * 10 ** e <= x * (1 + 1e-12):
            best = m * 10 ** e
    return best


def snapshot_times(rows):
    """[(time, is_critical)], the interval: 1/3 s steps (or a multiple), plus the critical time."""
    t0 = min(r.t[0] for r in rows)
    t1 = max(r.t[-1] for r in rows)
    step = SNAPSHOT_INTERVAL
    while (t1 - t0) / step + 1 > MAX_SNAPSHOTS + 1e-9:
        step += SNAPSHOT_INTERVAL
    n = int(math.floor((t1 - t0) / step + 1e-6)) + 1
    times = [(t0 + i * step, False) for i in range(n)]
    tc = rows[0].t_critical
    if tc is not None and t0 <= tc <= t1:
        near = [i for i, (tm, _) in enumerate(times) if abs(tm - tc) < 0.15 * step]
        if near:
            times[near[0]] = (tc, True)
        else:
            times.append((tc, True))
            times.sort()
    return times, step


def layout(F, times):
    """Force scale (N per m), slot offsets (x of each snapshot's pivot), the x and y ranges, object size."""
    size = max(float(np.ptp(r.vertices, axis=0).max()) for r in F.rows)
    hand = ground = 0.0
    for r in F.rows:
        for tm, _ in times:
            k = r.sample(tm)
            for c in r.contacts:
                if c.active[k]:
                    hand = max(hand, c.magnitude[k])
            ground = max(ground, float(np.hypot(*r.ground[k])), r.weight)
    # a round number of N per m at which the longest hand arrow is at most ~0.45 of the largest object
    # dimension and the ground reaction (below the ground line) at most ~1.0 of it
    need = max(hand / (0.45 * size), ground / (1.0 * size))
    scale = nice_ceil(need) if need > 0 else 100.0
    gap = 0.10 * size
    lo = np.zeros(len(times))
    hi = np.zeros(len(times))
    ylo, yhi = 0.0, 0.0
    for r in F.rows:
        for j, (tm, _) in enumerate(times):
            k = r.sample(tm)
            pts = [r.polygon(k)]
            for tail, tip, _, _ in r.arrows(k, scale):
                pts.append(np.array([tail, tip]))
            pts = np.vstack(pts)
            lo[j] = min(lo[j], pts[:, 0].min())
            hi[j] = max(hi[j], pts[:, 0].max())
            ylo = min(ylo, pts[:, 1].min())
            yhi = max(yhi, pts[:, 1].max())
    x = np.zeros(len(times))
    cursor = 0.0
    for j in range(len(times)):
        x[j] = cursor - lo[j]
        cursor = x[j] + hi[j] + gap
    return scale, x, (lo[0] - 0.5 * gap, cursor - 0.5 * gap), (ylo, yhi), size


def draw_arrow(ax, tail, tip, colour, lw, zorder, head=6.5, alpha=1.0):
    """An arrow from tail to tip in data units, with a head of `head` points."""
    if float(np.hypot(*(tip - tail))) < 1e-6:
        return
    ax.add_patch(FancyArrowPatch(tuple(tail), tuple(tip), arrowstyle=f"-|>,head_length={head},"
                                 f"head_width={0.45 * head}", mutation_scale=1.0, lw=lw, color=colour,
                                 alpha=alpha, zorder=zorder, shrinkA=0, shrinkB=0, joinstyle="miter",
                                 capstyle="butt"))


def com_symbol(ax, p, zorder):
    """The usual centre-of-mass mark: a circle with two opposite quarters filled."""
    ax.plot([p[0]], [p[1]], marker="o", ms=8, mfc="white", mec="black", mew=0.9, zorder=zorder)
    ax.plot([p[0]], [p[1]], marker=Path.make_compound_path(Path.wedge(0, 90), Path.wedge(180, 270)),
            ms=8, mfc="black", mec="none", zorder=zorder + 0.1, ls="none")


def draw_filmstrip(ax, r, times, xs, scale, xlim, ylim, size, label_y):
    span = xlim[1] - xlim[0]
    ax.plot(xlim, [0.0, 0.0], color="black", lw=1.2, zorder=1)
    band = 0.04 * size
    ax.add_patch(Rectangle((xlim[0], -band), span, band, fc="none", ec="#888888", hatch="////",
                           lw=0, zorder=0.5))
    dt = float(np.max(np.diff(r.t)))
    for j, (tm, critical) in enumerate(times):
        k = r.sample(tm)
        critical = critical and r.t_critical is not None and abs(r.t[k] - r.t_critical) <= dt
        off = np.array([xs[j], 0.0])
        poly = r.polygon(k) + off
        ax.add_patch(Polygon(poly, closed=True, fc="#fff6d9" if critical else OBJECT_FACE, ec="black",
                             lw=1.8 if critical else 1.0, ls="--" if critical else "-", zorder=2))
        # the pivot: a small solid triangle on the ground line, like the paper's Fig 8
        tri = size * 0.05
        ax.add_patch(Polygon([off, off + [-tri * 0.55, -tri], off + [tri * 0.55, -tri]], closed=True,
                             fc="black", ec="white", lw=0.4, zorder=7))
        for i, c in enumerate(r.contacts):
            if c.active[k]:
                p = r.world(c.point, k) + off
                ax.plot([p[0]], [p[1]], "o", ms=4.5, color=CONTACT_COLOURS[i % len(CONTACT_COLOURS)], zorder=6)
        for tail, tip, colour, kind in r.arrows(k, scale):
            if kind == "weight":
                draw_arrow(ax, tail + off, tip + off, colour, 1.0, 4, head=5.0, alpha=0.9)
            else:
                draw_arrow(ax, tail + off, tip + off, colour, 2.6, 5)
        com = r.world(r.com, k) + off
        if critical:  # the vertical through the pivot, which the centre of mass is on
            ax.plot([off[0], off[0]], [0.0, 1.15 * float(poly[:, 1].max())], color="black", lw=0.8, ls=":",
                    zorder=2.5)
        com_symbol(ax, com, 6)
        lab = f"critical  {r.t[k]:.2f} s" if critical else f"{r.t[k]:.2f} s"
        ax.text(off[0], label_y, lab, ha="center", va="top", fontsize=9.5,
                fontweight="bold" if critical else "normal")
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    for s in ax.spines.values():
        s.set_visible(False)


def scale_bar(ax, scale, fmax, xlim, ylim, size):
    """A bar of a round number of newtons at the top left of the filmstrip."""
    n = nice_floor(0.5 * fmax) if fmax > 0 else 10.0
    length = n / scale
    x0 = xlim[0] + 0.02 * size
    y0 = ylim[1] - 0.08 * (ylim[1] - ylim[0])
    ax.plot([x0, x0 + length], [y0, y0], color="black", lw=3, solid_capstyle="butt", zorder=7)
    for xe in (x0, x0 + length):
        ax.plot([xe, xe], [y0 - 0.02 * size, y0 + 0.02 * size], color="black", lw=1.2, zorder=7)
    ax.text(x0 + length + 0.03 * size, y0, f"{n:g} N    (force scale {scale:g} N per m)",
            va="center", ha="left", fontsize=9.5, zorder=7)


def peak(values, t):
    k = int(np.nanargmax(values))
    return float(values[k]), float(t[k])


def draw_series(axf, axt, r, times, fmax, tmax_abs):
    lines = []
    n_c = len(r.contacts)
    bar = 0.06 * fmax
    for i, c in enumerate(r.contacts):
        col = CONTACT_COLOURS[i % len(CONTACT_COLOURS)]
        if c.normal is not None:
            nf = np.where(c.active, c.normal, np.nan)
            lines += axf.plot(r.t, nf, color=col, lw=2.0, label=f"{c.name} normal")
        mag = np.where(c.active, c.magnitude, np.nan)
        lines += axf.plot(r.t, mag, color=col, lw=1.2, ls="--", label=f"{c.name} |f|")
        # active interval as a bar along the bottom
        y = -bar * (i + 1)
        on = c.active.astype(int)
        edges = np.flatnonzero(np.diff(np.concatenate([[0], on, [0]])))
        for a, b in zip(edges[0::2], edges[1::2]):
            axf.plot([r.t[a], r.t[b - 1]], [y, y], color=col, lw=4.5, solid_capstyle="butt", alpha=0.75)
    gmag = np.hypot(r.ground[:, 0], r.ground[:, 1])
    lines += axf.plot(r.t, gmag, color=GROUND_COLOUR, lw=1.4, label="ground |f|")
    lines += axf.plot([r.t[0], r.t[-1]], [r.weight, r.weight], color=WEIGHT_COLOUR, lw=1.0, ls=":",
                      label="weight mg")
    for ax in (axf, axt):
        if r.t_critical is not None:
            ax.axvline(r.t_critical, color="black", ls=":", lw=1.2)
        for tm, _ in times:
            ax.axvline(tm, ymin=0.965, ymax=1.0, color="black", lw=0.9)
        ax.grid(True, alpha=0.3)
    axf.axhline(0.0, color="black", lw=0.6)
    top = 1.42 * fmax
    if r.t_critical is not None:
        axf.text(r.t_critical, 0.5 * fmax, f" critical\n {r.t_critical:.2f} s", fontsize=8.5, va="center",
                 ha="left", style="italic")
    axf.set_ylim(-bar * (n_c + 1), top)
    axf.set_ylabel("force (N)")
    axf.tick_params(labelbottom=False)
    axt.plot(r.t, r.hand_torque, color="black", lw=1.6)
    axt.axhline(0.0, color="black", lw=0.6)
    axt.set_ylim(-1.15 * tmax_abs, 1.15 * tmax_abs)
    axt.set_ylabel("hands' torque\nabout pivot (N m)", fontsize=9)
    axt.set_xlabel("time (s)")
    axf.legend(handles=lines, fontsize=8, loc="upper left", ncol=3, framealpha=0.9, borderaxespad=0.3,
               columnspacing=1.0, handlelength=1.8)


def summary(r):
    parts = [f"{r.mass:g} kg"]
    have_normal = bool(r.contacts) and all(c.normal is not None for c in r.contacts)
    total = np.zeros(len(r.t))
    for c in r.contacts:
        total += np.where(c.active, np.nan_to_num(c.normal if have_normal else c.magnitude), 0.0)
    if r.contacts:
        v, tv = peak(total, r.t)
        parts.append(f"peak \u03a3 hand {'normal ' if have_normal else ''}force {v:.1f} N at {tv:.2f} s")
    tmax = float(np.max(np.abs(r.hand_torque)))
    parts.append(f"peak |hand torque| {tmax:.2f} N m")
    if r.t_critical is not None:
        parts.append(f"critical at {r.t_critical:.2f} s")
    return ",  ".join(parts)


def plot(F, out):
    times, step = snapshot_times(F.rows)
    scale, xs, xlim, (ylo, yhi), size = layout(F, times)
    label_y = ylo - 0.03 * size
    ylim = (label_y - 0.14 * size, yhi + 0.2 * size)
    fig = plt.figure(figsize=FIGSIZE, dpi=DPI)
    nrows = len(F.rows)
    gs = fig.add_gridspec(nrows, 2, width_ratios=[3.9, 1.0], left=0.006, right=0.992, top=0.9, bottom=0.075,
                          wspace=0.08, hspace=0.3)
    fmax = 0.0
    tmax_abs = 1e-9
    for r in F.rows:
        for c in r.contacts:
            fmax = max(fmax, float(np.max(np.where(c.active, c.magnitude, 0.0))))
        fmax = max(fmax, float(np.max(np.hypot(r.ground[:, 0], r.ground[:, 1]))), r.weight)
        tmax_abs = max(tmax_abs, float(np.max(np.abs(r.hand_torque))))
    hand_max = max([float(np.max(np.where(c.active, c.magnitude, 0.0))) for r in F.rows for c in r.contacts]
                   or [fmax])
    t_lo = min(r.t[0] for r in F.rows)
    t_hi = max(r.t[-1] for r in F.rows)
    first = None
    for row, r in enumerate(F.rows):
        ax = fig.add_subplot(gs[row, 0])
        draw_filmstrip(ax, r, times, xs, scale, xlim, ylim, size, label_y)
        scale_bar(ax, scale, hand_max, xlim, ylim, size)
        kind = "example" if r.where == "example" else "target"
        label = r.label if r.label.lower().startswith(kind) else f"{kind}: {r.label}"
        ax.set_title(f"{label}   \u2014   {summary(r)}", loc="left", fontsize=11.5, pad=4)
        sub = gs[row, 1].subgridspec(2, 1, height_ratios=[2.3, 1.0], hspace=0.07)
        axf = fig.add_subplot(sub[0], sharex=first)
        axt = fig.add_subplot(sub[1], sharex=axf)
        first = first or axf
        draw_series(axf, axt, r, times, fmax, tmax_abs)
        axf.set_xlim(t_lo, t_hi)
    handles = [Line2D([], [], color=CONTACT_COLOURS[i % len(CONTACT_COLOURS)], lw=2.5, marker="o", ms=4.5,
                      label=f"{c.name} (hand force; arrow tip at the contact)")
               for i, c in enumerate(F.rows[0].contacts)]
    handles += [Line2D([], [], color=GROUND_COLOUR, lw=2.5, label="ground reaction (tip at the pivot \u25b2)"),
                Line2D([], [], color=WEIGHT_COLOUR, lw=1.0, label="weight mg (from the centre of mass)")]
    fig.legend(handles=handles, loc="upper left", bbox_to_anchor=(0.008, 0.995), ncol=len(handles),
               fontsize=10, frameon=False, handlelength=2.2)
    fig.text(0.008, 0.012, f"Fig 3 layout: snapshots every {step:.2f} s (plus the critical instant, dashed); "
             "both rows share one force scale; "
             "right: normal force (solid) and magnitude (dashed) per contact, bars = contact active", ha="left",
             va="bottom", fontsize=10)
    fig.savefig(out, dpi=DPI)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m exemplar.plots.forces",
                                 description="Plot a FORCES.json (example and target contact forces over a "
                                             "tumble) like the paper's Fig 3.")
    ap.add_argument("forces", help="FORCES.json written by the planner")
    ap.add_argument("out", help="output PNG")
    return common.cli("plot_forces", ap, lambda a: plot(Forces(load_json(a.forces)), a.out), argv)


if __name__ == "__main__":
    sys.exit(main())
