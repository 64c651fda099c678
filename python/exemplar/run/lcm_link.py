"""The closed loop's LCM bridge (exemplar.run.link): isolated from every other
run (exemplar.procs.isolation, --isolation: a private network namespace where
available, else an LCM URL and port of the run's own, ttl=0), lcm-logger
records every channel into OUT/run.lcm; exemplar-fw (lockstep, or its own 1 kHz
timer with --realtime) gets the plan over LCM chunks (exemplar.run.fw_upload);
exemplar-sim starts at the plan's first posture; this process is the host on
LCM: fw_command_t out, fw_status_t, plan_ack_t, box_state_t and the
simulator's final sim_timing_t in.

Outputs: OUT/run.lcm, OUT/sim.log (the simulator's stderr), OUT/exemplar-fw-*.log.
"""
from __future__ import annotations

import os
import subprocess

from exemplar.paths import BIN
from exemplar.procs.process import stop_processes, wait_quiet
from exemplar.run.link import SIM_CONTROL_CHANNELS, Link, Refused, RunError, SimControl, log

# COST_BREAKDOWN (issue 12 item 7), shipped demonstration onto box-30x52, lockstep; CPU s of
# each process of one trial (`python -m exemplar.run DEMO TARGET --no-plots`, utime+stime from
# /proc/PID/stat), 3-4 runs each on this 2-core machine under a load of about 10; ranges:
#                     exemplar-sim  host python  lcm-logger  exemplar-fw  exemplar-plan   total
#   every process hears every packet (before)
#                       1.46-2.21    1.19-1.88   0.61-0.88   0.41-0.69    0.43-0.62    4.3-6.4
#   kernel channel filters (host: lcm_filter; fw, sim: lcm_channel_filter.h)
#                       1.29-1.70    0.94-1.19   0.61-1.00   0.35-0.53    0.45-0.56    3.9-5.1
#   and --record truth (no lcm-logger; the simulator writes run.lcm)
#                       1.23         0.93        -           0.31         0.33         3.0
#   and the truth decoded by numpy (judge.read_log: 0.49 -> 0.03 CPU s)
#                       1.41-1.43    0.54-0.66   -           0.38-0.41    0.47-0.48    3.0
# About 4 LCM messages go out per simulated ms (joint state, truth, joint command; telemetry
# at 100 Hz, vision at 60 Hz) and each reached all four processes: a wake of LCM's receive
# thread, its notify pipe and the caller's poll() per message, about 16 wakes a step for 2
# wanted ones. `make bench` (python -m exemplar.run.bench --runs 3), same call, same load:
# filters off 1477 steps/s = 0.50 of the simulator's in-process lockstep rate, 4.90 CPU s a
# trial; filters on 1864 steps/s = 0.77, 3.91 CPU s. What is left is the physics (about 1.1
# CPU s for 6000-7000 steps, of which the limp steps while the host perceives and plans,
# and the 1.2 s of settling), the host's Python (0.4 s of imports, reading the log, judging)
# and the planner (two plans).
HOST_CHANNELS = ("EXEMPLAR_FW_STATUS", "EXEMPLAR_PLAN_ACK", "EXEMPLAR_BOX_STATE") + SIM_CONTROL_CHANNELS


