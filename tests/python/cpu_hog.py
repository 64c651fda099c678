"""A CPU hog for the tests that must pass on a loaded machine: one busy process per core
(pure user-space spinning, nice 0) for as long as the `with` block runs."""
from __future__ import annotations

import contextlib
import multiprocessing
import os


def _spin() -> None:
    x = 0
    while True:
        x = (x * 1103515245 + 12345) & 0xFFFFFFFF


@contextlib.contextmanager
def cpu_hog(processes: int | None = None):
    n = processes or os.cpu_count() or 1
    ctx = multiprocessing.get_context("fork")
    hogs = [ctx.Process(target=_spin, daemon=True) for _ in range(n)]
    for p in hogs:
        p.start()
    try:
        yield n
    finally:
        for p in hogs:
            p.kill()
        for p in hogs:
            p.join()
