"""The closed loop's link to the firmware and the simulator: what the one
sequence (exemplar.run.sequence) needs from a transport, Cheetah-Software style
(one runner, two bridges): LcmLink (exemplar.run.lcm_link: the processes in a
private network namespace, LCM multicast, lcm-logger) and CanLink
(exemplar.run.can_link: SocketCAN buses, python-can, candump, QEMU aware).

A link owns its processes: start() brings them up and returns once the
firmware has taken a first joint state; stop() ends every one of them, whatever
happened. In between the sequence sends commands and the plan, and waits on the
firmware's status (objects shaped like fw_status_t: state, fault_bits,
last_refusal, last_command_sequence, cycles, utime in simulated us, plan_time
in s, ...). Failures are RunError with the run's exit status: Refused (a
command the firmware refused, .reason its refusal code), a timeout
(TimeoutError: a part that did not answer, exit 3, its message naming what was
awaited).
"""
from __future__ import annotations

import abc
import os
import sys
import time


CONTACT_RAMP_S = 0.3  # exemplar-fw's default --contact-ramp-s: ARMED's guarded close, after the approach

# The simulator's control channel (LCM, whatever carries the firmware's traffic): the host's
# clock grants out, the simulator's status (STATE_HELD) and its final count of the run in.
CH_SIM_TIMING = "EXEMPLAR_SIM_TIMING"
CH_SIM_STATUS = "EXEMPLAR_SIM_STATUS"
CH_SIM_CLOCK = "EXEMPLAR_SIM_CLOCK"
SIM_CONTROL_CHANNELS = (CH_SIM_TIMING, CH_SIM_STATUS)  # what the host hears of it


def log(msg: str) -> None:
    print(f"[{time.strftime('%H:%M:%S')}] {msg}", file=sys.stderr, flush=True)


class RunError(RuntimeError):
    """The run stops; .code is its exit status (1 ran and failed, 2 no plan / bad input, 3 no answer)."""

    def __init__(self, code: int, msg: str):
        super().__init__(msg)
        self.code = code


class NoAnswer(RunError, TimeoutError):
    """A part did not answer in time (exit 3); the message names what was awaited."""

    def __init__(self, msg: str):
        super().__init__(3, msg)


class Refused(RunError):
    """A command the firmware refused (exit 1 unless the sequence decides otherwise)."""

    def __init__(self, command: str, status, message: str):
        super().__init__(1, message)
        self.command, self.status, self.reason = command, status, status.last_refusal


# The CPUs this process was given, before leave_cpu() narrows them for one run.
ALLOWED_CPUS = sorted(os.sched_getaffinity(0))


def realtime_cpu(choice: str) -> int | None:
    """--rt-cpu: the CPU that the firmware and the simulator share in real time, or None.

    auto takes the highest CPU this process may run on, when it may run on two or more
    (the host and everything else keep the others); none, or a single CPU, leaves
    placement to the kernel. Why one shared CPU: docs/realtime.md (on a VM whose vCPUs
    the hypervisor pauses for ~2-15 ms, a pause of the simulator's vCPU alone starved
    the firmware of joint states; on one vCPU both stop together)."""
    allowed = ALLOWED_CPUS
    if choice == "none":
        return None
    if choice == "auto":
        return allowed[-1] if len(allowed) >= 2 else None
    try:
        cpu = int(choice)
    except ValueError:
        raise RunError(2, f"--rt-cpu must be auto, none or a CPU number, got {choice!r}") from None
    if cpu not in allowed:
        raise RunError(2, f"--rt-cpu {cpu}: this process may run only on CPUs {allowed}")
    return cpu


def leave_cpu(cpu: int) -> None:
    """Moves every thread of this process off `cpu` (children started later inherit it).

    The real-time pair's packets cross the kernel's loopback in softirq context, and part of
    that work is deferred to the CPU's ksoftirqd thread, which is SCHED_OTHER: any
    normal-priority process on the real-time CPU delays it by up to its time slice. Measured
    with one spinning process pinned to that CPU: the firmware's commands and the simulator's
    joint states reached their sockets 5-7 ms late in bursts, a joint-state publish took 2.9 ms
    of wall time, and 4 of 50 real-time runs faulted joint_stale (docs/realtime.md)."""
    others = set(ALLOWED_CPUS) - {cpu}
    if not others:
        return
    for tid in os.listdir("/proc/self/task"):
        try:
            os.sched_setaffinity(int(tid), others)
        except OSError:  # a thread that has just ended
            pass


