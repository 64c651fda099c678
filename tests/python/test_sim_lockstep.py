"""Process tests of exemplar-sim over LCM (issue 5): a small Python peer plays
the firmware's part in lockstep.

- determinism: the same scenario and the same command sequence give
  bit-identical sim_truth_t (as received, and in the --log-truth file) and
  box_state_t (vision noise is seeded);
- start order: simulator first or peer first, the run is the same;
- missing commands: when the peer stops answering, the simulator says so on
  stderr and in sim_status_t within 100 ms (plus scheduling slack), keeps
  stepping limp in real time at 1 kHz, and resumes lockstep when answers return;
- real time: without --lockstep it steps at 1 kHz of wall clock; stopped together
  with its peer (a paused machine), it resyncs and does not go limp.

Each scenario runs in its own isolation (exemplar.procs.isolation, pytest
--isolation: a private network namespace, loopback with a multicast route, or an
LCM URL and port of its own): the simulator is started inside it and the peer's
LCM sockets are made inside it.
The scenario functions return plain dicts; the tests assert on them.
"""
import re
import hashlib
import json
import pathlib
import subprocess
import sys
import time

import pytest

from exemplar.paths import BIN

ROOT = pathlib.Path(__file__).resolve().parents[2]
SIM = BIN / "exemplar-sim"
PLANNER = BIN / "exemplar-plan"
sys.path.insert(0, str(ROOT / "tools"))
from exemplar.procs.isolation import isolate  # noqa: E402
from exemplar.procs.process import stop_process  # noqa: E402

# ----------------------------------------------------------------------------- the peer


def peer_torques(state, q_hold, step):
    """The peer's command for a joint state: a PD hold of the first posture at the
    plans' gains (wrist_yaw damped within its 1 kHz limit), plus a slow push of the
    right arm toward the box. A function of the received state and step only."""
    import math
    kp = [200] * 3 + [100, 100, 100, 60, 10, 10, 10] * 2
    kd = [20] * 3 + [8, 8, 8, 5, 0.4, 0.8, 0.8] * 2
    tau = []
    for j in range(state.num_joints):
        target = q_hold[j]
        if j == 3:  # r_shoulder_pitch: lean into the box a little, then back
            target += 0.05 * math.sin(2 * math.pi * step / 1000.0)
        tau.append(kp[j] * (target - state.position[j]) - kd[j] * state.velocity[j])
    return tau


class Peer:
    """Answers joint_state_t with joint_command_t for the same step (lockstep);
    records what it receives. Its LCM sockets are made inside the namespace."""

    def __init__(self, ns, answer_until=None, silent_from=None, silent_for=0.0):
        import lcm
        from exemplar_lcm.exemplar import box_state_t, joint_command_t, joint_state_t, sim_status_t, sim_timing_t
        self.types = (joint_state_t, joint_command_t, box_state_t, sim_status_t)
        self.timing = None  # the simulator's sim_timing_t, published once as it stops
        self.truth, self.boxes, self.commands, self.states, self.statuses = {}, [], {}, [], []
        self.q_hold = None
        self.sequence = 0
        self.silent_from, self.silent_for, self.silent_until = silent_from, silent_for, None
        self.answer_until = answer_until
        with ns.entered():
            self.lc = lcm.LCM(ns.url)
            self.lc.subscribe("EXEMPLAR_JOINT_STATE", self.on_state)
            self.lc.subscribe("EXEMPLAR_SIM_TRUTH", self.on_truth)
            self.lc.subscribe("EXEMPLAR_BOX_STATE", lambda ch, data: self.boxes.append(data))
            self.lc.subscribe("EXEMPLAR_SIM_STATUS", self.on_status)
            self.lc.subscribe("EXEMPLAR_SIM_TIMING", lambda ch, data: setattr(self, "timing", sim_timing_t.decode(data)))
            self.lc.fileno()

    def on_truth(self, channel, data):
        step = int.from_bytes(data[16:24], "big", signed=True)  # after the fingerprint and utime
        self.truth.setdefault(step, data)

    def on_status(self, channel, data):
        m = self.types[3].decode(data)
        self.statuses.append((time.monotonic(), m.state, m.message))

    def on_state(self, channel, data):
        joint_state_t, joint_command_t = self.types[0], self.types[1]
        m = joint_state_t.decode(data)
        now = time.monotonic()
        self.states.append((now, m.step, m.drive_flags, list(m.torque[:m.num_joints])))
        if self.q_hold is None:
            self.q_hold = list(m.position[:m.num_joints])
        if self.answer_until is not None and m.step >= self.answer_until:
            return
        if self.silent_from is not None and m.step >= self.silent_from:
            if self.silent_until is None:
                self.silent_until = now + self.silent_for
            if now < self.silent_until:
                return
        c = joint_command_t()
        c.utime = m.utime
        c.step = m.step
        c.sequence = self.sequence
        c.mode = joint_command_t.MODE_TORQUE
        c.num_joints = m.num_joints
        tau = peer_torques(m, self.q_hold, m.step)
        c.torque = tau + [0.0] * (24 - len(tau))
        encoded = c.encode()
        self.commands.setdefault(m.step, encoded)
        self.sequence += 1
        self.lc.publish("EXEMPLAR_JOINT_COMMAND", encoded)

    def spin(self, seconds, until=None):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            if until is not None and until():
                return True
            self.lc.handle_timeout(10)
        return until() if until is not None else True


