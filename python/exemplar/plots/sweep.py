"""Plot one SWEEP.json (contact-region size as one parameter varies), like the paper's Figs 8 and 9.

    python -m exemplar.plots.sweep SWEEP.json OUT.png [--fraction]

"vary": "aspect"  Fig 8 left: the pivot-to-COM angles that admit a plan, as a
                  quarter-circle fan about the pivot (green: a plan exists, grey:
                  none), with small box sketches at a few angles; beside it the
                  region length of each contact against the angle.
"vary": "mu"      Fig 9 left: region length of each contact against mu_hand.
"vary": "beta"    Fig 9 right: region length of each contact against 1/beta (the
                  allowed contact force as a multiple of the example's). When
                  x_label does not say "1/", x is taken to be beta itself.
Below each length plot, the ground's beta against the required beta (when the
sweep has a ground). Infeasible points are hollow and lie on grey bands.
--fraction plots the region length as a fraction of the target's perimeter.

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
from matplotlib.patches import Patch, Polygon, Rectangle, Wedge  # noqa: E402

from exemplar.plots.common import InputError, colour, fmt_num, load_json, num, opt_num, req  # noqa: E402
from exemplar.plots import common  # noqa: E402

DPI = 100
FIGSIZES = {"aspect": (15.0, 6.5), "mu": (9.0, 7.0), "beta": (9.0, 7.0)}  # inches


def pixels(vary):
    """(width, height) in pixels of the PNG drawn for a sweep of `vary`."""
    w, h = FIGSIZES[vary]
    return int(w * DPI), int(h * DPI)


FEASIBLE = "#4caf50"
INFEASIBLE = "#bdbdbd"
BAND = "#ececec"


class Sweep:
    def __init__(self, doc):
        if not isinstance(doc, dict):
            raise InputError("top level: expected an object")
        self.vary = req(doc, "vary", "")
        if self.vary not in FIGSIZES:
            raise InputError(f"vary: expected one of {', '.join(FIGSIZES)}, got {self.vary!r}")
        self.x_label = str(doc.get("x_label") or self.vary)
        names = req(doc, "contacts", "")
        if not isinstance(names, list):
            raise InputError("contacts: expected a list of names")
        self.names = [str(n) for n in names]
        q = doc.get("quality") or {}
        self.beta = opt_num(q.get("beta"), "quality.beta")
        self.mu_hand = opt_num(q.get("mu_hand"), "quality.mu_hand")
        self.mu_ground = opt_num(q.get("mu_ground"), "quality.mu_ground")
        self.ground = bool(q.get("ground", True))
        pts = req(doc, "points", "")
        if not isinstance(pts, list) or not pts:
            raise InputError("points: expected a non-empty list")
        rows = []
        for k, p in enumerate(pts):
            w = f"points[{k}]"
            x = num(req(p, "x", w), f"{w}.x")
            lengths = req(p, "lengths", w)
            if not isinstance(lengths, list) or len(lengths) != len(self.names):
                raise InputError(f"{w}.lengths: expected {len(self.names)} numbers (one per contact)")
            lengths = [num(v, f"{w}.lengths[{m}]") for m, v in enumerate(lengths)]
            fr = p.get("fractions")
            if fr is not None:
                if not isinstance(fr, list) or len(fr) != len(self.names):
                    raise InputError(f"{w}.fractions: expected {len(self.names)} numbers (one per contact)")
                fr = [num(v, f"{w}.fractions[{m}]") for m, v in enumerate(fr)]
            rows.append((x, bool(req(p, "feasible", w)), opt_num(p.get("ground_beta"), f"{w}.ground_beta"),
                         lengths, fr))
        rows.sort(key=lambda r: r[0])
        self.x = np.array([r[0] for r in rows])
        self.feasible = np.array([r[1] for r in rows])
        self.ground_beta = [r[2] for r in rows]
        self.lengths = np.array([r[3] for r in rows]).reshape(len(rows), len(self.names))
        self.fractions = (np.array([r[4] for r in rows]) if all(r[4] is not None for r in rows) else None)
        self.x_is_inverse = True
        if self.vary == "beta":
            lab = self.x_label.replace(" ", "").lower()
            self.x_is_inverse = "1/" in lab or "inverse" in lab
            if not self.x_is_inverse:
                if np.any(self.x <= 0):
                    raise InputError("points: beta must be positive")
                order = np.argsort(1.0 / self.x)
                self.x = (1.0 / self.x)[order]
                self.feasible = self.feasible[order]
                self.ground_beta = [self.ground_beta[k] for k in order]
                self.lengths = self.lengths[order]
                if self.fractions is not None:
                    self.fractions = self.fractions[order]


def cells(x):
    """Boundaries of the cells around the sample points (midpoints; ends extended by half a step)."""
    if len(x) == 1:
        return np.array([x[0] - 0.5, x[0] + 0.5])
    mid = 0.5 * (x[1:] + x[:-1])
    return np.concatenate([[x[0] - (mid[0] - x[0])], mid, [x[-1] + (x[-1] - mid[-1])]])


def runs(mask):
    """(start, end) index pairs of the runs of True in mask, end exclusive."""
    out, k = [], 0
    while k < len(mask):
        if mask[k]:
            j = k
            while j < len(mask) and mask[j]:
                j += 1
            out.append((k, j))
            k = j
        else:
            k += 1
    return out


def xlim(ax, S):
    span = float(S.x[-1] - S.x[0]) or 1.0
    ax.set_xlim(S.x[0] - 0.04 * span, S.x[-1] + 0.04 * span)


def infeasible_bands(ax, S):
    edges = cells(S.x)
    for a, b in runs(~S.feasible):
        ax.axvspan(edges[a], edges[b], color=BAND, zorder=0, lw=0)


def marker_size(S):
    return 6.0 if len(S.x) <= 30 else (4.0 if len(S.x) <= 60 else 3.0)


def lengths_plot(ax, S, fraction, xlabel):
    values = S.lengths
    ms = marker_size(S)
    ylabel = "region length (m)"
    if fraction:
        if S.fractions is None:
            raise InputError("points: --fraction needs \"fractions\" in every point")
        values, ylabel = S.fractions * 100.0, "region length (% of target perimeter)"
    infeasible_bands(ax, S)
    for i, name in enumerate(S.names):
        col = colour(i)
        y = values[:, i]
        ax.plot(S.x, y, color=col, lw=1.8, zorder=3)
        ax.plot(S.x[S.feasible], y[S.feasible], "o", ms=ms, color=col, mec="black", mew=0.6, zorder=4)
        ax.plot(S.x[~S.feasible], y[~S.feasible], "o", ms=ms, mfc="white", mec=col, mew=1.2, zorder=4)
    handles = [Line2D([], [], color=colour(i), lw=1.8, marker="o", ms=6, mec="black", mew=0.6, label=n)
               for i, n in enumerate(S.names)]
    handles.append(Line2D([], [], ls="", marker="o", ms=6, mfc="white", mec="#555555", mew=1.4,
                          label="no plan (infeasible)"))
    if (~S.feasible).any():
        handles.append(Patch(facecolor=BAND, edgecolor="none", label="infeasible range"))
    ax.legend(handles=handles, fontsize=8, loc="best", framealpha=0.9)
    ax.set_ylabel(ylabel)
    ax.set_ylim(bottom=0.0, top=max(float(np.nanmax(values)) * 1.15, 1e-3) if np.isfinite(values).any() else 1.0)
    ax.grid(True, color="#e6e6e6", lw=0.6, zorder=0)
    xlim(ax, S)
    if xlabel:
        ax.set_xlabel(xlabel)


def has_ground(S):
    return S.ground and any(g is not None for g in S.ground_beta)


def ground_plot(ax, S, xlabel):
    """Ground beta against the required beta; +/-inf clipped to the frame with arrow markers."""
    infeasible_bands(ax, S)
    gb = np.array([np.nan if g is None else g for g in S.ground_beta], dtype=float)
    finite = gb[np.isfinite(gb)]
    if S.vary == "beta":
        req_beta = 1.0 / S.x
    else:
        req_beta = np.full_like(S.x, np.nan if S.beta is None else S.beta)
    ref = np.concatenate([finite, req_beta[np.isfinite(req_beta)], [0.0, 1.0]])
    lo, hi = float(ref.min()), float(ref.max())
    span = max(hi - lo, 0.2)
    lo, hi = lo - 0.12 * span, hi + 0.12 * span
    ok = np.isfinite(gb)
    ax.plot(S.x[ok], gb[ok], "-", color="#5d4037", lw=1.4, zorder=3)
    for k in range(len(S.x)):
        g = gb[k]
        if np.isnan(g):
            continue
        mfc = "#5d4037" if S.feasible[k] else "white"
        if np.isinf(g):
            ax.plot(S.x[k], hi if g > 0 else lo, "^" if g > 0 else "v", ms=marker_size(S) + 1, mfc=mfc,
                    mec="#5d4037", clip_on=False, zorder=4)
        else:
            ax.plot(S.x[k], g, "o", ms=marker_size(S) - 1, mfc=mfc, mec="#5d4037", zorder=4)
    if np.isfinite(req_beta).any():
        ax.plot(S.x, req_beta, "--", color="#b31b1b", lw=1.2, zorder=2)
    ax.set_ylim(lo, hi)
    xlim(ax, S)
    ax.set_ylabel("ground \u03b2")
    ax.grid(True, color="#e6e6e6", lw=0.6, zorder=0)
    handles = [Line2D([], [], color="#5d4037", marker="o", ms=5, lw=1.4, label="ground \u03b2 of the target"),
               Line2D([], [], color="#b31b1b", ls="--", lw=1.2, label="required \u03b2")]
    if np.isinf(gb).any():
        handles.append(Line2D([], [], ls="", marker="v", ms=7, mfc="white", mec="#5d4037",
                              label="\u00b1\u221e (off scale)"))
    ax.legend(handles=handles, fontsize=8, loc="best", framealpha=0.9)
    ax.set_xlabel(xlabel)


def box_sketch(ax, corner, alpha_deg, diag, feasible):
    """A box in its resting pose with its pivot (bottom-left) at `corner` and pivot-to-COM angle alpha."""
    a = math.radians(alpha_deg)
    w, h = diag * math.cos(a), diag * math.sin(a)
    x, y = corner
    col = "#2e7d32" if feasible else "#757575"
    ax.add_patch(Rectangle((x, y), w, h, facecolor="white", edgecolor=col, lw=1.4, zorder=5))
    ax.plot([x, x + w / 2], [y, y + h / 2], color=col, lw=0.8, ls=":", zorder=6)
    ax.plot(x + w / 2, y + h / 2, "o", ms=3.5, color=col, zorder=6)
    t = 0.035
    ax.add_patch(Polygon([[x, y], [x - 0.6 * t, y - t], [x + 0.6 * t, y - t]], closed=True, color="black", zorder=6))


def pick_sketch_angles(S, n=5, min_sep=11.0):
    """A few sample indices to sketch: the sweep's ends and the ends of each feasible run first, then
    evenly spread ones, skipping any closer than min_sep degrees to one already taken."""
    last = len(S.x) - 1
    first = [0, last]
    for a, b in runs(S.feasible):
        first += [a, b - 1]
    rest = [int(k) for k in np.linspace(0, last, n).round()]
    chosen = []
    for k in first + rest:
        if len(chosen) < n + 1 and all(abs(S.x[k] - S.x[j]) >= min_sep for j in chosen):
            chosen.append(k)
    return sorted(chosen)


def fan_plot(ax, S):
    """Fig 8 left: the fan of pivot-to-COM angles about the pivot."""
    edges = np.clip(cells(S.x), -5.0, 180.0)
    if len(S.x) > 1:
        edges[0] = max(edges[0], S.x[0] - 0.5 * (S.x[1] - S.x[0]))
    R = 1.0
    for a, b in runs(S.feasible):  # one wedge per run, so dense sweeps stay clean
        ax.add_patch(Wedge((0, 0), R, edges[a], edges[b], facecolor=FEASIBLE, edgecolor="none", zorder=2))
    for a, b in runs(~S.feasible):
        ax.add_patch(Wedge((0, 0), R, edges[a], edges[b], facecolor=INFEASIBLE, edgecolor="none", zorder=2))
    ax.add_patch(Wedge((0, 0), R, 0.0, 90.0, facecolor="none", edgecolor="#888888", lw=0.8, zorder=1))
    if len(S.x) <= 30:  # sample rays
        for k in range(len(S.x)):
            a = math.radians(S.x[k])
            ax.plot([0, R * math.cos(a)], [0, R * math.sin(a)], color="white", lw=0.5, zorder=3)
    # angle ticks along the arc
    lo, hi = edges[0], edges[-1]
    for t in range(int(math.ceil(lo / 15.0)) * 15, int(math.floor(hi / 15.0)) * 15 + 1, 15):
        a = math.radians(t)
        ax.plot([R * math.cos(a), 1.03 * R * math.cos(a)], [R * math.sin(a), 1.03 * R * math.sin(a)],
                color="#444444", lw=0.8)
        ax.text(0.9 * R * math.cos(a), 0.9 * R * math.sin(a), f"{t}\u00b0", fontsize=8, ha="center",
                va="center", color="#222222", zorder=4)
    # feasible ranges, spelled out
    texts = [f"{S.x[a]:.0f}\u00b0\u2013{S.x[b - 1]:.0f}\u00b0" if b - a > 1 else f"{S.x[a]:.0f}\u00b0"
             for a, b in runs(S.feasible)]
    summary = ("plan exists for " + ", ".join(texts)) if texts else "no angle admits a plan"
    # sketches just outside the arc
    diag = 0.26
    for k in pick_sketch_angles(S):
        a = math.radians(S.x[k])
        c = np.array([math.cos(a), math.sin(a)]) * (R + 0.1)  # the sketch's pivot, on the ray outside the arc
        box_sketch(ax, c, S.x[k], diag, S.feasible[k])
        w, h = diag * math.cos(a), diag * math.sin(a)
        ax.text(c[0] + w / 2, c[1] + h + 0.03, f"{S.x[k]:.0f}\u00b0\nh/w {math.tan(a):.2g}", fontsize=7,
                ha="center", va="bottom", color="#2e7d32" if S.feasible[k] else "#616161", zorder=6)
    # ground, pivot
    ax.plot([-0.25, 1.5], [0, 0], color="black", lw=1.2, zorder=1)
    ax.add_patch(Rectangle((-0.25, -0.05), 1.75, 0.05, facecolor="none", edgecolor="#999999", hatch="////", lw=0))
    t = 0.06
    ax.add_patch(Polygon([[0, 0], [-0.6 * t, -t], [0.6 * t, -t]], closed=True, color="black", zorder=6))
    ax.annotate("", xy=(R * math.cos(math.radians(8)), R * math.sin(math.radians(8))), xytext=(0, 0),
                arrowprops=dict(arrowstyle="<->", color="#333333", lw=0.8), zorder=4)
    ax.text(0.5 * R, 0.085, "L = |c \u2212 pivot|  (any scale)", fontsize=7, ha="center", va="bottom",
            rotation=8, color="#333333", zorder=5)
    ax.set_xlim(-0.3, 1.55)
    ax.set_ylim(-0.12, 1.55)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title("Pivot-to-COM angles that admit a plan\n" + summary, fontsize=10)
    ax.legend(handles=[Patch(facecolor=FEASIBLE, label="plan exists"), Patch(facecolor=INFEASIBLE, label="no plan")],
              loc="upper right", fontsize=8, frameon=False)


def subtitle(S):
    parts = []
    if S.vary != "beta" and S.beta is not None:
        parts.append(f"\u03b2 = {fmt_num(S.beta)}")
    if S.vary != "mu" and S.mu_hand is not None:
        parts.append(f"\u03bc_hand = {fmt_num(S.mu_hand)}")
    if S.ground and S.mu_ground is not None:
        parts.append(f"\u03bc_ground = {fmt_num(S.mu_ground)}")
    if not S.ground:
        parts.append("no ground (pure grasp)")
    return ",  ".join(parts)


def plot(S, out, fraction):
    fig = plt.figure(figsize=FIGSIZES[S.vary], dpi=DPI)
    ground = has_ground(S)
    if S.vary == "aspect":
        gs = fig.add_gridspec(2 if ground else 1, 2, width_ratios=[1.0, 1.25],
                              height_ratios=[2.2, 1.0] if ground else [1.0],
                              left=0.02, right=0.985, top=0.86, bottom=0.1, wspace=0.12, hspace=0.08)
        fan_plot(fig.add_subplot(gs[:, 0]), S)
        ax = fig.add_subplot(gs[0, 1])
        xlabel = S.x_label
        title = "Region size vs aspect ratio (cf. Fig 8)"
    else:
        gs = fig.add_gridspec(2 if ground else 1, 1, height_ratios=[2.2, 1.0] if ground else [1.0],
                              left=0.1, right=0.97, top=0.88, bottom=0.09, hspace=0.08)
        ax = fig.add_subplot(gs[0, 0])
        if S.vary == "mu":
            xlabel = S.x_label
            title = "Region size vs hand/object friction (cf. Fig 9 left)"
        else:
            xlabel = S.x_label if S.x_is_inverse else "1/\u03b2  (allowed contact force, multiple of the example's)"
            title = "Region size vs allowed contact force (cf. Fig 9 right)"
    lengths_plot(ax, S, fraction, None if ground else xlabel)
    if ground:
        gax = fig.add_subplot(gs[1, -1], sharex=ax)
        plt.setp(ax.get_xticklabels(), visible=False)
        ground_plot(gax, S, xlabel)
    fig.suptitle(f"{title}\n{subtitle(S)}", fontsize=11)
    fig.savefig(out, dpi=DPI)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m exemplar.plots.sweep",
                                 description="Plot a SWEEP.json like the paper's Fig 8 left / Fig 9.")
    ap.add_argument("sweep", help="SWEEP.json")
    ap.add_argument("out", help="output PNG")
    ap.add_argument("--fraction", action="store_true", help="plot region length as a fraction of the perimeter")
    return common.cli("plot_sweep", ap, lambda a: plot(Sweep(load_json(a.sweep)), a.out, a.fraction), argv)


if __name__ == "__main__":
    sys.exit(main())
