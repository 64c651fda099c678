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
import math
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


# Where the box may stand off the scene's expected place, and the plan for it
# still hold (issue 12): the simulator's first posture must clear a box
# anywhere in this range, both signs.
PLACEMENT_ALONG_M = 0.08    # along the tumble direction (plane_x)
PLACEMENT_ACROSS_M = 0.08   # across it (the tumble axis)
PLACEMENT_YAW_RAD = math.radians(10.0)
FIRST_POSTURE_GAP_M = 0.01  # and then this much air
# clear_first_posture: the push plan is made for this times the margin. 1.5 covered what the push arm
# loses on the expected place's waist at the range's far corner, but a hand that far out swept into
# misplaced boxes in the ARM approach: a 200-object campaign (seed 1212) had 27 runs over the force
# bound (most during the approach) with 1.5 and 10 with 1.0; success of planned 72 % -> 84 %.
PUSH_MARGIN_FACTOR = 1.0
MAX_ARM_CHANGE_RAD = 1.2    # an inactive arm from the nearer-box plan only if no joint moves more
OTHERS_LIFT_M = 0.06        # clear_first_posture: the other arms may also come from the plan for the nearer box this much higher


def first_posture_margin(contacts, vertices, depth: float) -> float:
    """How far the first posture's hands of the contacts active at the start must stand off their
    faces so that a box anywhere in the placement range is not inside them: the range along, plus
    what the yaw moves a contact point along its face's normal (at most half the depth times sin
    yaw, and its distance from the pivot times 1 - cos yaw), plus FIRST_POSTURE_GAP_M."""
    reach = 0.0
    for c in contacts:  # the pivot is one of the vertices: the farthest bounds its distance
        lever = float(np.max(np.linalg.norm(vertices - np.array(c["point"], float), axis=1)))
        reach = max(reach, 0.5 * depth * math.sin(PLACEMENT_YAW_RAD) + lever * (1 - math.cos(PLACEMENT_YAW_RAD)))
    return PLACEMENT_ALONG_M + reach + FIRST_POSTURE_GAP_M


def box_clearance(points, vertices, depth: float, scene: dict, shift=(0.0, 0.0, 0.0), yaw: float = 0.0) -> float:
    """Least distance (m, a lower bound; < 0 inside) from world points to the box at rest: the target
    polygon (its pivot, the bottom face's left end, at the scene's pivot plus `shift`, yawed by `yaw`
    rad about up through there, as the simulator places it) times its depth."""
    v = np.asarray(vertices, float)
    bottom = v[:, 1].min()
    piv = np.array([v[np.abs(v[:, 1] - bottom) < 1e-9, 0].min(), bottom])
    x, up, ax = (np.array(scene[k], float) for k in ("plane_x", "up", "axis"))
    rel = np.asarray(points, float) - (np.array(scene["pivot"], float) + np.asarray(shift, float))
    if yaw:  # the points turned back by the yaw (Rodrigues about up): the box as if unyawed
        c, s_ = math.cos(-yaw), math.sin(-yaw)
        rel = rel * c + np.cross(up, rel) * s_ + np.outer(rel @ up, up) * (1 - c)
    px, py, pz = rel @ x + piv[0], rel @ up + piv[1], rel @ ax
    worst = np.abs(pz) - 0.5 * depth
    for i in range(len(v)):
        e = v[(i + 1) % len(v)] - v[i]
        nrm = np.array([e[1], -e[0]]) / np.linalg.norm(e)
        worst = np.maximum(worst, nrm[0] * (px - v[i][0]) + nrm[1] * (py - v[i][1]))
    return float(worst.min())