def start_sim(ns, args, stderr_path):
    with open(stderr_path, "w") as err:
        return ns.popen([SIM, "--lcm-url", ns.url, *args], stdout=subprocess.DEVNULL, stderr=err)


def finish(sim, timeout=10):
    try:
        return sim.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        stop_process(sim)
        return "timeout"


def digest(items):
    h = hashlib.sha256()
    for x in items:
        h.update(x)
    return h.hexdigest()


def logged_steps(path: pathlib.Path) -> list[int]:
    """The steps of the sim_truth_t the simulator wrote to its --log-truth file (it loses none,
    where a peer's multicast socket can drop datagrams on a loaded machine)."""
    import lcm
    if not path.exists():
        return []
    return sorted(int.from_bytes(ev.data[16:24], "big", signed=True)
                  for ev in lcm.EventLog(str(path), "r") if ev.channel == "EXEMPLAR_SIM_TRUTH")


def scenario_lockstep(ns, args):
    """One lockstep run; `order` sim-first or peer-first with a delay between."""
    steps, workdir = args["steps"], pathlib.Path(args["workdir"])
    log = workdir / f"truth-{args['tag']}.lcm"
    sim_args = ["--lockstep", "--duration-s", str(steps / 1000.0), "--plan", args["plan"],
                "--scenario", args["scenario"], "--log-truth", str(log)]
    stderr = workdir / f"sim-{args['tag']}.err"
    peer = None
    if args.get("order") == "peer-first":
        peer = Peer(ns)
        peer.spin(args.get("delay", 0.3))
        sim = start_sim(ns, sim_args, stderr)
    else:
        sim = start_sim(ns, sim_args, stderr)
        time.sleep(args.get("delay", 0.0))
        peer = Peer(ns)
    t0 = time.monotonic()
    peer.spin(60, until=lambda: steps in peer.truth)
    wall = time.monotonic() - t0
    rc = finish(sim)
    peer.spin(2.0, until=lambda: peer.timing is not None)
    return {
        "rc": rc, "wall": wall, "truth_steps": sorted(peer.truth), "timing": peer.timing,
        "truth": digest(peer.truth[k] for k in sorted(peer.truth)),
        "boxes": digest(peer.boxes), "n_boxes": len(peer.boxes),
        "commands": digest(peer.commands[k] for k in sorted(peer.commands)),
        "log": hashlib.sha256(log.read_bytes()).hexdigest() if log.exists() else None,
        "logged_steps": logged_steps(log),
        "statuses": [s[1] for s in peer.statuses], "stderr": stderr.read_text(),
    }


