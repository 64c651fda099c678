"""Plot one REGIONS.json written by `exemplar-plan regions`, laid out like the paper's Fig 7.

    python -m exemplar.plots.regions REGIONS.json OUT.png

Left: the example object, its hand contacts with their friction cones, the two
extreme ground cones at the pivot (solid triangle) and the ground line.
Middle: the plane of force angle phi against scaled torque tau, where a unit
force f at p has the wrench [cos phi, sin phi, tau], tau = ((p - c) x f) / ell.
For each hand contact the shaded set is the intersection over example grasps g
and pyramid edges l of {w : w.n_j >= beta d'_j / F_max(g), j in rho_g[i][l]}
(Eq 5/9 with a single frictionless candidate wrench); each (g, l) set is
outlined thinly. The target's edges trace vertical segments (solid: along the
inward normal; dashed: the friction-pyramid limits n +/- mu t, normalised).
Right: the target with each contact's region drawn along its edges, the chosen
contacts, the example contacts mapped onto the target, and the summary numbers.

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
from matplotlib.patches import FancyArrowPatch, Patch, Polygon, Rectangle, Wedge  # noqa: E402
from matplotlib.ticker import FuncFormatter, MultipleLocator  # noqa: E402

from exemplar.plots import common  # noqa: E402
from exemplar.plots.common import (CONTACT_COLOURS, GROUND_COLOUR, InputError, colour, fmt_num, load_json,  # noqa: E402,F401
                                    num, opt_num, req, vec)

FIGSIZE = (18.0, 7.0)  # inches
DPI = 100
PIXELS = (int(FIGSIZE[0] * DPI), int(FIGSIZE[1] * DPI))  # (width, height) of the PNG

OBJECT_FACE = "#eeeeee"
BIG = 1e3  # stands in for "no constraint" in the margin grids


def cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


def unit(v):
    return v / np.linalg.norm(v)


class Obj:
    """A planar convex polygon (counter-clockwise) with its COM, pivot, tumble angle and ell."""

    def __init__(self, d, where):
        v = req(d, "vertices", where)
        if not isinstance(v, list) or len(v) < 3:
            raise InputError(f"{where}.vertices: expected at least 3 vertices")
        self.vertices = np.array([vec(p, f"{where}.vertices[{k}]") for k, p in enumerate(v)])
        n = len(self.vertices)
        nxt = np.roll(self.vertices, -1, axis=0)
        if d.get("com") is not None:
            self.com = vec(d["com"], f"{where}.com")
        else:
            x, y = self.vertices[:, 0], self.vertices[:, 1]
            c = x * nxt[:, 1] - nxt[:, 0] * y
            a3 = 3.0 * c.sum()
            self.com = np.array([((x + nxt[:, 0]) * c).sum(), ((y + nxt[:, 1]) * c).sum()]) / a3
        if d.get("pivot_index") is not None:
            self.pivot_index = int(num(d["pivot_index"], f"{where}.pivot_index")) % n
        else:  # left end of the bottom face: the lowest, then leftmost vertex
            self.pivot_index = int(np.lexsort((self.vertices[:, 0], self.vertices[:, 1]))[0])
        self.pivot = (vec(d["pivot"], f"{where}.pivot") if d.get("pivot") is not None
                      else self.vertices[self.pivot_index])
        if d.get("tumble_angle") is not None:
            self.tumble = num(d["tumble_angle"], f"{where}.tumble_angle")
        else:
            k = self.pivot_index
            e_in = self.vertices[k] - self.vertices[k - 1]
            e_out = self.vertices[(k + 1) % n] - self.vertices[k]
            self.tumble = math.atan2(cross(e_in, e_out), float(np.dot(e_in, e_out)))
        self.ell = (num(d["ell"], f"{where}.ell") if d.get("ell") is not None
                    else float(np.linalg.norm(self.com - self.pivot)))
        if not self.ell > 0:
            raise InputError(f"{where}.ell: must be positive")
        lo, hi = self.vertices.min(0), self.vertices.max(0)
        self.lo, self.hi = lo, hi
        self.size = float(np.linalg.norm(hi - lo))
        self.ground_y = float(lo[1])

    @property
    def n_edges(self):
        return len(self.vertices)

    def edge(self, k):
        a = self.vertices[k % self.n_edges]
        return a, self.vertices[(k + 1) % self.n_edges] - a

    def point(self, k, u):
        a, e = self.edge(k)
        return a + u * e

    def normal(self, k):
        """Inward unit normal of edge k."""
        _, e = self.edge(k)
        e = unit(e)
        return np.array([-e[1], e[0]])

    def edge_length(self, k):
        return float(np.linalg.norm(self.edge(k)[1]))

    def perimeter(self):
        return sum(self.edge_length(k) for k in range(self.n_edges))

    def torque(self, p, f):
        return cross(p - self.com, f) / self.ell


def check_edge(obj, k, where):
    if not (0 <= k < obj.n_edges):
        raise InputError(f"{where}: edge {k} does not exist (the object has {obj.n_edges} edges)")
    return k


class Regions:
    """The parsed REGIONS.json."""

    def __init__(self, doc):
        if not isinstance(doc, dict):
            raise InputError("top level: expected an object")
        self.target = Obj(req(doc, "target", ""), "target")
        exd = req(doc, "example", "")
        self.example = Obj(exd, "example")
        q = req(doc, "quality", "")
        self.beta = num(req(q, "beta", "quality"), "quality.beta")
        self.mu_hand = num(req(q, "mu_hand", "quality"), "quality.mu_hand")
        self.mu_ground = num(q.get("mu_ground", 0.0), "quality.mu_ground")
        self.ground = bool(q.get("ground", True))
        self.select = q.get("select")
        self.feasible = bool(req(doc, "feasible", ""))
        self.ground_beta = opt_num(doc.get("ground_beta"), "ground_beta")
        fm = doc.get("fmax") or {}
        if not isinstance(fm, dict):
            raise InputError("fmax: expected an object")
        self.fmax = {str(k): num(v, f"fmax.{k}") for k, v in fm.items()}

        self.example_contacts = []
        for k, c in enumerate(exd.get("contacts") or []):
            w = f"example.contacts[{k}]"
            edge = check_edge(self.example, int(num(req(c, "edge", w), f"{w}.edge")), f"{w}.edge")
            u = num(req(c, "u", w), f"{w}.u")
            p = vec(c["point"], f"{w}.point") if c.get("point") is not None else self.example.point(edge, u)
            self.example_contacts.append({"name": str(c.get("name", f"c{k}")), "edge": edge, "u": u, "point": p})

        cs = req(doc, "contacts", "")
        if not isinstance(cs, list):
            raise InputError("contacts: expected a list")
        self.contacts = []
        for k, c in enumerate(cs):
            w = f"contacts[{k}]"
            ivs = []
            for m, iv in enumerate(req(c, "intervals", w) or []):
                wi = f"{w}.intervals[{m}]"
                e = check_edge(self.target, int(num(req(iv, "edge", wi), f"{wi}.edge")), f"{wi}.edge")
                ivs.append((e, num(req(iv, "u0", wi), f"{wi}.u0"), num(req(iv, "u1", wi), f"{wi}.u1")))
            ch = c.get("chosen")
            if ch is not None:
                e = check_edge(self.target, int(num(req(ch, "edge", f"{w}.chosen"), f"{w}.chosen.edge")),
                               f"{w}.chosen.edge")
                u = num(req(ch, "u", f"{w}.chosen"), f"{w}.chosen.u")
                p = vec(ch["point"], f"{w}.chosen.point") if ch.get("point") is not None else self.target.point(e, u)
                ch = {"edge": e, "u": u, "point": p}
            mapped = c.get("mapped_example")
            mapped = vec(mapped, f"{w}.mapped_example") if mapped is not None else None
            length = c.get("length")
            length = (num(length, f"{w}.length") if length is not None
                      else sum((u1 - u0) * self.target.edge_length(e) for e, u0, u1 in ivs))
            self.contacts.append({"name": str(c.get("name", f"c{k}")), "intervals": ivs, "chosen": ch,
                                  "mapped": mapped, "length": length})
        if self.example_contacts and len(self.example_contacts) != len(self.contacts):
            raise InputError(f"contacts: {len(self.contacts)} regions but {len(self.example_contacts)} "
                             "example contacts")

        self.grasps = []
        for k, g in enumerate(doc.get("grasps") or []):
            w = f"grasps[{k}]"
            name = str(g.get("name", f"grasp{k}"))
            if g.get("fmax") is not None:
                fmax = num(g["fmax"], f"{w}.fmax")
            elif name in self.fmax:
                fmax = self.fmax[name]
            else:
                raise InputError(f"{w}.fmax: missing (and no fmax.{name})")
            facets = req(g, "facets", w)
            n = np.array([vec(req(f, "n", f"{w}.facets[{j}]"), f"{w}.facets[{j}].n", 3)
                          for j, f in enumerate(facets)]).reshape(-1, 3)
            dprime = np.array([num(req(f, "dprime", f"{w}.facets[{j}]"), f"{w}.facets[{j}].dprime")
                               for j, f in enumerate(facets)])
            rho = req(g, "rho", w)
            if not isinstance(rho, list) or len(rho) < len(self.contacts):
                raise InputError(f"{w}.rho: expected one entry per hand contact ({len(self.contacts)})")
            rho_i = []
            for i in range(len(self.contacts)):
                per_l = []
                for l, idx in enumerate(rho[i]):
                    idx = [int(num(j, f"{w}.rho[{i}][{l}]")) for j in idx]
                    bad = [j for j in idx if not 0 <= j < len(n)]
                    if bad:
                        raise InputError(f"{w}.rho[{i}][{l}]: facet {bad[0]} does not exist")
                    per_l.append(idx)
                rho_i.append(per_l)
            self.grasps.append({"name": name, "fmax": fmax, "n": n, "dprime": dprime, "rho": rho_i})


# ----------------------------------------------------------------------------- drawing helpers

def object_limits(ax, obj, extra=()):
    """Frame the object, the points in `extra` (arrow tails, labels) and room for pivot and ground."""
    s = obj.size
    pts = np.vstack([obj.vertices] + [np.asarray(p, float).reshape(1, 2) for p in extra])
    lo, hi = pts.min(0) - 0.07 * s, pts.max(0) + 0.07 * s
    lo = np.minimum(lo, [obj.lo[0] - 0.25 * s, obj.ground_y - 0.13 * s])
    hi = np.maximum(hi, [obj.hi[0] + 0.15 * s, obj.hi[1] + 0.15 * s])
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal", adjustable="box")


def draw_object(ax, obj, ground, edge_labels=False):
    s = obj.size
    ax.add_patch(Polygon(obj.vertices, closed=True, facecolor=OBJECT_FACE, edgecolor="black", lw=1.5, zorder=2))
    if ground:
        x0, x1 = obj.lo[0] - 10 * s, obj.hi[0] + 10 * s
        ax.plot([x0, x1], [obj.ground_y] * 2, color="black", lw=1.2, zorder=1)
        ax.add_patch(Rectangle((x0, obj.ground_y - 0.05 * s), x1 - x0, 0.05 * s, facecolor="none",
                               edgecolor="#999999", hatch="////", lw=0, zorder=0))
    # pivot: a solid triangle with its apex at the pivot
    h = 0.055 * s
    px, py = obj.pivot
    ax.add_patch(Polygon([[px, py], [px - 0.6 * h, py - h], [px + 0.6 * h, py - h]], closed=True,
                         facecolor="black", edgecolor="black", zorder=6))
    # centre of mass
    ax.plot(*obj.com, marker="o", ms=9, mfc="white", mec="black", mew=1.2, zorder=5)
    ax.plot(*obj.com, marker="+", ms=9, color="black", mew=1.2, zorder=6)
    if edge_labels:
        for k in range(obj.n_edges):
            a, e = obj.edge(k)
            m = a + 0.5 * e - obj.normal(k) * 0.075 * s
            ax.text(*m, f"e{k}", fontsize=8, color="#555555", ha="center", va="center", zorder=3)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def force_arrow(ax, p, n, length, col, lw=1.8):
    """An arrow pushing on p along inward normal n, drawn from outside the object."""
    ax.add_patch(FancyArrowPatch(tuple(p - n * length), tuple(p), arrowstyle="-|>", mutation_scale=14,
                                 color=col, lw=lw, zorder=7, shrinkA=0, shrinkB=2))


def cone(ax, p, n, mu, radius, col, alpha=0.2, ls="-", hatch=None, zorder=4):
    """The friction cone at p around direction n (half angle atan mu), opening along n."""
    mid = math.degrees(math.atan2(n[1], n[0]))
    half = math.degrees(math.atan(mu))
    ax.add_patch(Wedge(tuple(p), radius, mid - half, mid + half, facecolor=col if hatch is None else "none",
                       alpha=alpha if hatch is None else 0.8, edgecolor=col, lw=1.0, ls=ls, hatch=hatch,
                       zorder=zorder))
    if hatch is None:  # crisp outline on top of the translucent fill
        ax.add_patch(Wedge(tuple(p), radius, mid - half, mid + half, facecolor="none", edgecolor=col, lw=1.0,
                           ls=ls, zorder=zorder))


def up(theta):
    return np.array([math.sin(theta), math.cos(theta)])


def tumble_arrow(ax, obj):
    """A curved arrow about the pivot showing the counter-clockwise tumble to the left."""
    s = obj.size
    r = 0.3 * s
    a0 = 180.0 - math.degrees(obj.tumble) + 20.0
    a1 = 165.0
    if a1 - a0 < 15:
        return
    p0 = obj.pivot + r * np.array([math.cos(math.radians(a0)), math.sin(math.radians(a0))])
    p1 = obj.pivot + r * np.array([math.cos(math.radians(a1)), math.sin(math.radians(a1))])
    ax.add_patch(FancyArrowPatch(tuple(p0), tuple(p1), connectionstyle="arc3,rad=0.3", arrowstyle="-|>",
                                 mutation_scale=12, color="#666666", lw=1.2, zorder=3))
    am = math.radians(0.5 * (a0 + a1))
    ax.text(*(obj.pivot + (r + 0.05 * s) * np.array([math.cos(am), math.sin(am)])), "tumble", fontsize=8,
            color="#666666", ha="right", va="bottom")


# ----------------------------------------------------------------------------- panels

def panel_example(ax, R):
    ex = R.example
    s = ex.size
    extra = [c["point"] - ex.normal(c["edge"]) * 0.25 * s for c in R.example_contacts]
    if R.ground:  # room for the tumble arrow and its label
        extra.append(ex.pivot + np.array([-0.42 * s, 0.2 * s]))
    object_limits(ax, ex, extra)
    draw_object(ax, ex, R.ground)
    handles = []
    for i, c in enumerate(R.example_contacts):
        col = colour(i)
        n = ex.normal(c["edge"])
        p = c["point"]
        if R.mu_hand > 0:
            cone(ax, p, n, R.mu_hand, 0.16 * s, col)
        force_arrow(ax, p, n, 0.17 * s, col)
        ax.plot(*p, "o", ms=6, color=col, mec="black", mew=0.8, zorder=8)
        lab = p - n * 0.22 * s
        ax.text(*lab, c["name"], color=col, fontsize=10, fontweight="bold", ha="center", va="center", zorder=8)
    if R.ground:
        r = 0.2 * s
        cone(ax, ex.pivot, up(0.0), R.mu_ground, r, GROUND_COLOUR, alpha=0.18)
        cone(ax, ex.pivot, up(ex.tumble), R.mu_ground, r * 0.8, GROUND_COLOUR, ls="--", hatch="")
        handles += [Patch(facecolor=GROUND_COLOUR, alpha=0.3, edgecolor=GROUND_COLOUR, label="ground cone, start"),
                    Patch(facecolor="none", edgecolor=GROUND_COLOUR, ls="--",
                          label=f"ground cone, end (\u03b8 = {math.degrees(ex.tumble):.0f}\u00b0)")]
        tumble_arrow(ax, ex)
    w, h = ex.hi - ex.lo
    ax.set_title(f"Example  ({w:.2f} \u00d7 {h:.2f} m,  \u2113 = {ex.ell:.3f} m)", fontsize=11)
    if R.mu_hand > 0:
        handles.insert(0, Patch(facecolor="#888888", alpha=0.3, edgecolor="#888888",
                                label=f"hand friction cone (\u03bc = {fmt_num(R.mu_hand)})"))
    handles += [Line2D([], [], marker="o", ls="", ms=8, mfc="white", mec="black", label="centre of mass"),
                Line2D([], [], marker="^", ls="", ms=8, color="black", label="pivot")]
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.11), ncol=2, fontsize=8,
              frameon=False)


def wrap180(a):
    return (a + 180.0) % 360.0 - 180.0


def direction_deg(v):
    return math.degrees(math.atan2(v[1], v[0]))


def edge_traces(R):
    """Vertical segments of the target's edges in the (phi, tau) plane.

    Returns [(edge, phi_deg, tau(u=0), tau(u=1), kind)] with kind "normal" or "friction".
    """
    t = R.target
    out = []
    for k in range(t.n_edges):
        nk = t.normal(k)
        dirs = [(nk, "normal")]
        if R.mu_hand > 0:
            tk = np.array([-nk[1], nk[0]])
            dirs += [(unit(nk + R.mu_hand * tk), "friction"), (unit(nk - R.mu_hand * tk), "friction")]
        for d, kind in dirs:
            out.append((k, direction_deg(d), t.torque(t.point(k, 0.0), d), t.torque(t.point(k, 1.0), d), kind))
    return out


def constraint_sets(R, i):
    """For hand contact i: [(grasp name, l, N (K, 3), b (K,))], the sets w.N_j >= b_j."""
    sets = []
    for g in R.grasps:
        for l, idx in enumerate(g["rho"][i]):
            idx = np.asarray(idx, dtype=int)
            N = g["n"][idx] if len(idx) else np.zeros((0, 3))
            b = R.beta * g["dprime"][idx] / g["fmax"] if len(idx) else np.zeros(0)
            sets.append((g["name"], l, N, b))
    return sets


def margin(N, b, phi_rad, tau):
    """min_j (w.N_j - b_j) over a grid; phi_rad (P,), tau (T,) -> (T, P). BIG when unconstrained."""
    m = np.full((len(tau), len(phi_rad)), BIG)
    c, s = np.cos(phi_rad)[None, :], np.sin(phi_rad)[None, :]
    for nj, bj in zip(N, b):
        m = np.minimum(m, nj[0] * c + nj[1] * s + nj[2] * tau[:, None] - bj)
    return m


def choose_window(occupied):
    """occupied: bool per 1-degree bin over [-180, 180). Returns (phi_lo, phi_hi) in degrees, unwrapped."""
    nb = len(occupied)
    if not occupied.any():
        return -180.0, 180.0
    if occupied.all():
        return -180.0, 180.0
    # largest circular run of unoccupied bins
    best_len, best_start = 0, 0
    k0 = int(np.argmax(occupied))  # start scanning at an occupied bin so runs do not wrap mid-scan
    run = 0
    for step in range(1, nb + 1):
        k = (k0 + step) % nb
        if not occupied[k]:
            run += 1
            if run > best_len:
                best_len, best_start = run, (k - run + 1) % nb
        else:
            run = 0
    gap_lo = -180.0 + best_start            # first free bin (deg)
    gap_hi = gap_lo + best_len              # first occupied bin after the gap
    pad = min(12.0, 0.45 * best_len)
    lo = gap_hi - pad
    hi = gap_lo + 360.0 + pad
    # put the middle of the window as close to 0 as possible
    mid = 0.5 * (lo + hi)
    shift = -360.0 * round(mid / 360.0)
    return lo + shift, hi + shift


def panel_wrenches(ax, R):
    t, ex = R.target, R.example
    if not R.grasps:
        ax.text(0.5, 0.5, "no grasp data in the JSON", ha="center", va="center", transform=ax.transAxes)
        return
    traces = edge_traces(R)
    ex_pts = []
    for i, c in enumerate(R.example_contacts):
        n = ex.normal(c["edge"])
        ex_pts.append((i, direction_deg(n), ex.torque(c["point"], n)))
    ch_pts = []
    for i, c in enumerate(R.contacts):
        if c["chosen"] is not None:
            n = t.normal(c["chosen"]["edge"])
            ch_pts.append((i, direction_deg(n), t.torque(c["chosen"]["point"], n)))

    taus = [v for tr in traces for v in tr[2:4]] + [p[2] for p in ex_pts + ch_pts]
    tlo, thi = min(taus), max(taus)
    span = max(thi - tlo, 0.5)
    tlo, thi = tlo - 0.22 * span, thi + 0.22 * span

    sets = [constraint_sets(R, i) for i in range(len(R.contacts))]

    # window in phi: everything drawn must be inside it
    occ = np.zeros(360, dtype=bool)
    bins = np.arange(-180.0, 180.0) + 0.5

    def mark(a, w=3):
        k = int(math.floor(wrap180(a) + 180.0)) % 360
        for d in range(-w, w + 1):
            occ[(k + d) % 360] = True

    for tr in traces:
        mark(tr[1])
    for p in ex_pts + ch_pts:
        mark(p[1])
    tau_c = np.linspace(tlo, thi, 160)
    for ss in sets:
        m = np.full((len(tau_c), 360), BIG)
        for _, _, N, b in ss:
            m = np.minimum(m, margin(N, b, np.radians(bins), tau_c))
        occ |= (m >= 0).any(axis=0)
    plo, phi_ = choose_window(occ)

    P = np.linspace(plo, phi_, int(min(2400, max(600, 6 * (phi_ - plo)))))
    T = np.linspace(tlo, thi, 500)
    PR = np.radians(P)
    handles = []
    for i, ss in enumerate(sets):
        col = colour(i)
        inter = np.full((len(T), len(P)), BIG)
        for _, _, N, b in ss:
            m = margin(N, b, PR, T)
            inter = np.minimum(inter, m)
            if len(N) and (m >= 0).any() and (m < 0).any():
                ax.contour(P, T, m, levels=[0.0], colors=[col], linewidths=0.6, linestyles="dashed", alpha=0.35,
                           zorder=2)
        if (inter >= 0).any():
            ax.contourf(P, T, inter, levels=[0.0, BIG * 2], colors=[col], alpha=0.28, zorder=1)
            if (inter < 0).any():
                ax.contour(P, T, inter, levels=[0.0], colors=[col], linewidths=1.6, zorder=3)
            handles.append(Patch(facecolor=col, alpha=0.4, edgecolor=col, label=f"{R.contacts[i]['name']}: valid set"))
        else:
            handles.append(Patch(facecolor="none", edgecolor=col, label=f"{R.contacts[i]['name']}: frictionless set empty"))

    def place(a):
        """The copy of angle a (deg) that lies in the window."""
        x = a + 360.0 * round((0.5 * (plo + phi_) - a) / 360.0)
        return x + 360.0 if x < plo else (x - 360.0 if x > phi_ else x)

    # target edges
    for k, a, t0, t1, kind in traces:
        x = place(a)
        if kind == "normal":
            ax.plot([x, x], [t0, t1], color="black", lw=2.2, solid_capstyle="butt", zorder=5)
            ax.text(x, max(t0, t1) + 0.025 * (thi - tlo), f"e{k}", fontsize=9, ha="center", va="bottom", zorder=6,
                    bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.8))
        else:
            ax.plot([x, x], [t0, t1], color="#444444", lw=1.2, ls=(0, (4, 3)), zorder=4)
            ax.text(x, min(t0, t1) - 0.02 * (thi - tlo), f"e{k}", fontsize=7, color="#555555", ha="center",
                    va="top", zorder=6)

    for i, a, tau in ex_pts:
        ax.plot(place(a), tau, marker="*", ms=15, mfc=colour(i), mec="black", mew=0.8, ls="", zorder=8)
    for i, a, tau in ch_pts:
        ax.plot(place(a), tau, marker="o", ms=8, mfc=colour(i), mec="black", mew=1.0, ls="", zorder=8)

    ax.set_xlim(plo, phi_)
    ax.set_ylim(tlo, thi)
    step = 45 if phi_ - plo > 150 else (30 if phi_ - plo > 60 else 15)
    ax.xaxis.set_major_locator(MultipleLocator(step))

    def tick(x, _pos):
        w = wrap180(x)
        if abs(w + 180.0) < 1e-9 and x > 0:
            w = 180.0
        return f"{w:.0f}\u00b0"

    ax.xaxis.set_major_formatter(FuncFormatter(tick))
    if R.mu_hand > 0:
        ax.text(0.01, 0.01, "with friction a contact may combine forces between its dashed lines,\n"
                "so its region (right) can reach beyond where the solid line meets the shading",
                transform=ax.transAxes, fontsize=7, color="#555555", ha="left", va="bottom", zorder=9,
                bbox=dict(boxstyle="round,pad=0.2", fc="white", ec="none", alpha=0.8))
    ax.axhline(0.0, color="#bbbbbb", lw=0.6, zorder=0)
    ax.grid(True, color="#eeeeee", lw=0.6, zorder=0)
    ax.set_xlabel("force angle \u03c6 of a unit contact force (deg)")
    ax.set_ylabel("scaled torque  \u03c4 = (p \u2212 c) \u00d7 f / \u2113")
    gnames = ", ".join(g["name"] for g in R.grasps)
    ax.set_title(f"Valid unit wrenches per contact (frictionless test; grasps: {gnames})", fontsize=11)
    handles += [Line2D([], [], color="#666666", lw=0.8, ls="dashed", label="one (grasp, pyramid edge) set"),
                Line2D([], [], color="black", lw=2.2, label="target edge, force along normal")]
    if R.mu_hand > 0:
        handles.append(Line2D([], [], color="#444444", lw=1.2, ls=(0, (4, 3)),
                              label=f"target edge, friction limit n \u00b1 {fmt_num(R.mu_hand)} t"))
    handles += [Line2D([], [], marker="*", ls="", ms=12, mfc="#aaaaaa", mec="black", label="example contact wrench"),
                Line2D([], [], marker="o", ls="", ms=8, mfc="#aaaaaa", mec="black", label="chosen contact wrench")]
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.11), ncol=3, fontsize=8,
              frameon=False)


def panel_target(ax, R):
    t = R.target
    s = t.size
    extra = [c["chosen"]["point"] - t.normal(c["chosen"]["edge"]) * 0.25 * s for c in R.contacts
             if c["chosen"] is not None]
    extra += [c["mapped"] for c in R.contacts if c["mapped"] is not None]
    object_limits(ax, t, extra)
    draw_object(ax, t, R.ground, edge_labels=True)
    per = t.perimeter()
    handles = []
    for i, c in enumerate(R.contacts):
        col = colour(i)
        off = (0.018 + 0.016 * i) * s
        for e, u0, u1 in c["intervals"]:
            a, b = t.point(e, u0), t.point(e, u1)
            o = -t.normal(e) * off
            ax.plot([a[0] + o[0], b[0] + o[0]], [a[1] + o[1], b[1] + o[1]], color=col, lw=5,
                    solid_capstyle="butt", zorder=4)
        if c["chosen"] is not None:
            p = c["chosen"]["point"]
            n = t.normal(c["chosen"]["edge"])
            force_arrow(ax, p, n, 0.17 * s, col)
            ax.plot(*p, "o", ms=8, mfc=col, mec="black", mew=1.0, zorder=9)
            ax.text(*(p - n * 0.22 * s), c["name"], color=col, fontsize=10, fontweight="bold", ha="center",
                    va="center", zorder=8)
        if c["mapped"] is not None:
            m = c["mapped"]
            ax.plot(*m, "o", ms=10, mfc="none", mec=col, mew=1.8, zorder=9)
            if c["chosen"] is not None and np.linalg.norm(m - c["chosen"]["point"]) > 1e-3 * s:
                ax.plot(*zip(m, c["chosen"]["point"]), color=col, lw=0.8, ls=":", zorder=8)
            if c["chosen"] is None:
                ax.text(*(m + np.array([0.0, 0.04]) * s), c["name"] + " (no region)", color=col, fontsize=9,
                        ha="center", va="bottom", zorder=8,
                        bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.85))
        if c["intervals"]:
            edges = ", ".join(f"e{e}" for e, _, _ in c["intervals"])
            lab = f"{c['name']}: {c['length']:.3f} m on {edges} ({c['length'] / per:.0%} of perimeter)"
        else:
            lab = f"{c['name']}: empty"
        handles.append(Line2D([], [], color=col, lw=5, label=lab))
    handles += [Line2D([], [], marker="o", ls="", ms=8, mfc="#aaaaaa", mec="black", label="chosen contact"
                       + (f" ({R.select})" if R.select else "")),
                Line2D([], [], marker="o", ls="", ms=9, mfc="none", mec="#555555", mew=1.6,
                       label="example contact, mapped"),
                Line2D([], [], marker="^", ls="", ms=8, color="black", label="pivot")]
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.11), ncol=1, fontsize=8,
              frameon=False)

    order = [g["name"] for g in R.grasps] + sorted(k for k in R.fmax if k not in {g["name"] for g in R.grasps})
    fmax = {**{g["name"]: g["fmax"] for g in R.grasps}, **R.fmax}
    fm = ", ".join(f"{k} {fmt_num(fmax[k])}" for k in order) or "n/a"
    gb = fmt_num(R.ground_beta) if R.ground else "n/a (no ground)"
    w, h = t.hi - t.lo
    ax.set_title(f"Target ({w:.2f} \u00d7 {h:.2f} m): contact regions\n"
                 f"\u03b2 = {fmt_num(R.beta)},  \u03bc_hand = {fmt_num(R.mu_hand)},  "
                 f"\u03bc_ground = {fmt_num(R.mu_ground)}\n"
                 f"ground \u03b2 = {gb},  F_max: {fm}", fontsize=10)
    if R.feasible:
        status, sc = "feasible", "#1a7f37"
    else:
        why = []
        if R.ground and R.ground_beta is not None and not R.ground_beta >= R.beta:
            why.append(f"ground \u03b2 {fmt_num(R.ground_beta)} < {fmt_num(R.beta)}")
        why += [f"no region for {c['name']}" for c in R.contacts if not c["intervals"]]
        status, sc = "\n".join(["INFEASIBLE"] + why), "#b31b1b"
    ax.text(0.98, 0.02, status, transform=ax.transAxes, ha="right", va="bottom", fontsize=9, fontweight="bold",
            color=sc, bbox=dict(boxstyle="round,pad=0.3", fc="white", ec=sc, lw=1.0), zorder=10)


def plot(R, out):
    fig = plt.figure(figsize=FIGSIZE, dpi=DPI)
    gs = fig.add_gridspec(1, 3, width_ratios=[1.0, 1.45, 1.0], left=0.045, right=0.985, top=0.86, bottom=0.26,
                          wspace=0.22)
    panel_example(fig.add_subplot(gs[0]), R)
    panel_wrenches(fig.add_subplot(gs[1]), R)
    panel_target(fig.add_subplot(gs[2]), R)
    fig.savefig(out, dpi=DPI)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m exemplar.plots.regions",
                                 description="Plot a REGIONS.json (exemplar-plan regions) like the paper's Fig 7.")
    ap.add_argument("regions", help="REGIONS.json written by exemplar-plan regions")
    ap.add_argument("out", help="output PNG")
    return common.cli("plot_regions", ap, lambda a: plot(Regions(load_json(a.regions)), a.out), argv)


if __name__ == "__main__":
    sys.exit(main())
