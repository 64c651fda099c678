"""What the closed loop plans, with `exemplar-plan plan`: the plan itself (its
report's JSON now, its plots after the run), and, when the box is perceived,
first a plan whose first posture the simulator starts in before the box is seen.
`args.demo` is a demonstration or a strategy library (docs/strategy-library.md):
the planner chooses the strategy, and what depends on the demonstration (the
starting contacts here, the judge's contacts) reads the chosen one from the
plan's summary.json. Exit status 2 (RunError) when no plan exists, 3 when the
planner failed."""
from __future__ import annotations

import json
import pathlib
import subprocess

import numpy as np

from exemplar.formats import demonstration, library
from exemplar.paths import BIN
from exemplar.run.link import RunError, log


def make_plan(demo, target, out: pathlib.Path, extra=(), name="plan", report=True) -> dict | None:
    """exemplar-plan plan into out/<name>.bin (and its report into out/<name>/); the summary, if reported."""
    plan = out / f"{name}.bin"
    r = subprocess.run([str(BIN / "exemplar-plan"), "plan", str(demo), str(target), "-o", str(plan),
                        *(["--report", str(out / name)] if report else []), *extra], capture_output=True, text=True)
    if r.returncode != 0:
        lines = [l for l in r.stderr.splitlines() if l.startswith("exemplar-plan:")] or r.stderr.splitlines()[-1:]
        raise RunError(2 if r.returncode == 2 else 3, lines[-1] if lines else f"exemplar-plan exit {r.returncode}")
    return json.loads((out / name / "summary.json").read_text()) if report else None


def clear_first_posture(args, out: pathlib.Path, plan_args, margin: float = 0.03) -> pathlib.Path:
    """A plan whose first posture the simulated robot starts in before the box
    is seen: the plan for a box `margin` nearer than the scene expects it to
    the hands of the contacts active at the start (along those faces' outward
    normals), so its hands stand that far off the expected box and a box up to
    that much nearer does not start inside a hand (measured: a 229 N shove
    with the box 2 cm nearer and the plain plan's first posture). The
    firmware's ARM approach then brings the hands onto the box as seen."""
    summary = make_plan(args.demo, args.target, out, plan_args + ["--scene", str(args.scene), "--no-plots"],
                        name="nominal")
    chosen = library.chosen_demonstration(summary, args.demo)  # a library's chosen strategy
    vertices = np.array(json.loads((out / "nominal" / "regions.json").read_text())["target"]["vertices"], float)
    scene = json.loads(pathlib.Path(args.scene).read_text())
    starting = {c.name for c in demonstration.contacts(demonstration.read(chosen)) if c.active_at_start}
    push = np.zeros(2)
    for c in summary["contacts"]:
        if c["name"] in starting:
            e = vertices[(c["edge"] + 1) % len(vertices)] - vertices[c["edge"]]
            push += np.array([e[1], -e[0]]) / np.linalg.norm(e)  # outward normal of a CCW polygon's edge
    push[1] = 0.0  # along the table only: the box stands on it
    if np.linalg.norm(push) > 0:
        push *= margin / np.linalg.norm(push)
        scene["pivot"] = list(np.array(scene["pivot"]) + push[0] * np.array(scene["plane_x"]))
    path = out / "scene-first-posture.json"
    path.write_text(json.dumps(scene, indent=1) + "\n")
    # The chosen strategy's own demonstration: the first posture is that strategy's.
    make_plan(chosen, args.target, out, plan_args + ["--scene", str(path)], name="first-posture", report=False)
    return out / "first-posture.bin"


def plan_before_start(args, out: pathlib.Path, plan_args):
    """What is planned before the processes start: with perception, only the
    simulator's first posture (returns (its plan file, None)); without, the
    plan itself (returns (out/plan.bin, plan_for's tuple))."""
    if args.perceive:
        # The simulator needs a first posture before the box is seen.
        log(f"planning {args.demo} -> {args.target} for the expected box place (the simulator's first posture)")
        return clear_first_posture(args, out, plan_args), None
    return out / "plan.bin", plan_for(args, out, plan_args + ["--scene", str(args.scene)])


def log_strategies(summary: dict):
    """With a library: one line per strategy tried, and the one chosen."""
    tried = summary.get("strategies") or []
    if len(tried) < 2:
        return
    for t in tried:
        if t["feasible"]:
            log(f"  strategy {t['name']}: feasible, region margin {t['margin_m'] * 100:.1f} cm")
        else:
            log(f"  strategy {t['name']}: refused: {t['reason']}")
    log(f"  chose {summary['strategy']['name']} ({summary['strategy']['demonstration']})")


def plan_for(args, out: pathlib.Path, plan_args):
    """The plan the run executes: out/plan.bin with its report in out/plan/."""
    from exemplar.formats.plan_table import read_plan

    log(f"planning {args.demo} -> {args.target}")
    # The report's JSON now, its plots after the run (they take ~3-10 s, while
    # the lockstep loop would sit waiting for the plan).
    summary = make_plan(args.demo, args.target, out, plan_args + ["--no-plots"])
    plan_bytes = (out / "plan.bin").read_bytes()
    plan = read_plan(plan_bytes)
    duration = plan.sample_count * plan.period_us * 1e-6 - plan.period_us * 1e-6
    log_strategies(summary)
    for c in summary["contacts"]:
        log(f"  contact {c['name']}: {c['hand']} hand, edge {c['edge']} u={c['u']:.3f}, "
            f"peak planned force {c['peak_force']:.1f} N")
    return summary, plan_bytes, plan, duration