class SimControl:
    """The simulator's control channel, an lcm.LCM the caller pumps: clock grants out (sim_clock_t
    on EXEMPLAR_SIM_CLOCK, to exemplar-sim --clock-grants), where the simulator holds (sim_status_t
    STATE_HELD) and its sim_timing_t, published as it exits, in. Over LCM it shares the run's URL;
    over CAN it is the only LCM of the run (the buses carry only what a robot's would)."""

    def __init__(self, lc):
        self.lc = lc
        self.held_us = -1   # simulated us at which the simulator last said it holds
        self.timing = None  # its sim_timing_t, once it has stopped
        self.grants: list[int] = []  # every clock grant sent, simulated us (result.json)
        lc.subscribe(CH_SIM_STATUS, self._on_status)
        lc.subscribe(CH_SIM_TIMING, self._on_timing)

    def _on_status(self, channel, data):
        from exemplar_lcm.exemplar import sim_status_t

        s = sim_status_t.decode(data)
        if s.state == sim_status_t.STATE_HELD:
            self.held_us = max(self.held_us, s.sim_utime)

    def _on_timing(self, channel, data):
        from exemplar_lcm.exemplar import sim_timing_t

        self.timing = sim_timing_t.decode(data)

    def grant(self, until_s: float) -> int:
        """Lets the simulator step to until_s (whole 1 ms steps); returns that time in us."""
        from exemplar_lcm.exemplar import sim_clock_t

        until_us = int(round(until_s * 1e3)) * 1000
        m = sim_clock_t()
        m.utime, m.run_until_utime = int(time.time() * 1e6), until_us
        self.grants.append(until_us)
        self.lc.publish(CH_SIM_CLOCK, m.encode())
        return until_us


