"""Plot one JOINTS.json (a humanoid's joint trajectories for a manipulation plan) against its limits.

    python -m exemplar.plots.joints JOINTS.json OUT.png

OUT.png: one cell per joint, laid out one row per group (waist, right arm, left
arm; grouped by name, else seven to a row). In each cell the upper panel is
q(t) in degrees with the position limits as dashed lines and the forbidden
region beyond them shaded; the lower panel is qd(t) in deg/s against the
velocity limit (shaded beyond +/- the limit). Samples outside a limit are
drawn in red and the cell's title turns red. Each title gives the closest
approach to a position limit (margin, degrees) and the peak |qd| as a
percentage of the velocity limit.

OUT-torque.png (when the file has torques): per joint, the feedforward torque
tau = tau_id + tau_contact (black), its two parts (inverse dynamics, blue;
the contact forces mapped through the arm's Jacobian, orange) against the
effort limit +/- effort (shaded beyond it), titled with peak |tau| as a
percentage of the limit.

JOINTS.json: {"t": [s], "names": [...], "q": [[rad per joint] per sample],
  "lower": [rad], "upper": [rad]; optional "qd" (rad/s; else differentiated
  from q), "velocity" (rad/s), "tau", "tau_id", "tau_contact" (N m, per
  sample per joint) and "effort" (N m)}. A limit may be null or +/-"inf".

On bad input it prints one line on stderr and exits with status 1.
"""
from __future__ import annotations

import argparse
import math
import pathlib
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

from exemplar.plots.common import InputError, load_json, num, req  # noqa: E402
from exemplar.plots import common  # noqa: E402

COLS = 7
DPI = 100
CELL = (275, 255)  # pixels per joint cell (width, height)
HEADER = 110  # pixels above and below the grid for the title, legend and axis labels
OK_COLOUR = "#1f77b4"
VEL_COLOUR = "#2ca02c"
BAD_COLOUR = "#d62728"
LIMIT_COLOUR = "#555555"
FORBIDDEN = "#f4c7c3"
ID_COLOUR = "#1f77b4"
CONTACT_COLOUR = "#ff7f0e"
GROUP_LABELS = ("waist", "right arm", "left arm")
WAIST_WORDS = {"waist", "torso", "trunk", "chest", "spine", "pelvis", "back", "b"}


def figsize(rows):
    """Figure size in inches for a grid of `rows` rows of joint cells (a quarter pixel over, so the PNG
    has exactly pixels() pixels after matplotlib truncates)."""
    w, h = COLS * CELL[0], rows * CELL[1] + HEADER
    return ((w + 0.25) / DPI, (h + 0.25) / DPI)


def pixels(n_joints, names=None):
    """(width, height) in pixels of the PNGs for these joints."""
    rows = len(grid(names if names is not None else [f"j{i}" for i in range(n_joints)]))
    return COLS * CELL[0], rows * CELL[1] + HEADER


# ----------------------------------------------------------------------------- input

def limit(v, where, default):
    if v is None:
        return default
    return num(v, where)


def matrix(doc, key, n_t, n_j, optional=False):
    if optional and doc.get(key) is None:
        return None
    v = req(doc, key, "")
    if not isinstance(v, list) or len(v) != n_t:
        raise InputError(f"{key}: expected {n_t} samples (one per t), got "
                         f"{len(v) if isinstance(v, list) else type(v).__name__}")
    out = np.empty((n_t, n_j))
    for k, row in enumerate(v):
        if not isinstance(row, list) or len(row) != n_j:
            raise InputError(f"{key}[{k}]: expected {n_j} numbers (one per joint)")
        for j, x in enumerate(row):
            out[k, j] = math.nan if x is None else num(x, f"{key}[{k}][{j}]")
    return out


def per_joint(doc, key, n_j, default, optional=True):
    if optional and doc.get(key) is None:
        return np.full(n_j, default)
    v = req(doc, key, "")
    if not isinstance(v, list) or len(v) != n_j:
        raise InputError(f"{key}: expected {n_j} values (one per joint)")
    return np.array([limit(x, f"{key}[{j}]", default) for j, x in enumerate(v)])