def scenario_missing(ns, args):
    """The peer answers `silent_from` steps, then stays silent for `silent_for` s, then answers again."""
    workdir = pathlib.Path(args["workdir"])
    stderr = workdir / "sim-missing.err"
    sim = start_sim(ns, ["--lockstep", "--duration-s", str(args["steps"] / 1000.0), "--plan", args["plan"]], stderr)
    peer = Peer(ns, silent_from=args["silent_from"], silent_for=args["silent_for"])
    peer.spin(60, until=lambda: args["steps"] in peer.truth)
    rc = finish(sim)
    last_answer = max(t for t, step, *_ in peer.states if step == args["silent_from"] - 1)
    limp = [(t, msg) for t, state, msg in peer.statuses if state == 2]
    resumed = [(t, msg) for t, state, msg in peer.statuses if state == 0 and "resumed" in msg]
    silent = [(t, step, flags, tau) for t, step, flags, tau in peer.states
              if limp and limp[0][0] <= t <= peer.silent_until]
    return {
        "rc": rc, "stderr": stderr.read_text(),
        "limp_after": limp[0][0] - last_answer if limp else None, "limp_message": limp[0][1] if limp else None,
        "resumed_message": resumed[0][1] if resumed else None,
        "silent_steps": [s[1] for s in silent], "silent_span": (silent[-1][0] - silent[0][0]) if len(silent) > 1 else 0,
        "silent_flags": sorted({s[2] for s in silent}), "silent_max_torque": max((max(map(abs, s[3])) for s in silent), default=0),
        "final_step": max(peer.truth) if peer.truth else None,
    }


def scenario_real_time(ns, args):
    """Without --lockstep: the peer answers whatever it receives; count the steps in wall time."""
    workdir = pathlib.Path(args["workdir"])
    stderr = workdir / "sim-rt.err"
    sim = start_sim(ns, ["--duration-s", str(args["seconds"]), "--plan", args["plan"]], stderr)
    peer = Peer(ns)
    peer.spin(30, until=lambda: sim.poll() is not None)
    rc = finish(sim)
    peer.spin(2.0, until=lambda: peer.timing is not None)
    running = [s for s in peer.states if s[1] > 0]
    return {"rc": rc, "stderr": stderr.read_text(), "timing": peer.timing, "first": running[0][1] if running else None,
            "last": running[-1][1] if running else None,
            "span": running[-1][0] - running[0][0] if len(running) > 1 else 0}


def simulator_pid(popen):
    """The exemplar-sim process itself: `popen`, or its child when the isolation runs it through a
    prefix (nsenter) that forks."""
    for _ in range(100):
        pids = [popen.pid] + [int(d) for d in __import__("os").listdir("/proc") if d.isdigit()]
        for pid in pids:
            try:
                exe = pathlib.Path(f"/proc/{pid}/exe").resolve()
                ppid = int(pathlib.Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[1])
            except (OSError, ValueError, IndexError):
                continue
            if exe == SIM.resolve() and (pid == popen.pid or ppid == popen.pid):
                return pid
        time.sleep(0.02)
    raise AssertionError("no exemplar-sim process under the isolation's prefix")


def scenario_paused(ns, args):
    """Real time; after `pause_at` steps the simulator is stopped (SIGSTOP) for `pause_s` seconds, as a
    whole machine paused by its hypervisor: no joint states, so the peer sends no commands either."""
    import os
    import signal
    workdir = pathlib.Path(args["workdir"])
    stderr = workdir / "sim-paused.err"
    sim = start_sim(ns, ["--duration-s", str(args["seconds"]), "--plan", args["plan"]], stderr)
    peer = Peer(ns)
    pid = simulator_pid(sim)
    peer.spin(30, until=lambda: any(step >= args["pause_at"] for _, step, *_ in peer.states))
    os.kill(pid, signal.SIGSTOP)
    time.sleep(args["pause_s"])
    os.kill(pid, signal.SIGCONT)
    peer.spin(30, until=lambda: sim.poll() is not None)
    rc = finish(sim)
    return {"rc": rc, "stderr": stderr.read_text(), "limp_statuses": [m for _, state, m in peer.statuses if state == 2],
            "answered_steps": sorted(peer.commands)}


# ----------------------------------------------------------------------------- pytest side


SCENARIOS = {"lockstep": scenario_lockstep, "missing": scenario_missing, "real_time": scenario_real_time,
             "paused": scenario_paused}