class Link(abc.ABC):
    """The firmware and the simulator as the sequence sees them."""

    name = "?"                    # "LCM", "CAN": in the log lines ("uploading the plan ... over LCM")
    box_wait_what = "valid box states from the vision node"
    box_seen_where = ""           # " on CAN": where "box seen" was seen
    box_samples_noun = "samples"
    retry_pause = 0.05            # s between START tries during the approach
    start_timeout = 1.0           # s for the answer to START (then it is sent again)

    def __init__(self, args, out, wall0: float | None = None):
        self.args, self.out = args, out
        self.wall0 = time.monotonic() if wall0 is None else wall0
        self.phases: dict[str, float] = {}
        self.box_samples: list = []
        self.sim_control: SimControl | None = None  # set by start() where the simulator takes clock grants

    # -- the sequence's milestones (wall s since the run began) ---------------------
    def mark(self, phase: str) -> None:
        self.phases[phase] = round(time.monotonic() - self.wall0, 2)

    # -- before anything starts ---------------------------------------------------
    def check(self) -> None:
        """RunError(2) if this link cannot run with these arguments here (called before planning)."""

    # -- the parts ----------------------------------------------------------------
    @abc.abstractmethod
    def start(self, first_posture) -> None:
        """Starts every part (the simulator at the plan file first_posture's q[0]); returns when the
        firmware has taken its first joint state."""

    @abc.abstractmethod
    def stop(self) -> None:
        """Stops every part that was started (safe to call after a failed start)."""

    # -- the firmware's status ----------------------------------------------------
    @property
    @abc.abstractmethod
    def status(self):
        """The latest status (None before the first)."""

    @abc.abstractmethod
    def pump(self, seconds: float) -> None:
        """Takes in what arrives within `seconds`."""

    @abc.abstractmethod
    def wait(self, pred, what: str, timeout: float | None = None):
        """Until pred() holds; TimeoutError naming `what` if a part stops answering. `timeout` (wall
        s) is the sequence's expectation; a link that measures progress instead (CAN, under QEMU)
        may wait as long as the firmware's cycles advance."""

    @abc.abstractmethod
    def wait_status(self, pred, what: str, timeout: float | None = None):
        """Until a status received from now on satisfies pred; returns the latest status."""

    # -- commands and the plan ------------------------------------------------------
    @abc.abstractmethod
    def command(self, name: str, timeout: float | None = None, **gains):
        """Sends command `name` (load, arm, start, abort, reset, set_gains with box_kp, box_kd,
        joint_gain_scale); returns the status answering it, raises Refused or TimeoutError."""

    @abc.abstractmethod
    def upload(self, plan: bytes) -> dict:
        """Uploads the plan table; RunError(2) if refused, TimeoutError/RunError(3) without an answer."""

    # -- real time: the one CPU the firmware and the simulator share ----------------------
    rt_cpu: int | None = None  # chosen by choose_rt_cpu() in check(); None: the kernel places them

    def choose_rt_cpu(self) -> None:
        """Real time: the CPU of --rt-cpu (realtime_cpu(); docs/realtime.md) for both parts; this
        process, and every process it starts after this, leaves that CPU to them."""
        if self.args.realtime:
            self.rt_cpu = realtime_cpu(getattr(self.args, "rt_cpu", "auto"))
            if self.rt_cpu is not None:
                leave_cpu(self.rt_cpu)

    def rt_cpu_args(self) -> list[str]:
        """`--cpu N` for exemplar-fw and exemplar-sim when a CPU was chosen (and says so once)."""
        if self.rt_cpu is None:
            return []
        log(f"real time: the firmware and the simulator share CPU {self.rt_cpu} (--rt-cpu)")
        return ["--cpu", str(self.rt_cpu)]

    # -- the simulated clock (lockstep with clock grants) ---------------------------------
    # A link whose simulator steps only as far as the host grants (exemplar-sim --clock-grants)
    # has `clocked` True: the sequence then grants the clock up to each of its moments and
    # acts while the simulator holds there, so every command takes effect at a stated
    # simulated time and the run's physics does not depend on how fast the host is.
    clocked = False

    def clock(self, until_s: float, what: str) -> None:
        """Lets the simulator step to `until_s` s of simulated time and returns once it holds
        there (TimeoutError naming `what` if it does not). Without clock grants: nothing."""
        if not self.clocked:
            return
        ctl = self.sim_control
        until_us = ctl.grant(until_s)
        # The simulator steps as fast as the firmware answers; wall time is only the patience.
        timeout = self.args.timeout_s + 20.0 * max(0.0, until_s - ctl.held_us * 1e-6)
        self.wait(lambda: self.held(until_us), what, timeout)

    def held(self, until_us: int) -> bool:
        """The simulator holds at until_us and this process has everything it sent before (LCM:
        one socket in order, so its STATE_HELD says so)."""
        return self.sim_control.held_us >= until_us

    @property
    def grants(self) -> list[int]:
        """The clock grants sent (simulated us), for result.json's "reproducibility"."""
        return self.sim_control.grants if self.sim_control is not None else []

    def wait_approach(self, armed) -> None:
        """After ARM (`armed`: the status answering it): wait until START may be accepted, if this
        link can tell; the sequence retries START while the firmware refuses it with APPROACH."""

    # -- after the run ------------------------------------------------------------
    @abc.abstractmethod
    def records(self):
        """(sim_truth_t messages sorted by time, the firmware's statuses, the simulator's
        sim_timing_t or None) of the run, once stopped."""

    def cycle_periods(self, statuses) -> dict | None:
        """The firmware's cycle periods measured outside the firmware over the judged run (statuses:
        the judged ones), for result.json's timing["cycle_periods"] (CAN in real time: from the
        candump log); None where the link has no such measurement."""
        return None

    def fault_detail(self, status) -> str:
        """More about a FAULT status for the log line (", fault_node 9")."""
        return ""

    def report(self, out, run: dict) -> None:
        """Link-specific results once judged (CAN: result.json's "can" section and its line)."""