class Joints:
    def __init__(self, doc):
        if not isinstance(doc, dict):
            raise InputError("top level: expected an object")
        t = req(doc, "t", "")
        if not isinstance(t, list) or len(t) < 2:
            raise InputError("t: expected at least 2 sample times")
        self.t = np.array([num(x, f"t[{k}]") for k, x in enumerate(t)])
        if not np.all(np.isfinite(self.t)) or np.any(np.diff(self.t) <= 0):
            raise InputError("t: must be finite and strictly increasing")
        names = req(doc, "names", "")
        if not isinstance(names, list) or not names or not all(isinstance(s, str) for s in names):
            raise InputError("names: expected a non-empty list of strings")
        self.names = names
        nt, nj = len(self.t), len(names)
        self.q = matrix(doc, "q", nt, nj)
        self.lower = per_joint(doc, "lower", nj, -math.inf, optional=False)
        self.upper = per_joint(doc, "upper", nj, math.inf, optional=False)
        bad = np.flatnonzero(self.lower > self.upper)
        if bad.size:
            raise InputError(f"lower[{bad[0]}] > upper[{bad[0]}] ({names[bad[0]]})")
        self.qd = matrix(doc, "qd", nt, nj, optional=True)
        self.qd_derived = self.qd is None
        if self.qd is None:
            self.qd = np.gradient(self.q, self.t, axis=0)
        self.velocity = np.abs(per_joint(doc, "velocity", nj, math.inf))
        self.effort = np.abs(per_joint(doc, "effort", nj, math.inf))
        self.tau_id = matrix(doc, "tau_id", nt, nj, optional=True)
        self.tau_contact = matrix(doc, "tau_contact", nt, nj, optional=True)
        self.tau = matrix(doc, "tau", nt, nj, optional=True)
        if self.tau is None and self.tau_id is not None:
            self.tau = self.tau_id + (self.tau_contact if self.tau_contact is not None else 0.0)

    @property
    def has_torque(self):
        return self.tau is not None


def group_of(name):
    """"waist", "right arm", "left arm" or None, from the joint's name ("r_elbow", "RightElbow", "waist_yaw")."""
    camel = re.match(r"^([rRlL])[A-Z]", name)
    words = [w for w in re.split(r"[^a-z0-9]+", re.sub(r"([a-z])([A-Z])", r"\1_\2", name).lower()) if w]
    if "right" in words or (words and words[0] in ("r", "ra")) or (words and words[-1] == "r") \
            or (camel and camel.group(1) in "rR"):
        return "right arm"
    if "left" in words or (words and words[0] in ("l", "la")) or (words and words[-1] == "l") \
            or (camel and camel.group(1) in "lL"):
        return "left arm"
    if any(w in WAIST_WORDS for w in words):
        return "waist"
    return None


def grid(names):
    """Rows of (group label, [joint indices]): waist / right arm / left arm by name, else 7 per row."""
    groups = {label: [] for label in GROUP_LABELS}
    other = []
    for j, name in enumerate(names):
        g = group_of(name)
        (groups[g] if g else other).append(j)
    if not other and all(len(v) <= COLS for v in groups.values()):
        return [(label, groups[label]) for label in GROUP_LABELS if groups[label]]
    idx = list(range(len(names)))
    return [("", idx[i:i + COLS]) for i in range(0, len(idx), COLS)]


# ----------------------------------------------------------------------------- drawing

def deg(x):
    return np.degrees(x)


def segments_outside(y, lo, hi):
    """y with samples inside [lo, hi] masked (nan), keeping the boundary samples so lines join."""
    out = (y < lo) | (y > hi)
    keep = out.copy()
    keep[1:] |= out[:-1]
    keep[:-1] |= out[1:]
    return np.where(keep, y, np.nan), bool(out.any())