def range_clearance(points, vertices, depth: float, scene: dict) -> float:
    """box_clearance's least over the placement range: the box PLACEMENT_ALONG_M along and
    PLACEMENT_ACROSS_M across either way and yawed PLACEMENT_YAW_RAD either way, at the corners,
    edge middles and centre of that range (27 places; as the simulator's offset_along, offset_across
    and yaw move it)."""
    x, ax = np.array(scene["plane_x"], float), np.array(scene["axis"], float)
    return min(box_clearance(points, vertices, depth, scene, a * PLACEMENT_ALONG_M * x + c * PLACEMENT_ACROSS_M * ax,
                             y * PLACEMENT_YAW_RAD)
               for a in (-1, 0, 1) for c in (-1, 0, 1) for y in (-1, 0, 1))


def arm_points(robot, q, hand: str) -> np.ndarray:
    """The hand sphere's centre and points along the forearm (elbow to wrist) of `hand` at q."""
    side = {"right": "r", "left": "l"}[hand]
    poses = robot.link_poses(q)
    hand_pose = poses[f"{side}_hand"]
    centre = (hand_pose @ np.array([0, 0, -0.08, 1.0]))[:3]
    wrist, elbow = hand_pose[:3, 3], poses[f"{side}_forearm"][:3, 3]
    return np.vstack([centre] + [elbow + f * (wrist - elbow) for f in np.linspace(0.3, 1.0, 8)])


def arm_joints(hand: str, names) -> list[int]:
    """Indices of the joints of the `hand` ("right"/"left") arm, or of the waist, in the plan's joint order."""
    prefix = {"right": "r_", "left": "l_", "waist": "waist_"}[hand]
    return [i for i, n in enumerate(names) if n.startswith(prefix)]


def without_option(argv: list[str], name: str) -> list[str]:
    """argv without option `name` and its value (`name V` or `name=V`)."""
    out, skip = [], False
    for a in argv:
        if skip:
            skip = False
        elif a == name:
            skip = True
        elif not a.startswith(name + "="):
            out.append(a)
    return out