class LcmLink(Link):
    name = "LCM"
    box_wait_what = "valid box_state_t samples from the vision node"
    box_samples_noun = "samples"
    retry_pause = 0.05
    start_timeout = 1.0

    def __init__(self, args, out, wall0=None):
        super().__init__(args, out, wall0)
        self.isolation_kind = None
        self.ns = self.fw = self.fw_link = self.observer = self.logger = self.sim = None
        self.clocked = not args.realtime

    # -- the parts ----------------------------------------------------------------
    def check(self) -> None:
        """Which isolation this run gets (before planning: no plan is made for a run that cannot start)."""
        from exemplar.procs.isolation import IsolationError, choose

        try:
            self.isolation_kind, _ = choose(getattr(self.args, "isolation", "auto"))
        except IsolationError as e:
            raise RunError(2, str(e))
        self.choose_rt_cpu()

    def start(self, first_posture) -> None:
        from exemplar.procs.isolation import IsolationError, isolate
        from exemplar.procs.lcm_filter import only_channels
        from exemplar.procs.netns import lcm_tool
        from exemplar.run.fw_upload import FirmwareLink, FirmwareProcess
        from exemplar.run.perceive import BoxObserver

        args, out = self.args, self.out
        try:
            self.ns = ns = isolate(self.isolation_kind or getattr(args, "isolation", "auto"))
        except IsolationError as e:
            raise RunError(2, str(e))
        LCM_URL = ns.url
        log(f"{ns.describe()}")
        self.log_path = out / "run.lcm"
        self.record_truth_only = getattr(args, "record", "all") == "truth"
        if not self.record_truth_only:
            self.logger = ns.popen([lcm_tool("lcm-logger"), "--lcm-url", LCM_URL, "-f", str(self.log_path)],
                                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        # Lockstep waits long for the other side: a 100 ms stall of a process on
        # this shared machine made the simulator go limp mid-tumble in a trial.
        fw_args = ["--transport", "lcm", "--lcm-url", LCM_URL, "--quiet", "--approach-s", str(args.approach_s)] + \
            ([] if args.realtime else ["--lockstep", "--lockstep-timeout-s", str(args.lockstep_timeout_s)])
        pin = self.rt_cpu_args()
        fw_args += pin
        self.fw = FirmwareProcess(BIN / "exemplar-fw", fw_args + list(args.fw_arg or ()), ns=ns, log_dir=out)
        lc = ns.lcm()
        with ns.entered():
            self.fw_link = FirmwareLink(lc)
            self.observer = BoxObserver(lc)
            self.sim_control = SimControl(lc)
        self.lc = lc
        if os.environ.get("EXEMPLAR_HOST_FILTER", "1") != "0":
            # COST_BREAKDOWN (above): the host hears only what it waits for.
            only_channels(lc, LCM_URL, HOST_CHANNELS)
        self.box_samples = self.observer.samples
        self.fw_link.wait_alive(timeout=5)
        sim_args = [str(BIN / "exemplar-sim"), "--lcm-url", LCM_URL, "--plan", str(first_posture),
                    "--target", str(args.target), "--brakes"] + \
            (["--fifo"] if args.realtime else
             ["--lockstep", "--clock-grants", "--command-timeout-s", str(args.lockstep_timeout_s)])
        sim_args += pin
        # The simulator writes its truth itself: the judge's input, whole and in simulated time
        # (lcm-logger, a normal-priority process, dropped 44 of 7721 truth messages in gaps of
        # 2-13 while a lockstep run settled at full speed). With --record truth it is OUT/run.lcm.
        self.truth_path = self.log_path if self.record_truth_only else out / "truth.lcm"
        sim_args += ["--log-truth", str(self.truth_path)]
        if args.scenario:
            sim_args += ["--scenario", str(args.scenario)]
        sim_args += list(args.sim_arg or ())
        with open(out / "sim.log", "w") as simlog:
            self.sim = ns.popen(sim_args, stdout=simlog, stderr=subprocess.STDOUT)
        self.fw_link.wait_status(lambda s: s.joint_state_step >= 0, timeout=5,
                                 what="the first joint state reaching the firmware")

    def stop(self) -> None:
        # The simulator, then the firmware (before its lockstep timeout lets it step on its
        # own and fault on stale joint states), then the logger once its file stops growing:
        # with two runs on two cores lcm-logger lagged the simulator by seconds, and stopping
        # both together cut a run's truth log at 3.96 of its 6.47 simulated s (a trial judged
        # "log ends early"). The simulator's sim_timing_t, published as it exits, arrives on
        # this process's own subscription.
        stop_processes([p for p in (self.sim,) if p is not None])
        if self.fw is not None:
            self.fw.stop()
        if self.logger is not None:
            wait_quiet(self.log_path, quiet_s=0.3, cap_s=30.0)
            stop_processes([self.logger])
        if self.sim is not None and self.fw_link is not None:
            try:
                self.fw_link.wait(lambda: self.sim_control.timing, 1.0, "the simulator's sim_timing_t")
            except TimeoutError:
                pass  # killed, or too old to publish it: the result has no timing["sim"]
        if self.ns is not None:
            self.ns.close()

    # -- the firmware's status ----------------------------------------------------
    @property
    def status(self):
        return self.fw_link.status if self.fw_link else None

    def pump(self, seconds: float) -> None:
        self.fw_link.pump(seconds)

    def wait(self, pred, what, timeout=None):
        return self.fw_link.wait(pred, self.args.timeout_s if timeout is None else timeout, what)

    def wait_status(self, pred, what, timeout=None):
        return self.fw_link.wait_status(pred, self.args.timeout_s if timeout is None else timeout, what)

    # -- commands and the plan ------------------------------------------------------
    def command(self, name, timeout=None, **gains):
        from exemplar.run.fw_upload import CommandRefused

        s = self.fw_link.command(name, timeout=2.0 if timeout is None else timeout, check=False, **gains)
        if s.last_refusal != 0:
            raise Refused(name.upper(), s, str(CommandRefused(name, s)))
        return s

    def upload(self, plan: bytes) -> dict:
        from exemplar.run.fw_upload import PlanRefused

        try:
            ack = self.fw_link.upload(plan)
        except PlanRefused as e:
            raise RunError(2, f"the firmware refused the plan over LCM: {e}")
        return {"bytes": len(plan), "resumed_from": self.fw_link.resumed_from, "next_offset": ack.next_offset}

    # -- after the run ------------------------------------------------------------
    def records(self):
        from exemplar.run.judge import read_log

        truth, statuses, logged_timing = read_log(self.out / "run.lcm")
        if getattr(self, "truth_path", None) is not None and self.truth_path != self.out / "run.lcm":
            truth, _, _ = read_log(self.truth_path)
        if getattr(self, "record_truth_only", False):
            statuses = list(self.fw_link.history)
        return truth, statuses, (self.sim_control.timing if self.sim_control else None) or logged_timing
