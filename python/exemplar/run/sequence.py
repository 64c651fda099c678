"""exemplar run: one demonstration, one target, one scenario, the whole loop.

    python -m exemplar.run DEMO.json TARGET.json [--scenario S.json] [--out DIR] [--realtime]

1. plan: `exemplar-plan plan` (exit 2 and its reason if no plan exists: the
   firmware is never started);
2. inside a private network namespace (LCM multicast on loopback only):
   lcm-logger records every channel; exemplar-fw (lockstep, or its own 1 kHz
   timer with --realtime) gets the plan over LCM chunks and LOAD; exemplar-sim
   starts at the plan's first posture; ARM, wait for the approach, START,
   wait for DONE, let the box settle;
3. judge the run from the simulator's truth (exemplar.success) and draw
   planned against measured and the Fig 10 filmstrip.

Exit status: 0 only when the task succeeded; 1 when it ran and failed; 2 when
no plan exists or the input is bad; 3 when a part did not answer in time.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import pathlib
import re
import subprocess
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
BIN = ROOT / "build" / "bin"


def log(msg: str) -> None:
    print(f"[{time.strftime('%H:%M:%S')}] {msg}", file=sys.stderr, flush=True)


class RunError(RuntimeError):
    def __init__(self, code: int, msg: str):
        super().__init__(msg)
        self.code = code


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
    make_plan(args.demo, args.target, out, plan_args + ["--scene", str(args.scene), "--no-plots"], name="nominal")
    summary = json.loads((out / "nominal" / "summary.json").read_text())
    vertices = np.array(json.loads((out / "nominal" / "regions.json").read_text())["target"]["vertices"], float)
    demo = json.loads(pathlib.Path(args.demo).read_text())
    scene = json.loads(pathlib.Path(args.scene).read_text())
    t0 = demo["trajectory"]["t"][0]
    starting = {c["name"] for c in demo["contacts"] if c["active"][0] <= t0}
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
    make_plan(args.demo, args.target, out, plan_args + ["--scene", str(path)], name="first-posture", report=False)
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


def plan_for(args, out: pathlib.Path, plan_args):
    """The plan the run executes: out/plan.bin with its report in out/plan/."""
    from exemplar.plan_table import read_plan

    log(f"planning {args.demo} -> {args.target}")
    # The report's JSON now, its plots after the run (they take ~3-10 s, while
    # the lockstep loop would sit waiting for the plan).
    summary = make_plan(args.demo, args.target, out, plan_args + ["--no-plots"])
    plan_bytes = (out / "plan.bin").read_bytes()
    plan = read_plan(plan_bytes)
    duration = plan.sample_count * plan.period_us * 1e-6 - plan.period_us * 1e-6
    for c in summary["contacts"]:
        log(f"  contact {c['name']}: {c['hand']} hand, edge {c['edge']} u={c['u']:.3f}, "
            f"peak planned force {c['peak_force']:.1f} N")
    return summary, plan_bytes, plan, duration


def loop_timing(statuses) -> dict:
    """The firmware's loop timing from its fw_status_t (every 100 ms: the
    interval's mean period and worst period error; overruns over the run)."""
    if not statuses:
        return {"cycles": 0, "overruns": 0, "period_max_error_us_median": float("nan"),
                "period_max_error_us_max": float("nan"), "period_mean_us_median": float("nan")}
    errs = np.array([s.period_max_error_us for s in statuses if s.period_mean_us > 0] or [np.nan], float)
    means = np.array([s.period_mean_us for s in statuses if s.period_mean_us > 0] or [np.nan], float)
    return {"cycles": int(statuses[-1].cycles), "overruns": int(statuses[-1].overruns),
            "period_max_error_us_median": float(np.median(errs)), "period_max_error_us_max": float(np.max(errs)),
            "period_mean_us_median": float(np.median(means))}


def read_log(path: pathlib.Path):
    import lcm
    from exemplar_lcm.exemplar import fw_status_t, sim_truth_t

    truth, status = [], []
    for ev in lcm.EventLog(str(path), "r"):
        if ev.channel == "EXEMPLAR_SIM_TRUTH":
            truth.append(sim_truth_t.decode(ev.data))
        elif ev.channel == "EXEMPLAR_FW_STATUS":
            status.append(fw_status_t.decode(ev.data))
    truth.sort(key=lambda m: m.utime)
    return truth, status


