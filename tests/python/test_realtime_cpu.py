"""exemplar.run --rt-cpu and the --cpu options of exemplar-fw and exemplar-sim: the one CPU
that the firmware and the simulator share in real time (docs/realtime.md)."""
import os
import subprocess

import pytest

from exemplar.paths import BIN
from exemplar.run.link import RunError, realtime_cpu


def test_auto_takes_the_highest_allowed_cpu_or_none_on_one():
    allowed = sorted(os.sched_getaffinity(0))
    assert realtime_cpu("auto") == (allowed[-1] if len(allowed) >= 2 else None)
    assert realtime_cpu("none") is None
    assert realtime_cpu(str(allowed[0])) == allowed[0]


@pytest.mark.parametrize("bad", ["two", "4095", "-1"])
def test_a_cpu_the_run_may_not_use_is_refused_with_exit_2(bad):
    with pytest.raises(RunError) as e:
        realtime_cpu(bad)
    assert e.value.code == 2 and "--rt-cpu" in str(e.value)


def test_the_firmware_refuses_a_cpu_it_cannot_run_on():
    r = subprocess.run([str(BIN / "exemplar-fw"), "--transport", "lcm", "--lcm-url", "memq://", "--cpu", "4095",
                        "--no-realtime"], capture_output=True, text=True, timeout=20)
    assert r.returncode == 2 and "--cpu 4095: cannot run there" in r.stderr


def test_the_simulator_refuses_a_cpu_it_cannot_run_on(repo_root):
    r = subprocess.run([str(BIN / "exemplar-sim"), "--lcm-url", "memq://", "--duration-s", "0.01", "--cpu", "4095"],
                       capture_output=True, text=True, timeout=60, cwd=repo_root)
    assert r.returncode != 0 and "--cpu 4095: cannot run there" in r.stderr


def test_both_run_where_they_are_put():
    cpu = sorted(os.sched_getaffinity(0))[-1]
    p = subprocess.Popen([str(BIN / "exemplar-fw"), "--transport", "lcm", "--lcm-url", "memq://", "--cpu", str(cpu),
                          "--no-realtime", "--quiet"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        for _ in range(100):  # the firmware sets it before its transport opens; wait until it is up
            try:
                tids = os.listdir(f"/proc/{p.pid}/task")
                if all(os.sched_getaffinity(int(t)) == {cpu} for t in tids):
                    break
            except (FileNotFoundError, ProcessLookupError):
                pass
            subprocess.run(["sleep", "0.05"])
        assert p.poll() is None, p.stderr.read()
        assert {int(t): os.sched_getaffinity(int(t)) for t in os.listdir(f"/proc/{p.pid}/task")} == \
            {int(t): {cpu} for t in os.listdir(f"/proc/{p.pid}/task")}
    finally:
        p.terminate()
        p.wait(timeout=10)


@pytest.mark.skipif(len(os.sched_getaffinity(0)) < 2, reason="needs two CPUs to leave one")
def test_the_host_and_what_it_starts_leave_the_real_time_cpu():
    # In a child interpreter: leave_cpu() changes the affinity of the process that calls it.
    code = (
        "import os, subprocess, threading, time\n"
        "from exemplar.run.link import leave_cpu, ALLOWED_CPUS\n"
        "ev = threading.Event(); t = threading.Thread(target=ev.wait); t.start()\n"
        "leave_cpu(ALLOWED_CPUS[-1])\n"
        "masks = [sorted(os.sched_getaffinity(int(x))) for x in os.listdir('/proc/self/task')]\n"
        "child = subprocess.run(['python3', '-c', 'import os; print(sorted(os.sched_getaffinity(0)))'],\n"
        "                       capture_output=True, text=True).stdout.strip()\n"
        "ev.set(); t.join(); print(masks); print(child)\n")
    r = subprocess.run([os.sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    masks, child = r.stdout.splitlines()
    others = sorted(os.sched_getaffinity(0))[:-1]
    assert eval(masks) == [others, others] and eval(child) == others


def test_the_truth_writer_runs_just_below_a_fifo_simulator(tmp_path):
    # The simulator's truth-log writer must not be preempted by normal-priority work while it
    # holds a lock the loop wants (sim/src/truth_log.cpp): SCHED_FIFO one level below the loop.
    p = subprocess.Popen([str(BIN / "exemplar-sim"), "--lcm-url", "memq://", "--fifo", "--duration-s", "30",
                          "--log-truth", str(tmp_path / "truth.lcm")], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                         text=True)
    try:
        policies = {}
        for _ in range(200):
            try:
                policies = {int(t): (os.sched_getscheduler(int(t)), os.sched_getparam(int(t)).sched_priority)
                            for t in os.listdir(f"/proc/{p.pid}/task")}
            except (FileNotFoundError, ProcessLookupError):
                pass
            if p.poll() is not None or (os.SCHED_FIFO, 69) in policies.values():
                break
            subprocess.run(["sleep", "0.05"])
        assert p.poll() is None, p.stderr.read()
        if (os.SCHED_FIFO, 70) not in policies.values():
            pytest.skip("no permission for SCHED_FIFO here: every thread runs at normal priority")
        assert (os.SCHED_FIFO, 69) in policies.values(), policies
        assert all(pol == os.SCHED_FIFO for pol, _ in policies.values()), policies
    finally:
        p.terminate()
        p.wait(timeout=10)
