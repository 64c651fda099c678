"""Shared fixtures for the Python tests of exemplar-plan: repo root, CLI path, runner."""
import pathlib
import subprocess
import sys

import pytest

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent.parent
CLI = ROOT / "build" / "bin" / "exemplar-plan"
sys.path.insert(0, str(HERE))  # so tests can `import spec_reference`


@pytest.fixture(scope="session")
def repo_root():
    return ROOT


@pytest.fixture(scope="session")
def cli():
    if not CLI.is_file():
        pytest.fail(f"{CLI} is missing: build it with `make` in {ROOT} first", pytrace=False)
    return CLI


@pytest.fixture(scope="session")
def run_plan(cli):
    """run_plan(*args) -> CompletedProcess of `exemplar-plan args...` (text, no check)."""

    def run(*args, timeout=120):
        return subprocess.run([str(cli), *map(str, args)], capture_output=True, text=True, timeout=timeout)

    return run


def box(w, h):
    return [[0, 0], [w, 0], [w, h], [0, h]]


@pytest.fixture
def shipped_problem():
    """The shipped example: push on the right face, press on the top; a 0.30 x 0.52 target box."""
    return {
        "example": {
            "object": {"vertices": box(0.32, 0.44)},
            "contacts": [{"name": "push", "edge": 1, "u": 0.8}, {"name": "press", "edge": 2, "u": 0.25}],
        },
        "target": {"vertices": box(0.30, 0.52)},
        "mu_hand": 0.5,
        "mu_ground": 6.0,
        "beta": 0.5,
        "ground": True,
    }
