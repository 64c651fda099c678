"""Plot one COVERAGE.json (`exemplar-plan coverage`, docs/strategy-library.md):
which boxes each strategy of a library serves and which strategy wins.

    python -m exemplar.plots.coverage COVERAGE.json OUT.png

One panel per strategy over pivot-to-COM angle (x) and mu_hand (y): feasible
cells shaded by their region margin (cm), refused cells grey and hatched.
Then the library's panel: each cell coloured by the winning strategy, its
opacity by the winner's lead over the runner-up (full opacity at the largest
lead on the map), cells no strategy serves hatched.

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
from matplotlib.colors import to_rgba  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

from exemplar.plots import common  # noqa: E402
from exemplar.plots.common import InputError, colour, load_json, num, req  # noqa: E402

DPI = 100
REFUSED = "#d9d9d9"
MARGIN_CMAP = "viridis"
MIN_ALPHA = 0.35  # the library panel's opacity at zero lead (a tie)


def grid(doc, key, where, shape, cast):
    rows = req(doc, key, where)
    if not isinstance(rows, list) or len(rows) != shape[0]:
        raise InputError(f"{where}.{key}: expected {shape[0]} rows (one per mu_hand)")
    out = []
    for i, row in enumerate(rows):
        if not isinstance(row, list) or len(row) != shape[1]:
            raise InputError(f"{where}.{key}[{i}]: expected {shape[1]} values (one per angle)")
        out.append([cast(v, f"{where}.{key}[{i}][{j}]") for j, v in enumerate(row)])
    return out


def margin_or_nan(v, where):
    return math.nan if v is None else num(v, where)


class Coverage:
    def __init__(self, doc):
        if not isinstance(doc, dict):
            raise InputError("top level: expected an object")
        self.angles = np.array([num(v, f"angles_deg[{k}]") for k, v in enumerate(req(doc, "angles_deg", ""))])
        self.mu = np.array([num(v, f"mu_hand[{k}]") for k, v in enumerate(req(doc, "mu_hand", ""))])
        if not len(self.angles) or not len(self.mu):
            raise InputError("angles_deg, mu_hand: expected non-empty lists")
        shape = (len(self.mu), len(self.angles))
        self.beta = num(doc.get("beta", 0.5), "beta")
        self.half_diagonal = num(doc.get("half_diagonal_m", math.nan), "half_diagonal_m")
        strategies = req(doc, "strategies", "")
        if not isinstance(strategies, list) or not strategies:
            raise InputError("strategies: expected a non-empty list")
        self.names, self.feasible, self.margin = [], [], []
        for k, s in enumerate(strategies):
            w = f"strategies[{k}]"
            self.names.append(str(req(s, "name", w)))
            self.feasible.append(np.array(grid(s, "feasible", w, shape, lambda v, _: bool(v))))
            self.margin.append(np.array(grid(s, "margin_m", w, shape, margin_or_nan)))
        lib = req(doc, "library_map", "")
        index = {n: i for i, n in enumerate(self.names)}

        def winner(v, where):
            if v is None:
                return -1
            if v not in index:
                raise InputError(f"{where}: {v!r} is not one of the strategies")
            return index[v]

        self.winner = np.array(grid(lib, "winner", "library_map", shape, winner))
        self.lead = np.array(grid(lib, "lead_m", "library_map", shape, margin_or_nan))


def edges(x):
    """Cell boundaries around sample points (midpoints; the ends half a step out)."""
    if len(x) == 1:
        return np.array([x[0] - 0.5, x[0] + 0.5])
    mid = 0.5 * (x[1:] + x[:-1])
    return np.concatenate([[x[0] - (mid[0] - x[0])], mid, [x[-1] + (x[-1] - mid[-1])]])


def hatch_cells(ax, C, mask):
    """Grey hatched rectangles over the cells where mask is true (one per run along each row)."""
    xe, ye = edges(C.angles), edges(C.mu)
    for i in range(mask.shape[0]):
        j = 0
        while j < mask.shape[1]:
            if not mask[i, j]:
                j += 1
                continue
            k = j
            while k < mask.shape[1] and mask[i, k]:
                k += 1
            ax.add_patch(plt.Rectangle((xe[j], ye[i]), xe[k] - xe[j], ye[i + 1] - ye[i], facecolor=REFUSED,
                                       edgecolor="#9e9e9e", hatch="///", lw=0, zorder=1))
            j = k


def frame(ax, C, title):
    xe, ye = edges(C.angles), edges(C.mu)
    ax.set_xlim(xe[0], xe[-1])
    ax.set_ylim(ye[0], ye[-1])
    ax.set_xlabel("pivot-to-COM angle (deg)")
    ax.set_ylabel("\u03bc_hand")
    ax.set_title(title, fontsize=10)


def strategy_panel(ax, C, k, vmax):
    feasible = C.feasible[k]
    hatch_cells(ax, C, ~feasible)
    values = np.where(feasible, C.margin[k] * 100.0, np.nan)
    mesh = ax.pcolormesh(edges(C.angles), edges(C.mu), np.ma.masked_invalid(values), cmap=MARGIN_CMAP, vmin=0.0,
                         vmax=vmax, shading="flat", zorder=2)
    frame(ax, C, f"{C.names[k]}: {int(feasible.sum())} of {feasible.size} cells")
    return mesh


def library_panel(ax, C):
    n_mu, n_a = C.winner.shape
    lead = np.nan_to_num(C.lead, nan=0.0)
    top = float(lead.max()) if lead.size and lead.max() > 0 else 1.0
    rgba = np.zeros((n_mu, n_a, 4))
    for i in range(n_mu):
        for j in range(n_a):
            w = C.winner[i, j]
            if w >= 0:
                r, g, b, _ = to_rgba(colour(w))
                rgba[i, j] = (r, g, b, MIN_ALPHA + (1.0 - MIN_ALPHA) * lead[i, j] / top)
    hatch_cells(ax, C, C.winner < 0)
    xe, ye = edges(C.angles), edges(C.mu)
    ax.imshow(rgba, origin="lower", extent=(xe[0], xe[-1], ye[0], ye[-1]), aspect="auto", interpolation="nearest",
              zorder=2)
    covered = int((C.winner >= 0).sum())
    frame(ax, C, f"library: winner per cell ({covered} of {C.winner.size} cells)\n"
                 f"opacity: lead over the runner-up (full at {top * 100:.1f} cm)")
    handles = [Patch(facecolor=colour(k), label=n) for k, n in enumerate(C.names)]
    handles.append(Patch(facecolor=REFUSED, edgecolor="#9e9e9e", hatch="///", label="no strategy"))
    ax.legend(handles=handles, fontsize=7, loc="upper right", framealpha=0.9)


def plot(C, out):
    panels = len(C.names) + 1
    cols = min(3, panels)
    rows = math.ceil(panels / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(5.2 * cols, 4.4 * rows), dpi=DPI, squeeze=False,
                             layout="constrained")
    flat = axes.ravel()
    margins = np.concatenate([np.where(f, m, np.nan).ravel() for f, m in zip(C.feasible, C.margin)])
    vmax = float(np.nanmax(margins)) * 100.0 if np.isfinite(margins).any() else 1.0
    mesh = None
    for k in range(len(C.names)):
        mesh = strategy_panel(flat[k], C, k, vmax) or mesh
    library_panel(flat[len(C.names)], C)
    for ax in flat[panels:]:
        ax.axis("off")
    if mesh is not None:
        fig.colorbar(mesh, ax=list(flat[:len(C.names)]), shrink=0.6, aspect=30, label="region margin (cm)")
    size = f", box half-diagonal {C.half_diagonal:.3g} m" if math.isfinite(C.half_diagonal) else ""
    fig.suptitle(f"Strategy coverage: region stage at \u03b2 = {C.beta:g}{size}", fontsize=11)
    fig.savefig(out, dpi=DPI)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m exemplar.plots.coverage", allow_abbrev=False,
                                 description="Plot a COVERAGE.json: each strategy's cells and the library's winners.")
    ap.add_argument("coverage", help="COVERAGE.json (exemplar-plan coverage -o)")
    ap.add_argument("out", help="output PNG")
    return common.cli("plot_coverage", ap, lambda a: plot(Coverage(load_json(a.coverage)), a.out), argv)


if __name__ == "__main__":
    sys.exit(main())
