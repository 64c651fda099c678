"""The verdict of a closed-loop run: from the simulator's truth and the
firmware's statuses, exemplar.run.success's checks, run.npz, the plots, result.json
and the report lines; exit 0 on success, 1 on failure."""
from __future__ import annotations

import json
import math
import pathlib
import subprocess
import sys
import time

import numpy as np

from exemplar.formats import demonstration, library
from exemplar.formats.fw_codes import State
from exemplar.run.link import log


def loop_timing(statuses) -> dict:
    """The firmware's loop timing from its fw_status_t (every 100 ms: the
    interval's mean period and worst period error; overruns over the run)."""
    if not statuses:
        return {"cycles": 0, "overruns": 0, "period_max_error_us_median": float("nan"),
                "period_max_error_us_max": float("nan"), "period_mean_us_median": float("nan")}
    errs = np.array([s.period_max_error_us for s in statuses if s.period_mean_us > 0] or [np.nan], float)
    means = np.array([s.period_mean_us for s in statuses if s.period_mean_us > 0] or [np.nan], float)
    cycles, overruns = int(statuses[-1].cycles), int(statuses[-1].overruns)
    return {"cycles": cycles, "overruns": overruns, "overrun_fraction": overruns / cycles if cycles else float("nan"),
            "period_max_error_us_median": float(np.median(errs)), "period_max_error_us_max": float(np.max(errs)),
            "period_mean_us_median": float(np.median(means))}


# sim_truth_t as LCM encodes it (big-endian, fixed size: lcmtypes/sim_truth_t.lcm), so that a
# run's ~7000 truth messages decode in one numpy call: decoding them one by one in Python was
# the host's largest cost after its imports (about 0.5 CPU s a trial; issue 12 item 7).
TRUTH_DTYPE = [("fingerprint", ">i8"), ("utime", ">i8"), ("step", ">i8"), ("box_position", ">f8", 3),
               ("box_quaternion", ">f8", 4), ("box_linear_velocity", ">f8", 3), ("box_angular_velocity", ">f8", 3),
               ("box_theta", ">f4"), ("hand_in_contact", "i1", 2), ("hand_force", ">f4", 6), ("hand_point", ">f4", 6),
               ("num_joints", "i1"), ("joint_position", ">f4", 24), ("joint_torque", ">f4", 24), ("box_pivot", ">f8", 3),
               ("hand_center", ">f4", 6), ("joint_velocity", ">f4", 24), ("table_contacts", ">i2"),
               ("robot_contacts", ">i2"), ("push_active", "i1"), ("box_depth", ">f4"), ("box_num_vertices", "i1"),
               ("box_vertices", ">f4", (16, 2))]


def decode_truth(payloads: list):
    """The sim_truth_t payloads as a numpy record array (fields by the message's names), or the
    decoded messages one by one if the layout does not match (a changed .lcm)."""
    from exemplar_lcm.exemplar import sim_truth_t

    dt = np.dtype(TRUTH_DTYPE)
    fp = sim_truth_t._get_packed_fingerprint()
    if payloads and all(len(d) == dt.itemsize for d in payloads) and payloads[0][:8] == fp:
        arr = np.frombuffer(b"".join(payloads), dtype=dt).view(np.recarray)
        ref = sim_truth_t.decode(payloads[0])
        if (arr[0].utime == ref.utime and arr[0].box_theta == np.float32(ref.box_theta)
                and list(arr[0].joint_velocity) == [np.float32(v) for v in ref.joint_velocity]):
            return arr
    return [sim_truth_t.decode(d) for d in payloads]


def read_log(path: pathlib.Path):
    import lcm
    from exemplar_lcm.exemplar import fw_status_t, sim_timing_t

    payloads, status, timing = [], [], None
    for ev in lcm.EventLog(str(path), "r"):
        if ev.channel == "EXEMPLAR_SIM_TRUTH":
            payloads.append(ev.data)
        elif ev.channel == "EXEMPLAR_FW_STATUS":
            status.append(fw_status_t.decode(ev.data))
        elif ev.channel == "EXEMPLAR_SIM_TIMING":
            timing = sim_timing_t.decode(ev.data)
    truth = decode_truth(payloads)
    if isinstance(truth, np.ndarray):
        truth = truth[np.argsort(truth.utime, kind="stable")]
    else:
        truth.sort(key=lambda m: m.utime)
    return truth, status, timing


def sim_timing(m) -> dict:
    """A sim_timing_t (the simulator's own count of its run) as result.json's timing["sim"]."""
    return {"lockstep": bool(m.lockstep), "steps": int(m.steps), "commanded_steps": int(m.commanded_steps),
            "simulated_s": m.sim_utime * 1e-6, "wall_s": float(m.wall_seconds),
            "steps_per_s": m.steps / m.wall_seconds if m.wall_seconds > 0 else 0.0,
            "limp_episodes": int(m.limp_episodes), "stale_commands": int(m.stale_commands),
            "bad_commands": int(m.bad_commands), "rx_errors": int(m.rx_errors),
            "late_steps": int(m.late_steps), "max_lateness_ms": m.max_lateness_us * 1e-3}