def clear_first_posture(args, out: pathlib.Path, plan_args, margin: float | None = None) -> pathlib.Path:
    """A plan whose first posture the simulated robot starts in before the box
    is seen: row 0 of the plan for the expected place, with each arm taken from
    whichever of its candidate plans leaves it clearest of the box anywhere in
    the placement range (range_clearance), on the expected place's IK branch.
    The arms of the contacts active at the start: the expected place's plan,
    that for a box `margin` nearer their hands (along their faces' outward
    normals), so that those hands stand that far off and a box up to that much
    nearer does not start inside them (the margin covers the placement range:
    first_posture_margin), or that for the expected box lifted OTHERS_LIFT_M.
    Each other arm (its hand at the approach stand-off above or beside the
    box): the expected place's plan, that for the box moved towards the robot,
    or that for the nearer box lifted OTHERS_LIFT_M.
    Those plans are only places to wait in: one the planner refuses (or takes
    only part of the move for) only narrows the choice. The plan for the box
    as seen then starts in this posture (exemplar-plan --start-posture: its
    lead-in goes from here to the plan's own first posture clear of the box).

    Measured: a 3 cm margin on the whole plan (the old first posture) left the
    push hand 2.4 mm inside box-30x52 placed 4 cm along, 3 cm across, yawed
    6 deg (a 226 N shove for 0.8 s before the box was seen, then 16 cm of slip);
    and, moving the press hand's arm with the box, put the left forearm 2.3 mm
    into the issue's heavy hexagon at its expected place, which turned the box
    back 1.5 deg during the approach (the press hand met it 0.8 s late); a
    12.4 cm margin on the whole plan put that forearm 30 mm into it."""
    from exemplar.formats.plan_table import read_plan, write_plan
    from exemplar.formats.urdf import Robot

    summary = make_plan(args.demo, args.target, out, plan_args + ["--scene", str(args.scene), "--no-plots"],
                        name="nominal")
    chosen = library.chosen_demonstration(summary, args.demo)  # a library's chosen strategy
    vertices = np.array(json.loads((out / "nominal" / "regions.json").read_text())["target"]["vertices"], float)
    scene = json.loads(pathlib.Path(args.scene).read_text())
    starting = {c.name for c in demonstration.contacts(demonstration.read(chosen)) if c.active_at_start}
    moved = [c for c in summary["contacts"] if c["name"] in starting]
    if margin is None:
        depth = float(json.loads(pathlib.Path(args.target).read_text())["object"]["depth"])
        margin = first_posture_margin(moved, vertices, depth)
    nominal = read_plan((out / "nominal.bin").read_bytes())
    push = np.zeros(2)
    for c in moved:
        e = vertices[(c["edge"] + 1) % len(vertices)] - vertices[c["edge"]]
        push += np.array([e[1], -e[0]]) / np.linalg.norm(e)  # outward normal of a CCW polygon's edge
    push[1] = 0.0  # along the table only: the box stands on it
    path = out / "first-posture.bin"
    if not moved or np.linalg.norm(push) == 0:
        path.write_bytes((out / "nominal.bin").read_bytes())
        return path
    pivot = np.array(scene["pivot"], float)

    unshifted = without_option(plan_args, "--max-contact-shift-m") + ["--max-contact-shift-m", "0"]

    def plan_moved(direction, size, name, accept=lambda plan: True):
        """Row 0 of the plan for the box moved `size` along `direction` (less if the robot cannot take
        it, or `accept` refuses the plan: the plan for the box as seen decides what it can do; this is
        only where it waits); the nominal plan (moved 0) if no size will do: the planner refusing
        every size (measured on seed 90417's campaign: 14 of 200 runs were once refused on a plan for
        the nearer box that nobody executes) only narrows the first posture's choice."""
        for m in (size, 0.75 * size, 0.5 * size, 0.25 * size):
            sc = dict(scene, pivot=list(pivot + m * direction))  # the table moves with a box moved up
            sc["table_height"] = float(scene["table_height"] + m * float(np.dot(direction, scene["up"])))
            spath = out / f"scene-{name}.json"
            spath.write_text(json.dumps(sc, indent=1) + "\n")
            try:
                # the chosen strategy's own demonstration: the first posture is that strategy's
                # Without the planner's contact shift: where a plan for the moved box needs the hands
                # shifted across the face, the next smaller move is where to wait. Shifted, the push
                # arm's candidate for a box 12.4 cm towards it (instead of 6.2 cm) was 49 mm inside the
                # placement range, the arm waited as planned for the expected place instead, and a box
                # placed 5.7 cm towards it met the hand at 173 N as the simulator started (seed 777123).
                make_plan(chosen, args.target, out, unshifted + ["--scene", str(spath)], name=name, report=False)
                plan = read_plan((out / f"{name}.bin").read_bytes())
            except RunError:
                continue
            if accept(plan):
                return plan, m
            # another branch: a smaller move lands between the branches (measured: the right hand
            # 6.4 mm inside box-flat-infeasible, 205 N held by the brakes); wait as planned instead
            break
        return nominal, 0.0

    def same_branch(hs):
        """The plan's first posture keeps the arms of `hs` on the nominal plan's IK branch: an arm
        on another branch made the 2 s ARM approach swing it round (r_shoulder_pitch -0.5 -> 1.5 rad,
        r_shoulder_roll 2.2 -> 1.1: a velocity-limit fault 0.94 s into the approach, flat-push-press
        on box-flat-infeasible)."""
        idx = [j for h in hs for j in arm_joints(h, names)]

        def ok(plan):
            return float(np.max(np.abs(plan["q"][0][idx] - nominal["q"][0][idx]))) <= MAX_ARM_CHANGE_RAD
        return ok

    # The starting contacts' arms wait where a plan for the box moved towards their hands puts them.
    names = Robot().actuated  # the plan's joint order (the planner's default robot, as exemplar.run plans with)
    size = float(np.max(np.linalg.norm(vertices[:, None, :] - vertices[None, :, :], axis=2)))
    across = PLACEMENT_ACROSS_M + size * math.sin(PLACEMENT_YAW_RAD) + FIRST_POSTURE_GAP_M
    hands = sorted({c["hand"] for c in moved})
    others = sorted({c["hand"] for c in summary["contacts"]} - set(hands))
    along = np.sign(push[0]) * np.array(scene["plane_x"], float)
    pushed, m_push = plan_moved(along, PUSH_MARGIN_FACTOR * margin, "first-posture-push", same_branch(hands))
    # The waist stays as planned for the expected place (taking it from the
    # plan for the pushed box swung the press arm 40-60 mm into the hexagon),
    # and so the push arm's joints from that plan, on this waist, leave the push
    # hand about a third nearer the face than planned (measured on box-30x52:
    # 8.4 of 12.4 cm, 5.5 mm inside a box 8 cm along, 8 cm farther, yawed
    # 10 deg): the push plan is made for PUSH_MARGIN_FACTOR times the margin.
    # (Moving the nearer box as far along as the pushed one put the press
    # forearm back into the box: 36 mm on box-30x52, 81 mm on the hexagon.)
    # The starting contacts' arms may also wait where the plan for the expected box lifted
    # OTHERS_LIFT_M puts them: their hands that much higher, above a box placed towards them where
    # the pushed box's plan could take only part of the margin.
    up = np.array(scene["up"], float)
    lifted, m_lift = plan_moved(up, OTHERS_LIFT_M, "first-posture-lifted", same_branch(hands))
    # The other arms (their hands at the approach stand-off above or beside the box) may wait
    # where a plan for the box moved towards the robot (against the tumble axis) by the range
    # across plus what the yaw swings its far end puts them, so that their forearms are clear of a
    # nearer box (measured: planned for the expected place, the press hand's forearm started 8.7 mm
    # inside box-30x52 placed 3 cm nearer and yawed 6 deg, and shoved it through the approach).
    nearer, m_near, raised, m_raised, rise = nominal, 0.0, nominal, 0.0, 0.0
    if others:
        axis = np.array(scene["axis"], float)
        nearer, m_near = plan_moved(axis, across, "first-posture-near", same_branch(others))
        # and for that nearer box lifted OTHERS_LIFT_M, so that a hand standing off above its top
        # face, and the forearm that reaches it over the near edge, are that much higher
        lift = axis * m_near + up * OTHERS_LIFT_M
        raised, m_raised = plan_moved(lift / np.linalg.norm(lift), float(np.linalg.norm(lift)),
                                      "first-posture-raised", same_branch(others))
        rise = m_raised / float(np.linalg.norm(lift))  # of the lift, what the robot took on the nominal branch
    # Each arm from whichever of its candidate plans leaves it clearest of the box anywhere in the
    # placement range (range_clearance): the starting contacts' arms from the expected place's plan,
    # the pushed box's or the lifted box's, the others' from the expected place's, the nearer box's
    # or the raised box's. Measured on the 200-object campaign, seed 1218: the other arms chosen by the clearance
    # of the expected box and of the box m_near nearer only, the left forearm started 6-26 mm inside
    # boxes placed 3-6 cm nearer (8 of the 28 failed runs); seed 90417: the push arm always from the
    # plan for the pushed box, where that plan could take only half the margin, its hand started
    # inside boxes placed 5-7 cm towards it in 3 runs (a 165 N shove in the simulator's first
    # millisecond), where the expected place's plan (its push hand farther off at the start) would
    # have left it clearer; with the lifted box's plan as well, those 3 runs succeed. Every arm
    # from any of the plans (the push arm from the nearer box's, the press arm from the pushed
    # box's) faulted 3 runs of seed 20261218 in the ARM approach (velocity and torque limits):
    # arms from two plans made for boxes on opposite sides.
    robot = Robot()
    target = json.loads(pathlib.Path(args.target).read_text())["object"]
    tv, td = np.array(target["vertices"], float), float(target["depth"])
    expected = ("the expected place", nominal)
    own = {h: [expected] + ([(f"it {m_push * 100:.1f} cm towards the starting hand{'s' if len(hands) > 1 else ''}",
                               pushed)] if m_push > 0 else []) + (
        [(f"it {m_lift * 100:.1f} cm higher", lifted)] if m_lift > 0 else []) for h in hands}
    for h in others:
        own[h] = [expected] + ([(f"it {m_near * 100:.1f} cm nearer the robot", nearer)] if m_near > 0 else []) + (
            [(f"it {rise * m_near * 100:.1f} cm nearer and {rise * OTHERS_LIFT_M * 100:.1f} cm higher", raised)]
            if m_raised > 0 else [])
    groups, notes = [], []
    for h in hands + others:
        idx = arm_joints(h, names)
        candidates = own[h]

        def clear(source):
            q = nominal["q"][0].astype(float).copy()
            q[idx] = source["q"][0][idx]
            return range_clearance(arm_points(robot, q, h), tv, td, scene)
        # another IK branch (measured: l_shoulder_roll 3.1 rad away) would make the arm swing
        # round at the velocity limit on its way to the plan's first posture
        ok = [(clear(p), -i, what, p) for i, (what, p) in enumerate(candidates)
              if float(np.max(np.abs(p["q"][0][idx] - nominal["q"][0][idx]))) <= MAX_ARM_CHANGE_RAD]
        c, _, what, pick = max(ok, key=lambda o: o[:2])
        log(f"  first posture: the {h} arm's clearance of the placement range, by plan: "
            + ", ".join(f"{w} {x * 1000:.0f} mm" for x, _, w, _ in ok))
        groups.append(([h], pick))
        notes.append(f"the {h} arm as planned for {what} ({c * 1000:.0f} mm clear of the placement range)")
    qcols = [c for c in range(len(nominal.kinds)) if nominal.kinds[c] == 1]  # kind 1: q, index = joint
    for group, source in groups:
        for h in group:
            for j in arm_joints(h, names):
                c = next(c for c in qcols if nominal.indices[c] == j)
                col = nominal.samples[:, c].copy()
                col[0] = float(source.samples[0, c])
                nominal.set_channel(c, col)
    path.write_bytes(write_plan(nominal))
    log("  first posture: " + "; ".join(notes))
    return path