def shade_limits(ax, lo, hi, ylo, yhi):
    """Shade the region beyond finite limits and draw them dashed."""
    if math.isfinite(lo):
        ax.axhspan(min(ylo, lo), lo, color=FORBIDDEN, lw=0, zorder=0)
        ax.axhline(lo, color=LIMIT_COLOUR, ls="--", lw=1.0, zorder=1)
    if math.isfinite(hi):
        ax.axhspan(hi, max(yhi, hi), color=FORBIDDEN, lw=0, zorder=0)
        ax.axhline(hi, color=LIMIT_COLOUR, ls="--", lw=1.0, zorder=1)


def padded(lo, hi, data, frac=0.12):
    vals = [v for v in (lo, hi) if math.isfinite(v)] + [float(np.nanmin(data)), float(np.nanmax(data))]
    a, b = min(vals), max(vals)
    if b - a < 1e-9:
        a, b = a - 1.0, b + 1.0
    pad = frac * (b - a)
    return a - pad, b + pad


def cell_axes(fig, rows, height_ratios):
    """Axes per joint {j: [ax...]} (one sub-panel per height ratio), and an axes over the empty cells of
    the row with the most of them (at least 3), or None: the legend and summary go there."""
    nrows = len(rows)
    spare = max(range(nrows), key=lambda r: (COLS - len(rows[r][1]), -r))
    has_info = COLS - len(rows[spare][1]) >= 3
    top = 1.0 - (0.72 if has_info else 0.95) / fig.get_figheight()
    bottom = 0.45 / fig.get_figheight()
    gs = fig.add_gridspec(nrows, COLS, left=0.045, right=0.995, top=top, bottom=bottom, wspace=0.32, hspace=0.42)
    out = {}
    info = None
    if has_info:
        info = fig.add_subplot(gs[spare, len(rows[spare][1]):])
        info.axis("off")
    for r, (label, idx) in enumerate(rows):
        for c, j in enumerate(idx):
            sub = gs[r, c].subgridspec(len(height_ratios), 1, height_ratios=height_ratios, hspace=0.08)
            axs = [fig.add_subplot(sub[0])]
            for i in range(1, len(height_ratios)):
                axs.append(fig.add_subplot(sub[i], sharex=axs[0]))
            out[j] = axs
        if label:
            first = out[idx[0]][0]
            first.annotate(label, xy=(0, 0.5), xycoords="axes fraction", xytext=(-52, 0),
                           textcoords="offset points", rotation=90, ha="center", va="center", fontsize=12,
                           fontweight="bold")
    return out, info


def header(fig, info, title, handles, lines):
    """The title; the legend and the summary lines in the spare cells, else the legend under the title."""
    h = fig.get_figheight()
    fig.suptitle(title, x=0.01, ha="left", y=1.0 - 0.12 / h, va="top", fontsize=13)
    if info is not None:
        info.legend(handles=handles, loc="upper left", ncol=2, fontsize=10, frameon=False,
                    bbox_to_anchor=(0.04, 1.0))
        info.text(0.04, 0.52, "\n".join(lines), transform=info.transAxes, ha="left", va="top", fontsize=9.5,
                  family="monospace")
    else:
        fig.legend(handles=handles, loc="upper left", bbox_to_anchor=(0.01, 1.0 - 0.42 / h), ncol=len(handles),
                   fontsize=10, frameon=False)