def judged_windows(summary, demo) -> tuple[list[int], list[tuple[float, float]]]:
    """Each contact's hand and the plan-time interval it is judged over: the demonstrated one
    (of a library's chosen strategy) times the plan's time scale, after its pre-roll. A slowed plan (summary
    "time_scale" > 1) plays every demonstrated time that much later; judged on the unslowed
    intervals, a press hand still landing was "off the surface" (0.10 s, a campaign box planned
    at 1.64x)."""
    contacts = demonstration.contacts(demonstration.read(library.chosen_demonstration(summary, demo)))
    summary = summary if isinstance(summary, dict) else {}
    scale, pre = float(summary.get("time_scale", 1.0)), float(summary.get("preroll_s", 0.0))
    return [c.hand for c in contacts], [(pre + scale * c.active[0], pre + scale * c.active[1]) for c in contacts]


def judge(args, out: pathlib.Path, summary, plan, duration, truth_msgs, statuses, t_start_fallback, final_state,
          wall0, timing_msg=None, cycle_periods=None) -> int:
    """The verdict from the truth (out/run.lcm's sim_truth_t) and the firmware's statuses (objects with
    state, fault_bits, utime in simulated us, plan_time in s): run.npz, plots, result.json, the report;
    0 on success, 1 on failure. t_start_fallback (s) if no status saw RUNNING; timing_msg: the
    simulator's sim_timing_t, if it came; cycle_periods: the firmware's periods measured outside it
    (exemplar.canbus.cycle_periods.period_stats: CAN in real time), timing["cycle_periods"]."""
    from exemplar.run import success

    truth = success.truth_arrays(truth_msgs)
    running = [s for s in statuses if s.state == State.RUNNING]
    t_start = (min(s.utime - s.plan_time * 1e6 for s in running) * 1e-6) if running else t_start_fallback
    tumble = float(json.loads((out / "plan" / "regions.json").read_text())["target"]["tumble_angle"])
    hands, active = judged_windows(summary, args.demo)
    force_plan = np.stack([np.linalg.norm(plan["hand_force"][:, 3 * h:3 * h + 3], axis=1) for h in range(2)], 1)
    verdict = success.evaluate(
        truth, t_start=t_start, t_end=t_start + duration, tumble_angle=tumble, active=active, hands=hands,
        planned_force_peak=float(force_plan.sum(axis=1).max()), beta=args.beta,
        effort=np.array(plan.effort[:plan.joint_count]), fault_bits=np.array([s.fault_bits for s in statuses]))

    np.savez(out / "run.npz", t_plan=plan.t, theta_plan=plan["box_theta"], force_plan=force_plan,
             t=truth["t"], theta=truth["theta"], force=np.linalg.norm(truth["hand_force"], axis=2),
             t_start=t_start, tumble_angle=tumble, title=np.array(f"{getattr(args, 'target_name', None) or pathlib.Path(args.target).stem}: planned vs measured"))
    if args.plots:
        log("drawing the plan's report (regions, Fig 3 forces, joints), planned vs measured and the filmstrip")
        for module, doc, png in (("regions", "regions", "regions"), ("forces", "forces", "fig3-forces"),
                                 ("joints", "joints", "joints")):
            subprocess.run([sys.executable, "-m", f"exemplar.plots.{module}", str(out / "plan" / f"{doc}.json"),
                            str(out / "plan" / f"{png}.png")], capture_output=True)
        subprocess.run([sys.executable, "-m", "exemplar.plots.run", str(out / "run.npz"), str(out / "planned-vs-measured.png")])
        try:
            # the frames from just before START to 1 s after the plan, like the paper's Fig 10
            subprocess.run([sys.executable, "-m", "exemplar.plots.filmstrip", str(out / "run.lcm"), str(out / "filmstrip.png"),
                            "--start-s", f"{t_start - 0.2:.3f}", "--end-s", f"{t_start + duration + 1.0:.3f}"], timeout=120)
        except (subprocess.TimeoutExpired, FileNotFoundError):
            pass

    wall = time.monotonic() - wall0
    measured_peak = float(np.linalg.norm(truth["hand_force"], axis=2).max())
    timing = loop_timing(statuses)
    if timing_msg is not None:
        timing["sim"] = sim_timing(timing_msg)
        if not timing_msg.lockstep:  # real time: how late its 1 kHz steps started
            timing["sim_late_steps"] = int(timing_msg.late_steps)
            timing["sim_max_lateness_ms"] = round(timing_msg.max_lateness_us * 1e-3, 3)
    if cycle_periods is not None:
        timing["cycle_periods"] = cycle_periods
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
        cp = timing.get("cycle_periods")
        print(f"firmware 1 kHz timer: {timing['cycles']} cycles, {timing['overruns']} deadline misses "
              f"({100 * timing['overrun_fraction']:.3f} %), period error "
              f"per 100 ms: median of maxima {timing['period_max_error_us_median']:.0f} us, worst "
              f"{timing['period_max_error_us_max']:.0f} us"
              + (f"; measured on the bus ({cp['periods']} periods of SERVO_TORSO in candump.log): period error p50 "
                 f"{cp['period_error_us_p50']:.0f} us, p99 {cp['period_error_us_p99']:.0f} us, max "
                 f"{cp['period_error_us_max']:.0f} us, {cp['late_cycles']} cycles more than a period late "
                 f"({100 * cp['late_fraction']:.3f} %)" if cp else "")
              + (f"; simulator: {timing['sim_late_steps']} steps > 1 ms late, worst {timing['sim_max_lateness_ms']:.1f} ms"
                 if "sim_late_steps" in timing else ""))
    print(f"firmware final state {final_state}; wall time {wall:.1f} s; outputs in {out}")
    print("SUCCESS" if verdict.ok else "FAILED")
    return 0 if verdict.ok else 1
