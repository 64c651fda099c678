#!/usr/bin/env python3
"""Count the planner's refusals by reason over seeded random objects (issue 12's IK branch jumps).

Plans every object with every demonstration given (`exemplar-plan plan`), and
for each joint-velocity refusal plans again with that demonstration slowed
down twice (its time axis stretched): a true speed limit needs about half the
velocity then, a jump between IK solution branches (one sample's step) needs
about the same. Prints the counts and writes one JSON line per plan.

Distribution (seeded): half boxes, half convex polygons with a flat bottom
(the bottom edge from (0, 0) to (w, 0), the rest the convex hull of random
points), width 0.22-0.47 m, height 0.30-0.62 m, 2-9 kg, depth 0.30 m, mu_hand
0.3-0.9 or (one in three) the demonstration's.

    tools/ik_branch_sweep.py --plan build/bin/exemplar-plan --objects 150 --seed 12 \\
        data/demonstration.json data/strategies/*.json
"""
from __future__ import annotations

import argparse
import collections
import concurrent.futures as cf
import json
import pathlib
import random
import re
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "python"))
from exemplar.paths import BIN  # noqa: E402


def hull(points):
    """Convex hull, counter-clockwise (Andrew's monotone chain)."""
    pts = sorted(set(points))

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 1e-12:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 1e-12:
            upper.pop()
        upper.append(p)
    return lower[:-1] + upper[:-1]


def random_object(rng: random.Random, index: int) -> dict:
    w, h = rng.uniform(0.22, 0.47), rng.uniform(0.30, 0.62)
    if index % 2 == 0:
        vertices = [(0.0, 0.0), (w, 0.0), (w, h), (0.0, h)]
    else:
        pts = [(0.0, 0.0), (w, 0.0), (rng.uniform(0.2 * w, 0.8 * w), h)]
        pts += [(rng.uniform(-0.05, w + 0.05), rng.uniform(0.05, h)) for _ in range(4)]
        vertices = hull(pts)
        start = vertices.index((0.0, 0.0))
        vertices = vertices[start:] + vertices[:start]
    target = {"format": "exemplar-target", "version": 1, "description": f"ik sweep object {index}",
              "object": {"vertices": [[round(x, 4), round(y, 4)] for x, y in vertices],
                         "mass": round(rng.uniform(2.0, 9.0), 2), "depth": 0.30}}
    if rng.random() < 2 / 3:
        target["mu_hand"] = round(rng.uniform(0.3, 0.9), 2)
    return target


def slowed(demo: dict, factor: float) -> dict:
    d = json.loads(json.dumps(demo))
    d["trajectory"]["t"] = [factor * t for t in d["trajectory"]["t"]]
    d["capture_rate"] = d["capture_rate"] / factor
    for c in d["contacts"]:
        c["active"] = [factor * a for a in c["active"]]
    return d


VELOCITY = re.compile(r"joint velocity: (\S+) needs ([0-9.e+-]+) rad/s .*\(limit ([0-9.e+-]+)\)")


def plan(binary: str, demo: pathlib.Path, target: pathlib.Path, work: pathlib.Path) -> tuple[int, str]:
    out = subprocess.run([binary, "plan", str(demo), str(target), "-o", str(work / "plan.bin")],
                         capture_output=True, text=True)
    text = (out.stderr + out.stdout).strip().splitlines()
    refusal = next((line.split("no plan: ", 1)[1] for line in text if "no plan: " in line), "")
    if not refusal and out.returncode:
        refusal = next((line.split("error: ", 1)[1] for line in text if "error: " in line), "")
    return out.returncode, refusal


def one(binary: str, demo_path: str, index: int, target: dict) -> dict:
    with tempfile.TemporaryDirectory(prefix="ik-sweep-") as tmp:
        work = pathlib.Path(tmp)
        tpath = work / "target.json"
        tpath.write_text(json.dumps(target))
        rc, refusal = plan(binary, pathlib.Path(demo_path), tpath, work)
        row = {"object": index, "demonstration": demo_path, "rc": rc, "refusal": refusal}
        reason = refusal.split(":", 1)[0] if refusal else ("planned" if rc == 0 else f"exit {rc}")
        if rc == 2 and refusal.startswith("example:"):
            reason = "example (demonstration not one task)"
        elif rc == 2 and refusal.startswith(str(tpath)):
            reason = "target rejected"  # e.g. a hull vertex the parser finds not convex
        if reason == "ik":
            m = re.match(r"ik: IK (unreachable|clearance|joint limit|discontinuous)", refusal)
            reason = "ik " + (m.group(1) if m else "other")
        m = VELOCITY.search(refusal)
        if m:
            joint, v, limit = m.group(1), float(m.group(2)), float(m.group(3))
            spath = work / "slow.json"
            spath.write_text(json.dumps(slowed(json.loads(pathlib.Path(demo_path).read_text()), 2.0)))
            src, srefusal = plan(binary, spath, tpath, work)
            sm = VELOCITY.search(srefusal)
            v_slow = float(sm.group(2)) if sm else 0.0
            row.update(joint=joint, velocity=v, slow_rc=src, slow_refusal=srefusal, slow_velocity=v_slow)
            # A true speed halves with the demonstration's pace. A jump between
            # branches keeps its size in rad per sample (its "velocity" does not
            # halve), or vanishes with the finer sampling (the slow plan passes
            # although halving would not have brought it under the limit).
            if sm and sm.group(1) == joint:
                speed = 0.35 * v <= v_slow <= 0.7 * v
            else:
                speed = v <= 2.0 * limit
            reason = "joint velocity (speed)" if speed else "joint velocity (branch jump)"
        row["reason"] = reason
        return row


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(allow_abbrev=False, description=__doc__.split("\n")[0])
    ap.add_argument("demonstrations", nargs="+", help="demonstration JSON files to plan with")
    ap.add_argument("--plan", default=str(BIN / "exemplar-plan"), help="exemplar-plan binary")
    ap.add_argument("--objects", type=int, default=150, help="random objects (default 150)")
    ap.add_argument("--seed", type=int, default=12, help="random seed (default 12)")
    ap.add_argument("--jobs", type=int, default=2, help="plans at once (default 2)")
    ap.add_argument("-o", "--out", type=pathlib.Path, default=None, help="JSON lines, one per plan")
    args = ap.parse_args(argv)
    rng = random.Random(args.seed)
    targets = [random_object(rng, i) for i in range(args.objects)]
    jobs = [(args.plan, d, i, t) for d in args.demonstrations for i, t in enumerate(targets)]
    rows = []
    with cf.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        for row in pool.map(lambda a: one(*a), jobs):
            rows.append(row)
    if args.out:
        args.out.write_text("".join(json.dumps(r) + "\n" for r in rows))
    for d in args.demonstrations:
        counts = collections.Counter(r["reason"] for r in rows if r["demonstration"] == d)
        print(f"{d}: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))
    total = collections.Counter(r["reason"] for r in rows)
    print("all: " + ", ".join(f"{k} {v}" for k, v in sorted(total.items())))
    return 0


if __name__ == "__main__":
    sys.exit(main())
