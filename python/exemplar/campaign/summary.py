"""A campaign's summary from its run records: how many succeeded; refused, by
reason class; failed, by check; errors; the force bound's worst ratio; times.
summarise() gives summary.json's content, text() its summary.txt."""
from __future__ import annotations

import collections
import math

from exemplar.campaign.runner import VERDICTS

SUMMARY_FORMAT = "exemplar-campaign-summary"
EXAMPLES = 3


def ratio(c: dict):
    v, lim = c.get("value"), c.get("limit")
    if isinstance(v, (int, float)) and isinstance(lim, (int, float)) and lim > 0 and math.isfinite(v):
        return v / lim
    return None


def summarise(records: list[dict], meta: dict) -> dict:
    records = sorted(records, key=lambda r: r["index"])
    n = len(records)
    ids = {v: [r["id"] for r in records if r["verdict"] == v] for v in VERDICTS}
    counts = {v: len(ids[v]) for v in VERDICTS}
    planned = counts["success"] + counts["failed"]

    def grouped(verdict):
        g = collections.OrderedDict()
        for r in records:
            if r["verdict"] == verdict:
                e = g.setdefault(r["reason_class"] or "unknown", {"count": 0, "ids": [], "examples": []})
                e["count"] += 1
                e["ids"].append(r["id"])
                if len(e["examples"]) < EXAMPLES:
                    e["examples"].append({"id": r["id"], "reason": r["reason"]})
        return dict(sorted(g.items(), key=lambda kv: -kv[1]["count"]))

    by_check = {}
    for r in records:
        if r["verdict"] == "failed":
            for k in r["failed_checks"] or ["(none failed: exit 1)"]:
                e = by_check.setdefault(k, {"count": 0, "ids": []})
                e["count"] += 1
                e["ids"].append(r["id"])
    worst = {}
    for r in records:
        for k, c in r.get("checks", {}).items():
            q = ratio(c)
            if q is not None and (k not in worst or q > worst[k]["ratio"]):
                worst[k] = {"ratio": round(q, 4), "value": c["value"], "limit": c["limit"], "id": r["id"]}
    over = [r["id"] for r in records if (q := ratio(r.get("checks", {}).get("force bound", {}))) is not None and q > 1]
    by_strategy = {}
    for r in records:
        name = (r.get("strategy") or {}).get("name")
        if name:
            e = by_strategy.setdefault(name, {v: 0 for v in VERDICTS})
            e[r["verdict"]] += 1
    walls = [r["wall_s"] for r in records if r.get("wall_s") is not None]
    cpus = [r["cpu_s"] for r in records if r.get("cpu_s") is not None]
    frac = (lambda k, m: round(k / m, 4) if m else None)
    return {
        "format": SUMMARY_FORMAT, "version": 1, "campaign": meta, "runs": n,
        "counts": counts, "fractions": {v: frac(counts[v], n) for v in VERDICTS},
        "planned": planned, "planned_fraction": frac(planned, n),
        "success_of_planned": frac(counts["success"], planned),
        "refused_by_reason": grouped("refused"), "failed_by_check": by_check, "errors": grouped("error"),
        "refused_only_as_seen": [r["id"] for r in records
                                 if r["verdict"] == "refused" and r.get("planned_at_expected_place")],
        "worst_check_ratio": worst, "force_bound_exceeded": over, "by_strategy": by_strategy,
        "run_wall_s": {"mean": round(sum(walls) / len(walls), 3) if walls else None,
                       "max": max(walls) if walls else None},
        "run_cpu_s": {"mean": round(sum(cpus) / len(cpus), 3) if cpus else None},
        "ids": ids,
    }


def pct(k, n) -> str:
    return f"{k:3d} ({100 * k / n:5.1f} %)" if n else f"{k:3d}"


def text(s: dict) -> str:
    n, c, m = s["runs"], s["counts"], s["campaign"]
    lines = [f"campaign: {n} objects, seed {m.get('seed')}, {m.get('demo')}"]
    lines.append(f"  success  {pct(c['success'], n)}")
    refused = "; ".join(f"{k} {e['count']}" for k, e in s["refused_by_reason"].items())
    lines.append(f"  refused  {pct(c['refused'], n)}" + (f": {refused}" if refused else ""))
    failed = ", ".join(f"{k} {e['count']}" for k, e in s["failed_by_check"].items())
    lines.append(f"  failed   {pct(c['failed'], n)}" + (f": {failed}" if failed else ""))
    errors = "; ".join(f"{k} {e['count']}" for k, e in s["errors"].items())
    lines.append(f"  error    {pct(c['error'], n)}" + (f": {errors}" if errors else ""))
    sp = s["success_of_planned"]
    lines.append(f"  planned {s['planned']} of {n}" + (f" ({100 * s['planned_fraction']:.1f} %)" if n else "")
                 + (f"; of them succeeded {c['success']} ({100 * sp:.1f} %)" if sp is not None else ""))
    if s["refused_only_as_seen"]:
        lines.append(f"  refused where vision saw the box but planned where the scene expects it: "
                     f"{len(s['refused_only_as_seen'])} ({', '.join(s['refused_only_as_seen'])})")
    fb = s["worst_check_ratio"].get("force bound")
    if fb:
        lines.append(f"  force bound: worst measured/limit {fb['ratio']:.3f} ({fb['value']:.1f} of {fb['limit']:.1f} N, "
                     f"{fb['id']}); exceeded in {len(s['force_bound_exceeded'])} runs")
    for k, e in s["refused_by_reason"].items():
        for x in e["examples"][:1]:
            lines.append(f"  e.g. refused {k}: {x['id']}: {x['reason']}")
    for k, e in s["errors"].items():
        for x in e["examples"][:1]:
            lines.append(f"  e.g. error {k}: {x['id']}: {x['reason']}")
    for name, e in s["by_strategy"].items():
        lines.append(f"  strategy {name}: " + ", ".join(f"{v} {k}" for v, k in e.items() if k))
    w, cpu = s["run_wall_s"]["mean"], s["run_cpu_s"]["mean"]
    if w is not None:
        lines.append(f"  per run: wall {w:.1f} s mean, {s['run_wall_s']['max']:.1f} s max; CPU {cpu:.1f} s mean")
    t = m.get("session")
    if t:
        lines.append(f"  this session: {t['ran']} runs ({t['skipped']} already done) in {t['wall_s']:.1f} s, "
                     f"{t['backend']} with {t['jobs']} jobs"
                     + (f"; Ray start-up {t['ray_startup_s']:.1f} s" if t.get("ray_startup_s") is not None else ""))
    return "\n".join(lines) + "\n"