def plot_positions(J, out):
    rows = grid(J.names)
    fig = plt.figure(figsize=figsize(len(rows)), dpi=DPI)
    axes, info = cell_axes(fig, rows, [2.0, 1.0])
    worst, vpcts = [], []
    for j, (axq, axv) in axes.items():
        q, qd = deg(J.q[:, j]), deg(J.qd[:, j])
        lo, hi = deg(J.lower[j]), deg(J.upper[j])
        ylo, yhi = padded(lo, hi, q)
        shade_limits(axq, lo, hi, ylo, yhi)
        axq.plot(J.t, q, color=OK_COLOUR, lw=1.6, zorder=2)
        bad_q, over_q = segments_outside(q, lo, hi)
        axq.plot(J.t, bad_q, color=BAD_COLOUR, lw=2.2, zorder=3)
        axq.set_ylim(ylo, yhi)
        vmax = deg(J.velocity[j])
        vlo, vhi = padded(-vmax, vmax, qd, 0.1)
        shade_limits(axv, -vmax, vmax, vlo, vhi)
        axv.plot(J.t, qd, color=VEL_COLOUR, lw=1.2, zorder=2)
        bad_v, over_v = segments_outside(qd, -vmax, vmax)
        axv.plot(J.t, bad_v, color=BAD_COLOUR, lw=2.0, zorder=3)
        axv.set_ylim(vlo, vhi)
        margins = [m for m in (float(np.nanmin(q)) - lo, hi - float(np.nanmax(q))) if math.isfinite(m)]
        margin = min(margins) if margins else math.inf
        vpct = 100.0 * float(np.nanmax(np.abs(qd))) / vmax if math.isfinite(vmax) and vmax > 0 else None
        parts = [f"margin {margin:+.1f}\u00b0" if math.isfinite(margin) else "no limits"]
        if vpct is not None:
            parts.append(f"|qd| {vpct:.0f}%")
        bad = over_q or over_v
        axq.set_title(f"{J.names[j]}\n{',  '.join(parts)}", fontsize=8.5, color=BAD_COLOUR if bad else "black",
                      fontweight="bold" if bad else "normal", pad=3)
        axq.tick_params(labelbottom=False, labelsize=7.5)
        axv.tick_params(labelsize=7.5)
        axq.grid(True, alpha=0.3)
        axv.grid(True, alpha=0.3)
        axv.set_xlabel("t (s)", fontsize=8, labelpad=1)
        axq.set_xlim(J.t[0], J.t[-1])
        worst.append((margin, J.names[j]))
        vpcts.append((vpct, J.names[j]))
        if j == rows[0][1][0]:
            axq.set_ylabel("q (deg)", fontsize=8.5)
            axv.set_ylabel("qd (deg/s)", fontsize=8.5)
    n_bad = sum(1 for m, _ in worst if m < 0)
    m, name = min(worst)
    title = (f"Joint trajectories against limits \u2014 {len(J.names)} joints, {J.t[-1] - J.t[0]:.2f} s;  "
             f"closest to a limit: {name} ({m:+.1f}\u00b0);  "
             f"{n_bad} joint{'s' if n_bad != 1 else ''} outside position limits"
             + ("  (qd by finite differences)" if J.qd_derived else ""))
    handles = [Line2D([], [], color=OK_COLOUR, lw=1.6, label="q (deg)"),
               Line2D([], [], color=VEL_COLOUR, lw=1.2, label="qd (deg/s)"),
               Line2D([], [], color=LIMIT_COLOUR, ls="--", lw=1.0, label="limit"),
               Patch(color=FORBIDDEN, label="beyond the limit"),
               Line2D([], [], color=BAD_COLOUR, lw=2.2, label="violation")]
    lines = ["smallest position margins:"] + [f"  {nm:<20s} {mg:+7.1f}\u00b0" for mg, nm in sorted(worst)[:4]]
    vel = sorted(((p, nm) for p, nm in vpcts if p is not None), reverse=True)[:3]
    if vel:
        lines += ["highest speed / limit:"] + [f"  {nm:<20s} {p:6.0f}%" for p, nm in vel]
    header(fig, info, title, handles, lines)
    fig.savefig(out, dpi=DPI)
    plt.close(fig)