def resolve_target_friction(args, out: pathlib.Path) -> None:
    """A target that gives no mu_hand is planned with the library's target_mu_hand
    (docs/strategy-library.md); the simulator must then simulate that friction, not its
    own default: args.target becomes out/target-resolved.json with it written in. A
    target that cannot be read is left to the planner, whose error names the field."""
    try:
        doc = json.loads(pathlib.Path(args.target).read_text())
        mu = library.read(args.demo).target_mu_hand()
    except (OSError, ValueError, KeyError, TypeError):
        return
    if not isinstance(doc, dict) or "mu_hand" in doc:
        return
    doc["mu_hand"] = mu
    resolved = out / "target-resolved.json"
    resolved.write_text(json.dumps(doc, indent=1) + "\n")
    log(f"the target gives no mu_hand: planned and simulated with the library's {mu:g} ({resolved.name})")
    args.target_name = pathlib.Path(args.target).stem  # the plots keep the user's name for it
    args.target = str(resolved)


def plan_before_start(args, out: pathlib.Path, plan_args):
    """What is planned before the processes start: with perception, only the
    simulator's first posture (returns (its plan file, None)); without, the
    plan itself (returns (out/plan.bin, plan_for's tuple)). First the target's
    friction is resolved (resolve_target_friction)."""
    resolve_target_friction(args, out)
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
    if summary.get("lead_in_s"):
        lift = summary.get("lead_in_lift_m", 0.0)
        log(f"  lead-in from where the robot stands: {summary['lead_in_s']:g} s, "
            + (f"over a posture with the hands {lift * 100:.0f} cm higher" if lift else "straight")
            + f", {summary.get('lead_in_clearance_m', 0.0) * 1000:.0f} mm clear of the box at the least")
    for c in summary["contacts"]:
        log(f"  contact {c['name']}: {c['hand']} hand, edge {c['edge']} u={c['u']:.3f}, "
            f"peak planned force {c['peak_force']:.1f} N")
    return summary, plan_bytes, plan, duration
