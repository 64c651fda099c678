"""Stopping a child process, written once: every part of the host runtime (the
closed-loop links, the network namespace, the firmware client, the vcan
scenarios) stops its processes through stop_process, and waits for a logger to drain with wait_quiet;
ChildGroup: the processes one isolation (a namespace, an LCM URL) started, stopped together."""
from __future__ import annotations

import pathlib
import subprocess
import time


def stop_process(p: subprocess.Popen, timeout: float = 5.0) -> int:
    """SIGTERM (if still running), then SIGKILL after `timeout` s; the exit status."""
    if p.poll() is None:
        p.terminate()
    try:
        return p.wait(timeout)
    except subprocess.TimeoutExpired:
        p.kill()
        return p.wait()


def stop_processes(procs, timeout: float = 5.0) -> list[int]:
    """stop_process of each, all signalled first so that they stop in parallel; their exit statuses."""
    procs = list(procs)
    for p in procs:
        if p.poll() is None:
            p.terminate()
    return [stop_process(p, timeout) for p in procs]


def wait_quiet(path, quiet_s: float = 1.0, cap_s: float = 120.0) -> None:
    """Until the file at `path` stops growing for quiet_s (at most cap_s): a logger (candump,
    lcm-logger) still writes what is queued in its socket after the sender has stopped."""
    path = pathlib.Path(path)
    end, size, t_size = time.monotonic() + cap_s, -1, time.monotonic()
    while time.monotonic() < end:
        n = path.stat().st_size if path.exists() else 0
        if n != size:
            size, t_size = n, time.monotonic()
        elif time.monotonic() - t_size >= quiet_s:
            return
        time.sleep(0.1)


class ChildGroup:
    """Processes started through `command(argv)` (what a subclass prefixes, e.g. nsenter), kept so
    that stop_children() stops whichever still run."""

    def __init__(self):
        self._children: list[subprocess.Popen] = []

    def command(self, argv) -> list[str]:
        return [str(a) for a in argv]

    def popen(self, argv, **kwargs) -> subprocess.Popen:
        """subprocess.Popen of command(argv); stopped by stop_children() if still running."""
        p = subprocess.Popen(self.command(argv), **kwargs)
        self._children.append(p)
        return p

    def run(self, argv, **kwargs) -> subprocess.CompletedProcess:
        return subprocess.run(self.command(argv), **kwargs)

    def stop_children(self, timeout: float = 3.0) -> None:
        """Stops the children still running and forgets them all."""
        stop_processes(self._children, timeout)
        self._children = []