def plot_torques(J, out):
    rows = grid(J.names)
    fig = plt.figure(figsize=figsize(len(rows)), dpi=DPI)
    axes, info = cell_axes(fig, rows, [1.0])
    worst = []
    for j, (ax,) in axes.items():
        tau = J.tau[:, j]
        series = [tau] + [s[:, j] for s in (J.tau_id, J.tau_contact) if s is not None]
        lim = J.effort[j]
        ylo, yhi = padded(-lim, lim, np.concatenate(series), 0.1)
        shade_limits(ax, -lim, lim, ylo, yhi)
        if J.tau_id is not None:
            ax.plot(J.t, J.tau_id[:, j], color=ID_COLOUR, lw=1.1, zorder=2)
        if J.tau_contact is not None:
            ax.plot(J.t, J.tau_contact[:, j], color=CONTACT_COLOUR, lw=1.1, zorder=2)
        ax.plot(J.t, tau, color="black", lw=1.7, zorder=3)
        bad_tau, over = segments_outside(tau, -lim, lim)
        ax.plot(J.t, bad_tau, color=BAD_COLOUR, lw=2.4, zorder=4)
        ax.set_ylim(ylo, yhi)
        ax.set_xlim(J.t[0], J.t[-1])
        peak = float(np.nanmax(np.abs(tau)))
        pct = 100.0 * peak / lim if math.isfinite(lim) and lim > 0 else None
        txt = f"peak |\u03c4| {peak:.1f} N m" + (f" = {pct:.0f}% of {lim:g}" if pct is not None else "")
        ax.set_title(f"{J.names[j]}\n{txt}", fontsize=8.5, color=BAD_COLOUR if over else "black",
                     fontweight="bold" if over else "normal", pad=3)
        ax.tick_params(labelsize=7.5)
        ax.grid(True, alpha=0.3)
        ax.set_xlabel("t (s)", fontsize=8, labelpad=1)
        worst.append((pct if pct is not None else -1.0, J.names[j]))
        if j == rows[0][1][0]:
            ax.set_ylabel("torque (N m)", fontsize=8.5)
    pct, name = max(worst)
    n_bad = sum(1 for p, _ in worst if p > 100.0)
    title = (f"Feedforward joint torques against effort limits \u2014 highest: {name} "
             + (f"({pct:.0f}% of its limit)" if pct >= 0 else "(no limits)")
             + f";  {n_bad} joint{'s' if n_bad != 1 else ''} over the limit")
    handles = [Line2D([], [], color="black", lw=1.7, label="\u03c4 = \u03c4_id + \u03c4_contact")]
    if J.tau_id is not None:
        handles.append(Line2D([], [], color=ID_COLOUR, lw=1.1, label="\u03c4_id (inverse dynamics)"))
    if J.tau_contact is not None:
        handles.append(Line2D([], [], color=CONTACT_COLOUR, lw=1.1, label="\u03c4_contact (J\u1d40 f)"))
    handles += [Line2D([], [], color=LIMIT_COLOUR, ls="--", lw=1.0, label="\u00b1 effort limit"),
                Patch(color=FORBIDDEN, label="beyond the limit"),
                Line2D([], [], color=BAD_COLOUR, lw=2.4, label="over the limit")]
    lines = ["highest torque / effort limit:"] + [f"  {nm:<20s} {p:6.0f}%" for p, nm in
                                                  sorted(worst, reverse=True)[:5] if p >= 0]
    header(fig, info, title, handles, lines)
    fig.savefig(out, dpi=DPI)
    plt.close(fig)


def torque_path(out):
    p = pathlib.Path(out)
    return p.with_name(f"{p.stem}-torque{p.suffix or '.png'}")


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m exemplar.plots.joints",
                                 description="Plot a JOINTS.json (joint trajectories of a plan) against the joint "
                                             "limits; also OUT-torque.png when the file has torques.")
    ap.add_argument("joints", help="JOINTS.json written by the planner")
    ap.add_argument("out", help="output PNG (the torque figure goes beside it as <name>-torque.png)")
    def draw(a):
        J = Joints(load_json(a.joints))
        plot_positions(J, a.out)
        if J.has_torque:
            plot_torques(J, torque_path(a.out))

    return common.cli("plot_joints", ap, draw, argv)


if __name__ == "__main__":
    sys.exit(main())
