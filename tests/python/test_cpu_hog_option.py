"""pytest --cpu-hog (conftest.py): the hog starts with the session, one busy process per core,
and the session's end hook stops it. A second pytest_sessionfinish in conftest.py (the
sanitizer reports' check) once replaced the one that stopped it, and the hog was killed at
interpreter exit with a traceback instead."""
import os
import pathlib
import time
import types

import conftest


def children() -> set[int]:
    me, kids = os.getpid(), set()
    for d in pathlib.Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                ppid = int((d / "stat").read_text().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                continue
            if ppid == me:
                kids.add(int(d.name))
    return kids


def test_the_session_hooks_start_and_stop_the_hog():
    assert conftest._HOG is None  # this session runs without --cpu-hog
    before = children()
    session = types.SimpleNamespace(config=types.SimpleNamespace(getoption=lambda name: name == "--cpu-hog"),
                                    exitstatus=0)
    conftest.pytest_sessionstart(session)
    try:
        hogs = children() - before
        assert len(hogs) == (os.cpu_count() or 1), hogs
    finally:
        conftest.pytest_sessionfinish(session, 0)
    deadline = time.monotonic() + 10
    while children() - before and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not (children() - before) and conftest._HOG is None
