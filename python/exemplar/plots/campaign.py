"""Plots of a campaign (python -m exemplar.campaign): success over the objects'
features and the measured peak hand force against its bound.

    python -m exemplar.plots.campaign CAMPAIGN_DIR   # redraws from CAMPAIGN_DIR/runs/*/run.json

campaign-features.png  pivot-to-COM angle x mu_hand, coloured by verdict (objects
                       with the demonstration's default mu_hand hollow, at that
                       value), angle x mass, and the verdicts per mass band.
campaign-force.png     each run's measured peak hand force (result.json's
                       checks["force bound"] value) against its bound (limit:
                       1/beta times the plan's peak), with the line y = x.
"""
from __future__ import annotations

import argparse
import json
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

COLOURS = {"success": "#2ca02c", "refused": "#7f7f7f", "failed": "#d62728", "error": "#9467bd"}
DPI = 100


def _mu(r, default_mu):
    mu = r["features"].get("mu_hand")
    return (default_mu, True) if mu is None else (mu, False)


def features(records: list[dict], path: pathlib.Path, default_mu=None, title="") -> pathlib.Path:
    fig, (a, b, c) = plt.subplots(1, 3, figsize=(16, 5.2))
    for verdict, colour in COLOURS.items():
        rs = [r for r in records if r["verdict"] == verdict]
        if not rs:
            continue
        ang = np.array([r["features"]["pivot_com_deg"] for r in rs])
        mus = [_mu(r, default_mu) for r in rs]
        given = np.array([m is not None and not d for m, d in mus])
        dflt = np.array([m is not None and d for m, d in mus])
        mu = np.array([m if m is not None else np.nan for m, _ in mus], float)
        a.scatter(ang[given], mu[given], c=colour, s=28, label=f"{verdict} ({len(rs)})")
        if dflt.any():
            a.scatter(ang[dflt], mu[dflt], facecolors="none", edgecolors=colour, s=40)
        b.scatter(ang, [r["features"]["mass_kg"] for r in rs], c=colour, s=28, label=verdict)
    a.set_xlabel("pivot-to-COM angle (deg)")
    a.set_ylabel("mu_hand" + (f" (hollow: the default, {default_mu})" if default_mu is not None else ""))
    a.legend(fontsize=8, loc="best")
    a.set_title("verdict over pivot-to-COM angle and hand friction")
    b.set_xlabel("pivot-to-COM angle (deg)")
    b.set_ylabel("mass (kg)")
    b.set_title("verdict over angle and mass")
    masses = np.array([r["features"]["mass_kg"] for r in records])
    if len(masses):
        edges = np.linspace(np.floor(masses.min()), np.ceil(masses.max()), 8)
        centre, width = (edges[:-1] + edges[1:]) / 2, np.diff(edges) * 0.9
        bottom = np.zeros(len(centre))
        for verdict, colour in COLOURS.items():
            k = np.histogram([r["features"]["mass_kg"] for r in records if r["verdict"] == verdict], edges)[0]
            c.bar(centre, k, width, bottom=bottom, color=colour, label=verdict)
            bottom += k
    c.set_xlabel("mass (kg)")
    c.set_ylabel("objects")
    c.set_title("verdicts per mass band")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


def force(records: list[dict], path: pathlib.Path, title="") -> pathlib.Path:
    fig, ax = plt.subplots(figsize=(7, 6))
    top = 1.0
    for verdict, colour in COLOURS.items():
        pts = [(r["checks"]["force bound"]["limit"], r["checks"]["force bound"]["value"], r["id"]) for r in records
               if r["verdict"] == verdict and "force bound" in r.get("checks", {})
               and r["checks"]["force bound"].get("value") is not None]
        if not pts:
            continue
        lim, val = np.array([p[0] for p in pts]), np.array([p[1] for p in pts])
        ax.scatter(lim, val, c=colour, s=28, label=f"{verdict} ({len(pts)})")
        top = max(top, lim.max(), val.max())
        for (l, v, i) in pts:
            if v > l:
                ax.annotate(i, (l, v), fontsize=7, xytext=(3, 3), textcoords="offset points")
    ax.plot([0, top * 1.05], [0, top * 1.05], "k--", lw=1, label="measured = bound")
    ax.set_xlim(0, top * 1.05)
    ax.set_ylim(0, top * 1.05)
    ax.set_xlabel("force bound: 1/beta x the plan's peak (N)")
    ax.set_ylabel("measured peak hand force (N)")
    ax.set_title(title or "peak hand force against its bound")
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


def plot_all(records: list[dict], out: pathlib.Path, default_mu=None, title="") -> list[pathlib.Path]:
    out = pathlib.Path(out)
    return [features(records, out / "campaign-features.png", default_mu, title),
            force(records, out / "campaign-force.png", title)]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m exemplar.plots.campaign", allow_abbrev=False,
                                 description=__doc__.split("\n\n")[0])
    ap.add_argument("campaign_dir", help="a campaign's --out folder (runs/*/run.json, campaign.json)")
    args = ap.parse_args(argv)
    d = pathlib.Path(args.campaign_dir)
    try:
        records = [json.loads(f.read_text()) for f in sorted(d.glob("runs/*/run.json"))]
        meta = json.loads((d / "campaign.json").read_text()) if (d / "campaign.json").exists() else {}
        if not records:
            raise ValueError(f"{d}/runs/*/run.json: no runs")
        for p in plot_all(records, d, meta.get("default_mu_hand"), f"campaign seed {meta.get('seed')}"):
            print(p)
    except (OSError, ValueError, KeyError) as e:
        print(f"exemplar.plots.campaign: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