ISOLATION = ["auto"]  # pytest --isolation (set by the autouse fixture below)


@pytest.fixture(autouse=True)
def _isolation(isolation_mode):
    ISOLATION[0] = isolation_mode


def run_in_netns(scenario, args):
    """Runs SCENARIO in a fresh isolation (namespace or URL of its own); returns its result dict."""
    with isolate(ISOLATION[0]) as ns:
        return SCENARIOS[scenario](ns, args)


@pytest.fixture(scope="module")
def plan_file(tmp_path_factory):
    for exe in (SIM, PLANNER):
        if not exe.is_file():
            pytest.fail(f"{exe} is missing: build with `make` first", pytrace=False)
    out = tmp_path_factory.mktemp("plan") / "plan.bin"
    subprocess.run([str(PLANNER), "plan", str(ROOT / "data/demonstration.json"), str(ROOT / "data/targets/box-30x52.json"),
                    "-o", str(out)], check=True, capture_output=True, timeout=60)
    return str(out)


@pytest.fixture(scope="module")
def pushed_scenario(tmp_path_factory):
    path = tmp_path_factory.mktemp("scenario") / "pushed.json"
    path.write_text(json.dumps({
        "format": "exemplar-sim-scenario", "version": 1,
        "box": {"offset_along": 0.004, "offset_across": -0.01, "yaw": 0.02},
        "vision": {"position_noise": 0.002, "angle_noise": 0.01},
        "push": {"force": [0.0, 25.0, 0.0], "point": [0.3, 0.45], "time": 0.2, "duration": 0.15},
        "seed": 42}))
    return str(path)


