"""The plan-table conformance corpus (tests/data/plan-conformance/, docs/plan-format.md
"Conformance corpus") through all three readers: the C++ one (`exemplar-plan inspect
--robot`), the firmware core (`exemplar-fw-plan-check`: an upload of the file and a
whole-file parse, which must agree) and the Python one (read_plan). Each must give
exactly the manifest's reason for every file; and the committed corpus is exactly what
its generator writes. Wall time ~3 s (104 inspect processes, two at a time)."""
import json
import pathlib
import re
import subprocess
from concurrent.futures import ThreadPoolExecutor

import pytest

from exemplar.formats import plan_conformance as pc
from exemplar.formats.plan_table import PlanFormatError, read_plan, robot_identity
from exemplar.formats.urdf import Robot
from exemplar.paths import BIN

ROOT = pathlib.Path(__file__).resolve().parents[2]
CORPUS = ROOT / "tests" / "data" / "plan-conformance"
URDF = ROOT / "data" / "robot" / "humanoid.urdf"
FW_CHECK = BIN / "exemplar-fw-plan-check"
ROWS = range(1, 17)  # the rows of docs/plan-format.md's validation table


@pytest.fixture(scope="module")
def manifest():
    return json.loads((CORPUS / "manifest.json").read_text())


def python_reason(path, identity, joints):
    try:
        read_plan(path, expected_identity=identity, expected_joints=joints)
    except PlanFormatError as e:
        return e.reason.name.lower()
    return "ok"


def cpp_reason(cli, path):
    r = subprocess.run([str(cli), "inspect", "--robot", str(URDF), str(path)], capture_output=True, text=True,
                       timeout=30)
    result = [line for line in r.stdout.splitlines() if line.startswith("result: ")]
    if not result or r.returncode not in (0, 2):
        return f"error (exit {r.returncode}: {r.stderr.strip()[:60]})"
    reason = "ok" if result[0] == "result: valid" else result[0].split()[-1]
    if (reason == "ok") != (r.returncode == 0):
        return f"{reason} but exit {r.returncode}"
    return reason


def firmware_reasons(paths):
    if not FW_CHECK.is_file():
        pytest.fail(f"{FW_CHECK} is missing: build it with `make` in {ROOT} first", pytrace=False)
    r = subprocess.run([str(FW_CHECK), "--robot", str(URDF), "--joints", str(len(Robot(URDF).actuated)),
                        *map(str, paths)], capture_output=True, text=True, timeout=60)
    # exit 1: the core's upload and its whole-file parse disagree on some file (said on stderr)
    assert r.returncode in (0, 1, 2), f"exemplar-fw-plan-check exit {r.returncode}:\n{r.stderr}"
    got = {path: reason for reason, path in (line.split(" ", 1) for line in r.stdout.splitlines())}
    for m in re.finditer(r"^exemplar-fw-plan-check: (.*): the upload says (\w+), the whole-file parse (\w+)$",
                         r.stderr, re.M):
        got[m.group(1)] = f"upload {m.group(2)}, parse {m.group(3)}"
    return [got.get(str(p), "no answer") for p in paths]


def test_committed_corpus_is_what_the_generator_writes():
    files = pc.render((CORPUS / pc.BASE_NAME).read_bytes())
    assert pc.differences(files, CORPUS) == [], \
        "regenerate with `python -m exemplar.formats.plan_conformance` and commit"


def test_corpus_covers_every_validation_row_and_reason(manifest):
    files = manifest["files"]
    assert pc.BASE_NAME in files and files[pc.BASE_NAME]["reason"] == "ok"
    rows = {e["row"] for e in files.values()}
    assert set(ROWS) <= rows, f"rows without a file: {sorted(set(ROWS) - rows)}"
    reasons = {e["reason"] for e in files.values()}
    assert reasons == {"ok", "bad_magic", "unsupported_version", "size_mismatch", "crc_mismatch", "robot_mismatch",
                       "bad_joint_count", "bad_channel_layout", "non_finite", "value_outside_limits", "bad_field"}
    # each file is small, and every table is the base's size unless it is a size defect
    base_size = (CORPUS / pc.BASE_NAME).stat().st_size
    for name, e in files.items():
        size = (CORPUS / name).stat().st_size
        assert size <= 4096
        if e["reason"] != "size_mismatch" and e["row"] not in (2, 3):
            assert size == base_size, name


def test_every_reader_gives_every_file_its_reason(manifest, cli):
    names = sorted(manifest["files"])
    paths = [CORPUS / n for n in names]
    want = [manifest["files"][n]["reason"] for n in names]
    with ThreadPoolExecutor(max_workers=2) as pool:
        cpp = list(pool.map(lambda p: cpp_reason(cli, p), paths))
    fw = firmware_reasons(paths)
    identity, joints = robot_identity(URDF), len(Robot(URDF).actuated)
    py = [python_reason(p, identity, joints) for p in paths]
    wrong = [(n, w, c, f, p) for n, w, c, f, p in zip(names, want, cpp, fw, py) if not w == c == f == p]
    table = "\n".join(f"{n:42} {w:21} {c:21} {f:21} {p:21}" for n, w, c, f, p in wrong)
    assert not wrong, (f"{len(wrong)} of {len(names)} files not given their reason by every reader:\n"
                       f"{'file':42} {'expected':21} {'C++ inspect':21} {'firmware':21} {'Python':21}\n{table}")
