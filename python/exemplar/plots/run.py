"""Planned against measured for one closed-loop run: the box angle about the
pivot, and each hand's contact force magnitude, over time.

    python -m exemplar.plots.run RUN.npz OUT.png

RUN.npz holds: t_plan, theta_plan, force_plan (n, 2) from the plan table;
t, theta, force (m, 2) from the simulator's truth; t_start (plan start in
truth time) and optionally tumble_angle and title (a string array).
"""
from __future__ import annotations

import argparse
import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from exemplar.plots import common  # noqa: E402

HAND = ("right hand", "left hand")
COLOURS = ("tab:blue", "tab:red")


def plot(run: dict, out: str) -> None:
    t0 = float(run["t_start"])
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(11, 7), sharex=True, gridspec_kw={"height_ratios": [1, 1]})
    ax.plot(run["t_plan"], np.degrees(run["theta_plan"]), "k--", lw=1.5, label="planned (Eq 13)")
    ax.plot(np.asarray(run["t"]) - t0, np.degrees(run["theta"]), color="tab:green", lw=1.8, label="measured (truth)")
    if "tumble_angle" in run:
        ax.axhline(math.degrees(float(run["tumble_angle"])), color="grey", lw=0.8, ls=":")
        ax.axhspan(math.degrees(float(run["tumble_angle"])) - 3, math.degrees(float(run["tumble_angle"])) + 3,
                   color="tab:green", alpha=0.08, label="success band +/- 3 deg")
    ax.set_ylabel("box rotation about the pivot (deg)")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right")
    for h in range(2):
        bx.plot(run["t_plan"], run["force_plan"][:, h], "--", color=COLOURS[h], lw=1.3, label=f"{HAND[h]} planned")
        bx.plot(np.asarray(run["t"]) - t0, run["force"][:, h], color=COLOURS[h], lw=1.0, alpha=0.85,
                label=f"{HAND[h]} measured")
    bx.set_ylabel("|hand force on the box| (N)")
    bx.set_xlabel("time since the plan started (s)")
    bx.grid(alpha=0.3)
    bx.legend(loc="upper left", ncol=2, fontsize=9)
    title = str(run["title"]) if "title" in run else "planned vs measured"
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m exemplar.plots.run",
                                 description="Planned vs measured box angle and hand forces of a closed-loop run.")
    ap.add_argument("run", help="RUN.npz written by the orchestrator")
    ap.add_argument("out", help="output PNG")
    return common.cli("plot_run", ap, lambda a: plot(dict(np.load(a.run, allow_pickle=False)), a.out), argv)


if __name__ == "__main__":
    raise SystemExit(main())
