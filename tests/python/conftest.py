"""Shared fixtures of the Python tests: repo root, the CLIs, a plan of the shipped
demonstration, and the isolation of processes talking LCM (`ns`: a private network
namespace, or an LCM URL of the test's own: pytest --isolation {auto,netns,url},
default auto = netns where available; exemplar.procs.isolation), and the CPU hog
(pytest --cpu-hog or EXEMPLAR_CPU_HOG=1: one busy process per core for the whole
session, so a tier is seen passing on a loaded machine; `make test-can-hog`)."""
import os
import pathlib
import subprocess
import sys

import pytest

from exemplar.paths import BIN

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent.parent
CLI = BIN / "exemplar-plan"
FW = pathlib.Path(os.environ.get("EXEMPLAR_FW", BIN / "exemplar-fw"))
sys.path.insert(0, str(HERE))  # so tests can `import spec_reference`
# make test-sanitize (docs/hardening.md, "Sanitizers"): the sanitized executables write
# every ASan or LSan report, and UB as a trap that ASan reports, into this folder
# (ASAN_OPTIONS log_path), not onto a stderr that a test may discard; a report that appears
# while a test runs fails that test, and one still there at the end fails the session.
SANITIZER_LOG_DIR = os.environ.get("EXEMPLAR_SANITIZER_LOG_DIR")


def pytest_addoption(parser):
    parser.addoption("--isolation", choices=("auto", "netns", "url"), default=os.environ.get("EXEMPLAR_ISOLATION", "auto"),
                     help="how process tests keep their LCM traffic apart: netns (root), url (any user), "
                          "auto (netns where available); also EXEMPLAR_ISOLATION")
    parser.addoption("--cpu-hog", action="store_true", default=os.environ.get("EXEMPLAR_CPU_HOG", "") not in ("", "0"),
                     help="start one busy process per core (os.cpu_count()) for the whole session, at normal "
                          "priority, and stop them at its end: the tests must pass beside that load; "
                          "also EXEMPLAR_CPU_HOG=1")


_HOG = None  # the running cpu_hog context of a --cpu-hog session


def pytest_sessionstart(session):
    global _HOG
    if session.config.getoption("--cpu-hog"):
        from cpu_hog import cpu_hog
        _HOG = cpu_hog()
        _HOG.__enter__()


def pytest_report_header(config):
    if config.getoption("--cpu-hog"):
        return f"cpu hog: {os.cpu_count()} busy processes (one per core) for the whole session"


def sanitizer_reports():
    return sorted(p for p in pathlib.Path(SANITIZER_LOG_DIR).iterdir() if p.is_file()) if SANITIZER_LOG_DIR else []


def _describe(reports):
    head = reports[0].read_text(errors="replace")[:6000]
    return f"{len(reports)} sanitizer report(s): {', '.join(map(str, reports))}\n--- {reports[0].name}:\n{head}"


@pytest.fixture(autouse=True)
def no_sanitizer_report():
    """Under make test-sanitize: no child of this test wrote a sanitizer report."""
    before = set(sanitizer_reports())
    yield
    new = [p for p in sanitizer_reports() if p not in before]
    if new:
        pytest.fail(_describe(new), pytrace=False)


def pytest_sessionfinish(session, exitstatus):
    # One hook for the session's end (a second definition of it here would replace the first):
    # the CPU hog stops, then the sanitizer reports left after the last test fail the session.
    global _HOG
    if _HOG is not None:
        _HOG.__exit__(None, None, None)
        _HOG = None
    reports = sanitizer_reports()
    if reports:  # also those written after the last test (children stopped at fixture teardown)
        print("\n" + _describe(reports), file=sys.stderr)
        session.exitstatus = pytest.ExitCode.TESTS_FAILED


@pytest.fixture(scope="session")
def isolation_mode(request):
    return request.config.getoption("--isolation")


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


@pytest.fixture(scope="session")
def fw():
    if not FW.is_file():
        pytest.fail(f"{FW} is missing: build it with `make` in {ROOT} first", pytrace=False)
    return FW


@pytest.fixture(scope="session")
def shipped_plan_file(run_plan, tmp_path_factory):
    """plan.bin of the shipped demonstration onto the 0.30 x 0.52 m box."""
    out = tmp_path_factory.mktemp("shipped-plan") / "plan.bin"
    r = run_plan("plan", ROOT / "data" / "demonstration.json", ROOT / "data" / "targets" / "box-30x52.json", "-o", out)
    assert r.returncode == 0, r.stderr
    return out


@pytest.fixture
def ns(fw, isolation_mode):
    """This test's isolation for LCM between processes (exemplar.procs.isolation): .url, .popen,
    .lcm(), .entered(); a private network namespace or an LCM URL and port of the test's own."""
    from exemplar.procs.isolation import IsolationError, isolate

    try:
        iso = isolate(isolation_mode)
    except IsolationError as e:
        pytest.fail(f"no isolation for processes on LCM here: {e}", pytrace=False)
    with iso:
        yield iso
