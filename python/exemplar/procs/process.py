"""Stopping a child process, written once: every part of the host runtime (the
closed-loop links, the network namespace, the firmware client, the vcan
scenarios) stops its processes through stop_process."""
from __future__ import annotations

import subprocess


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