def test_lockstep_is_bit_identical_for_the_same_scenario_and_commands(plan_file, pushed_scenario, tmp_path):
    args = {"steps": 800, "plan": plan_file, "scenario": pushed_scenario, "workdir": str(tmp_path)}
    a = run_in_netns("lockstep", dict(args, tag="a"))
    b = run_in_netns("lockstep", dict(args, tag="b"))
    for r in (a, b):
        assert r["rc"] == 0, r["stderr"]
        assert r["truth_steps"] == list(range(801)), "a truth message went missing"
        published = [n for n in range(100) if -(-round(n * 1e6 / 60) // 1000) * 1000 + 20000 <= 800000]
        assert r["n_boxes"] == len(published) == 47, "60 Hz vision, each capture published 20 ms later"
        assert "first joint_command_t received" in r["stderr"]
        assert "robot limp" not in r["stderr"]
    assert a["commands"] == b["commands"]
    assert a["truth"] == b["truth"]
    assert a["boxes"] == b["boxes"]
    assert a["log"] == b["log"] and a["log"] is not None
    for r in (a, b):  # the simulator's own count, as a message (sim_timing_t), not only on stderr
        t = r["timing"]
        assert t is not None and t.lockstep and t.steps == 800 and t.sim_utime == 800_000 and t.late_steps == 0
        assert t.commanded_steps == 800 and t.wall_seconds > 0 and f"done: {t.steps} steps" in r["stderr"]


def test_start_order_does_not_matter(plan_file, pushed_scenario, tmp_path):
    args = {"steps": 300, "plan": plan_file, "scenario": pushed_scenario, "workdir": str(tmp_path), "delay": 0.3}
    sim_first = run_in_netns("lockstep", dict(args, tag="sim-first", order="sim-first"))
    peer_first = run_in_netns("lockstep", dict(args, tag="peer-first", order="peer-first"))
    for r in (sim_first, peer_first):
        assert r["rc"] == 0, r["stderr"]
        # every step ran, in either order: the simulator's own truth log. (The peer's multicast
        # copies are not the measure here: beside a fuzzer, one run's peer missed steps 183-274,
        # large truth datagrams dropped from its receive buffer while it still answered each
        # joint state; test_lockstep_is_bit_identical_for_the_same_scenario_and_commands checks delivery.)
        assert r["logged_steps"] == list(range(301))
        assert r["truth_steps"] and set(r["truth_steps"]) <= set(range(301))
    assert "waiting for the first joint_command_t" in sim_first["stderr"]
    assert sim_first["stderr"].index("waiting for") < sim_first["stderr"].index("first joint_command_t received")
    assert peer_first["statuses"][0] == 1 and 0 in peer_first["statuses"], "WAITING, then RUNNING"
    assert sim_first["truth"] == peer_first["truth"]
    assert sim_first["log"] == peer_first["log"]


def test_missing_commands_make_the_robot_limp_within_100_ms_and_lockstep_resumes(plan_file, tmp_path):
    r = run_in_netns("missing", {"steps": 700, "plan": plan_file, "workdir": str(tmp_path),
                                 "silent_from": 200, "silent_for": 0.4})
    assert r["rc"] == 0, r["stderr"]
    assert r["limp_after"] is not None, r["stderr"]
    assert 0.095 <= r["limp_after"] <= 0.160, f"LIMP status {r['limp_after']:.3f} s after the last command"
    assert "no joint_command_t for step 200 within 100 ms: robot limp" in r["stderr"]
    assert "robot limp" in r["limp_message"]
    # Limp: still stepping in real time (about 1 kHz), every drive flagged, no torque.
    steps = r["silent_steps"]
    assert steps == sorted(steps) and steps[-1] - steps[0] >= 0.6 * 1000 * r["silent_span"]
    assert r["silent_span"] > 0.2
    assert r["silent_flags"] == [(1 << 17) - 1]
    assert r["silent_max_torque"] == 0
    assert r["resumed_message"] and "resumed" in r["resumed_message"]
    assert r["final_step"] == 700


def test_real_time_mode_steps_at_one_kilohertz(plan_file, tmp_path):
    r = run_in_netns("real_time", {"seconds": 0.6, "plan": plan_file, "workdir": str(tmp_path)})
    assert r["rc"] == 0, r["stderr"]
    assert "running (real time, 1 kHz)" in r["stderr"]
    # One step per millisecond of the schedule; a step far behind it resyncs the schedule
    # (wall time "slipped", sim/README.md) rather than racing, so that time is not counted.
    slipped = re.search(r"([0-9.]+) ms of wall time slipped", r["stderr"])
    assert slipped, r["stderr"]
    span = r["span"] - float(slipped.group(1)) * 1e-3
    rate = (r["last"] - r["first"]) / span
    assert 900 < rate < 1100, f"{rate:.0f} steps/s of the schedule ({slipped.group(1)} ms slipped)"
    t = r["timing"]
    assert t is not None and not t.lockstep and t.steps == 600 and t.max_lateness_us >= 0
    assert f"real time: {t.late_steps} steps more than 1 ms late, the latest {t.max_lateness_us * 1e-3:.3f} ms;" in r["stderr"]


def test_real_time_a_pause_of_the_whole_machine_is_not_a_missing_command(plan_file, tmp_path):
    # A command's age is counted in simulated ticks (docs/realtime.md): stopped for 300 ms with
    # its peer, the simulator resyncs and goes on under command; on the wall clock it went limp.
    r = run_in_netns("paused", {"seconds": 0.8, "plan": plan_file, "workdir": str(tmp_path), "pause_at": 200,
                                "pause_s": 0.3})
    assert r["rc"] == 0, r["stderr"]
    slipped = re.search(r"([0-9.]+) ms of wall time slipped", r["stderr"])
    assert slipped and float(slipped.group(1)) >= 250, r["stderr"]
    # The peer is a Python process: where it answered no state for 100 steps of its own (seen once
    # in a fresh clone's test-all beside a fuzzer: limp until step 758) the simulator rightly goes
    # limp. What must not happen is a limp that the pause itself causes: the peer answering every
    # step around it, the simulator limp on waking.
    steps = r["answered_steps"]
    silences = [(a, b) for a, b in zip(steps, steps[1:]) if b - a >= 100]
    after_pause = [(a, b) for a, b in silences if a > 200 + 5]
    if "robot limp" in r["stderr"] or r["limp_statuses"]:
        episodes = re.search(r"(\d+) limp episodes", r["stderr"])
        assert after_pause and episodes and int(episodes.group(1)) <= len(after_pause), \
            f"limp without a silence of the peer after the pause (silences {silences}):\n{r['stderr']}"