def run(args) -> int:
    from exemplar import success
    from exemplar.fw_upload import FirmwareLink, FirmwareProcess, STATES
    from exemplar.netns import LCM_URL, NetNamespace, lcm_tool
    from exemplar.perceive import BoxObserver, write_measured_scene

    wall0 = time.monotonic()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    plan_args = list(args.plan_arg or ())
    first_posture, planned = plan_before_start(args, out, plan_args)
    if planned:
        summary, plan_bytes, plan, duration = planned

    ns = NetNamespace()
    procs = []
    try:
        logger = ns.popen([lcm_tool("lcm-logger"), "--lcm-url", LCM_URL, "-f", str(out / "run.lcm")],
                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        procs.append(logger)
        # Lockstep waits long for the other side: a 100 ms stall of a process on
        # this shared machine made the simulator go limp mid-tumble in a trial.
        fw_args = ["--transport", "lcm", "--lcm-url", LCM_URL, "--quiet"] + \
            ([] if args.realtime else ["--lockstep", "--lockstep-timeout", str(args.lockstep_timeout)])
        fw = FirmwareProcess(BIN / "exemplar-fw", fw_args + list(args.fw_arg or ()), ns=ns, log_dir=out)
        lc = ns.lcm()
        with ns.entered():
            link = FirmwareLink(lc)
            observer = BoxObserver(lc)
        link.wait_alive(timeout=5)
        sim_args = [str(BIN / "exemplar-sim"), "--lcm-url", LCM_URL, "--plan", str(first_posture),
                    "--target", str(args.target), "--brakes"] + \
            (["--fifo"] if args.realtime else ["--lockstep", "--command-timeout-ms", str(int(args.lockstep_timeout * 1000))])
        if args.scenario:
            sim_args += ["--scenario", str(args.scenario)]
        sim_args += list(args.sim_arg or ())
        with open(out / "sim.log", "w") as simlog:
            sim = ns.popen(sim_args, stdout=simlog, stderr=subprocess.STDOUT)
        procs.append(sim)
        link.wait_status(lambda s: s.joint_state_step >= 0, timeout=5, what="the first joint state reaching the firmware")
        if args.perceive:
            link.wait(lambda: len(observer.samples) >= args.perceive_samples, timeout=args.timeout,
                      what=f"{args.perceive_samples} valid box_state_t samples from the vision node")
            offsets = write_measured_scene(args.scene, observer.samples, out / "scene-measured.json")
            log(f"box seen {offsets['along'] * 100:+.1f} cm along, {offsets['across'] * 100:+.1f} cm across, "
                f"yaw {math.degrees(offsets['yaw']):+.1f} deg from where the scene expects it "
                f"({offsets['samples']} samples): planning for it")
            summary, plan_bytes, plan, duration = plan_for(args, out, plan_args + ["--scene", str(out / "scene-measured.json")])
        log(f"uploading the plan ({len(plan_bytes)} bytes) over LCM")
        link.upload(plan_bytes)
        link.command("load")
        if args.box_kp >= 0 or args.box_kd >= 0 or args.joint_gain_scale >= 0:
            link.command("set_gains", box_kp=args.box_kp, box_kd=args.box_kd, joint_gain_scale=args.joint_gain_scale)
            log(f"gains: box kp {args.box_kp}, kd {args.box_kd}, joint gain scale {args.joint_gain_scale} (< 0: the plan's)")
        link.command("arm")
        log("armed: approaching the plan's first posture")
        deadline = time.monotonic() + args.timeout
        while True:
            try:
                link.command("start", timeout=1.0)
                break
            except Exception as e:  # the approach is still going: try again
                if time.monotonic() > deadline:
                    raise RunError(3, f"START was not accepted within {args.timeout} s: {e}")
                link.pump(0.05)
        log(f"running the {duration:.2f} s plan")
        t_start_status = link.status.utime
        link.wait_status(lambda s: s.state in (4, 5), timeout=args.timeout + duration * 20,
                         what="the firmware reaching DONE (or FAULT)")
        if link.status.state == 5:
            log(f"firmware FAULT: bits 0x{link.status.fault_bits:x}")
        # Let the box settle: watch simulated time through the status utime.
        t_done = link.status.utime
        link.wait_status(lambda s: s.utime - t_done >= (args.settle + 0.2) * 1e6, timeout=args.timeout + 60,
                         what=f"{args.settle + 0.2} s of simulated time after the plan ended")
        final_state = STATES.get(link.status.state, "?")
    finally:
        for p in reversed(procs):
            if p.poll() is None:
                p.terminate()
        for p in procs:
            try:
                p.wait(timeout=5)
            except subprocess.TimeoutExpired:
                p.kill()
        try:
            fw.stop()
        except NameError:
            pass
        ns.close()

    truth_msgs, statuses = read_log(out / "run.lcm")
    return judge(args, out, summary, plan, duration, truth_msgs, statuses, t_start_status * 1e-6, final_state, wall0)


def judge(args, out: pathlib.Path, summary, plan, duration, truth_msgs, statuses, t_start_fallback, final_state,
          wall0) -> int:
    """The verdict from the truth (out/run.lcm's sim_truth_t) and the firmware's statuses (objects with
    state, fault_bits, utime in simulated us, plan_time in s): run.npz, plots, result.json, the report;
    0 on success, 1 on failure. t_start_fallback (s) if no status saw RUNNING."""
    from exemplar import success

    truth = success.truth_arrays(truth_msgs)
    running = [s for s in statuses if s.state == 3]
    t_start = (min(s.utime - s.plan_time * 1e6 for s in running) * 1e-6) if running else t_start_fallback
    tumble = float(json.loads((out / "plan" / "regions.json").read_text())["target"]["tumble_angle"])
    demo = json.loads(pathlib.Path(args.demo).read_text())
    hands = [0 if c["hand"] == "right" else 1 for c in demo["contacts"]]
    active = [tuple(c["active"]) for c in demo["contacts"]]
    t0_demo = demo["trajectory"]["t"][0]
    active = [(a - t0_demo, b - t0_demo) for a, b in active]
    force_plan = np.stack([np.linalg.norm(plan["hand_force"][:, 3 * h:3 * h + 3], axis=1) for h in range(2)], 1)
    verdict = success.evaluate(
        truth, t_start=t_start, t_end=t_start + duration, tumble_angle=tumble, active=active, hands=hands,
        planned_force_peak=float(force_plan.sum(axis=1).max()), beta=args.beta,
        effort=np.array(plan.effort[:plan.joint_count]), fault_bits=np.array([s.fault_bits for s in statuses]))

    np.savez(out / "run.npz", t_plan=plan.t, theta_plan=plan["box_theta"], force_plan=force_plan,
             t=truth["t"], theta=truth["theta"], force=np.linalg.norm(truth["hand_force"], axis=2),
             t_start=t_start, tumble_angle=tumble, title=np.array(f"{pathlib.Path(args.target).stem}: planned vs measured"))
    if args.plots:
        log("drawing the plan's report (regions, Fig 3 forces, joints), planned vs measured and the filmstrip")
        for module, doc, png in (("plot_regions", "regions", "regions"), ("plot_forces", "forces", "fig3-forces"),
                                 ("plot_joints", "joints", "joints")):
            subprocess.run([sys.executable, "-m", f"exemplar.{module}", str(out / "plan" / f"{doc}.json"),
                            str(out / "plan" / f"{png}.png")], capture_output=True)
        subprocess.run([sys.executable, "-m", "exemplar.plot_run", str(out / "run.npz"), str(out / "planned-vs-measured.png")])
        try:
            # the frames from just before START to 1 s after the plan, like the paper's Fig 10
            subprocess.run([sys.executable, "-m", "exemplar.filmstrip", str(out / "run.lcm"), str(out / "filmstrip.png"),
                            "--start", f"{t_start - 0.2:.3f}", "--end", f"{t_start + duration + 1.0:.3f}"], timeout=120)
        except (subprocess.TimeoutExpired, FileNotFoundError):
            pass

    wall = time.monotonic() - wall0
    measured_peak = float(np.linalg.norm(truth["hand_force"], axis=2).max())
    timing = loop_timing(statuses)
    late = re.search(r"real time: (\d+) steps more than 1 ms late, the latest ([\d.]+) ms",
                     (out / "sim.log").read_text() if (out / "sim.log").exists() else "")
    if late:
        timing["sim_late_steps"], timing["sim_max_lateness_ms"] = int(late[1]), float(late[2])
    result = {"success": verdict.ok, "final_state": final_state, "wall_time_s": wall, "timing": timing,
              "plan": {"contacts": summary["contacts"], "psi": summary["psi"], "phi": summary["phi"],
                       "peak_planned_force": float(force_plan.max())},
              "measured": {"peak_hand_force": measured_peak, "final_theta_deg": math.degrees(truth["theta"][-1])},
              **verdict.as_dict()}
    (out / "result.json").write_text(json.dumps(result, indent=2))
    print(f"plan: feasible; contacts " + ", ".join(f"{c['name']} edge {c['edge']} u={c['u']:.3f}" for c in summary["contacts"]))
    print(f"peak hand force: planned {force_plan.max():.1f} N, measured {measured_peak:.1f} N")
    print(verdict.report())
    if args.realtime:
        print(f"firmware 1 kHz timer: {timing['cycles']} cycles, {timing['overruns']} deadline misses, period error "
              f"per 100 ms: median of maxima {timing['period_max_error_us_median']:.0f} us, worst "
              f"{timing['period_max_error_us_max']:.0f} us"
              + (f"; simulator: {timing['sim_late_steps']} steps > 1 ms late, worst {timing['sim_max_lateness_ms']:.1f} ms"
                 if "sim_late_steps" in timing else ""))
    print(f"firmware final state {final_state}; wall time {wall:.1f} s; outputs in {out}")
    print("SUCCESS" if verdict.ok else "FAILED")
    return 0 if verdict.ok else 1


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m exemplar.run", description=__doc__.split("\n\n")[0])
    ap.add_argument("demo", help="demonstration JSON (docs/demonstration-format.md)")
    ap.add_argument("target", help="target object JSON")
    ap.add_argument("--scenario", help="simulator scenario JSON (sim/README.md)")
    ap.add_argument("--out", default=str(ROOT / "out" / "run"), help="output folder")
    ap.add_argument("--realtime", action="store_true", help="firmware on its 1 kHz timer, simulator in real time")
    ap.add_argument("--settle", type=float, default=1.0, help="s to wait after the plan before judging (>= 1)")
    ap.add_argument("--beta", type=float, default=0.5, help="the plan's quality parameter (force bound 1/beta)")
    ap.add_argument("--timeout", type=float, default=30.0, help="s to wait for each part before giving up")
    ap.add_argument("--box-kp", type=float, default=-1.0, help="box servo kp override, N m/rad (< 0: the plan's)")
    ap.add_argument("--box-kd", type=float, default=-1.0, help="box servo kd override, N m s/rad (< 0: the plan's)")
    ap.add_argument("--joint-gain-scale", type=float, default=-1.0, help="multiplies the plan's joint gains (< 0: 1)")
    ap.add_argument("--scene", default=str(ROOT / "data" / "scene.json"), help="the scene the box is expected in")
    ap.add_argument("--no-perceive", dest="perceive", action="store_false",
                    help="plan for the box where the scene expects it, not where the vision node sees it")
    ap.add_argument("--perceive-samples", type=int, default=20, help="box_state_t samples averaged (60 Hz)")
    ap.add_argument("--transport", choices=("lcm", "can"), default="lcm",
                    help="the firmware's link to the drives, vision and host: LCM, or SocketCAN (vcan0..4; "
                         "run it inside tests/vcan/run.sh where the kernel has no CAN)")
    ap.add_argument("--lockstep-timeout", type=float, default=2.0,
                    help="s either side waits for the other in lockstep before stepping on its own (and faulting)")
    ap.add_argument("--no-plots", dest="plots", action="store_false",
                    help="no plots (the plan report's, planned vs measured, the filmstrip): for batches of trials")
    ap.add_argument("--sim-arg", action="append", help="extra argument passed to exemplar-sim (e.g. fault injection)")
    ap.add_argument("--fw-arg", action="append", help="extra argument passed to exemplar-fw")
    ap.add_argument("--plan-arg", action="append", help="extra argument passed to exemplar-plan plan")
    args = ap.parse_args(argv)
    # Under `python -m exemplar.run` this file is __main__, and what other
    # modules (exemplar.run_can) raise is exemplar.run's RunError: catch both.
    from exemplar import run as this_module

    run_errors = (RunError, this_module.RunError)
    try:
        if args.transport == "can":
            from exemplar import run_can  # the same loop with the firmware on SocketCAN (issue 7)

            return run_can.run(args)
        return run(args)
    except run_errors as e:
        print(f"exemplar run: {e}", file=sys.stderr)
        return e.code
    except TimeoutError as e:
        print(f"exemplar run: timed out: {e}", file=sys.stderr)
        return 3


if __name__ == "__main__":
    raise SystemExit(main())
