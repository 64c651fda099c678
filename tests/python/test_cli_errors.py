"""exemplar-plan on bad input: exit status 2, one stderr line naming the field, no output file.

The CLI reports `exemplar-plan: error: <field>: <what>`.
"""
import copy
import json
import re

import pytest

import spec_reference as ref

ERROR_LINE = re.compile(r"^exemplar-plan: error: (?P<field>.+?): (?P<what>.+)$")


def box(w, h):
    return [[0, 0], [w, 0], [w, h], [0, h]]


def setter(path, value):
    """Mutation that sets (or, with value DELETE, removes) the item at a key path."""

    def mutate(d):
        *parents, last = path
        for key in parents:
            d = d[key]
        if value is DELETE:
            del d[last]
        else:
            d[last] = value

    return mutate


DELETE = object()
CCW_BOX = box(0.30, 0.52)

# (id, mutation of the shipped problem, expected field)
CASES = [
    ("missing-target-vertices", setter(["target", "vertices"], DELETE), "target.vertices"),
    ("mistyped-target-vertices", setter(["target", "vertices"], "box"), "target.vertices"),
    ("mistyped-target-vertex", setter(["target", "vertices"], [[0, 0], [0.3, "0"], [0.3, 0.5], [0, 0.5]]),
     "target.vertices"),
    ("missing-example-vertices", setter(["example", "object", "vertices"], DELETE), "example.object.vertices"),
    ("missing-example-contacts", setter(["example", "contacts"], DELETE), "example.contacts"),
    ("missing-contact-u", setter(["example", "contacts", 0, "u"], DELETE), "example.contacts[0].u"),
    ("mistyped-contact-u", setter(["example", "contacts", 0, "u"], "0.8"), "example.contacts[0].u"),
    ("contact-u-above-1", setter(["example", "contacts", 1, "u"], 1.5), "example.contacts[1].u"),
    ("mistyped-contact-edge", setter(["example", "contacts", 0, "edge"], 1.5), "example.contacts[0].edge"),
    ("mistyped-mu-hand", setter(["mu_hand"], "0.5"), "mu_hand"),
    ("mistyped-mu-ground", setter(["mu_ground"], [6]), "mu_ground"),
    ("mistyped-beta", setter(["beta"], "half"), "beta"),
    ("mistyped-ground", setter(["ground"], "yes"), "ground"),
    ("clockwise-target", setter(["target", "vertices"], CCW_BOX[::-1]), "target.vertices"),
    ("clockwise-example", setter(["example", "object", "vertices"], box(0.32, 0.44)[::-1]),
     "example.object.vertices"),
    ("nonconvex-target", setter(["target", "vertices"], [[0, 0], [0.3, 0], [0.3, 0.5], [0.15, 0.2], [0, 0.5]]),
     "target.vertices"),
    ("zero-area-target", setter(["target", "vertices"], [[0, 0], [0.3, 0], [0.6, 0]]), "target.vertices"),
    ("two-vertex-target", setter(["target", "vertices"], [[0, 0], [0.3, 0]]), "target.vertices"),
    ("no-bottom-face-target", setter(["target", "vertices"], [[0.2, 0], [0.4, 0.2], [0.2, 0.4], [0, 0.2]]),
     "target.vertices"),
    ("no-bottom-face-example", setter(["example", "object", "vertices"], [[0.2, 0], [0.4, 0.2], [0.2, 0.4], [0, 0.2]]),
     "example.object.vertices"),
    ("com-outside-target", setter(["target", "com"], [0.5, 0.2]), "target.com"),
    ("com-outside-example", setter(["example", "object", "com"], [0.16, -0.1]), "example.object.com"),
    ("contact-point-inside", setter(["example", "contacts", 1], {"name": "press", "point": [0.16, 0.2]}),
     "example.contacts[1].point"),
    ("contact-point-outside", setter(["example", "contacts", 0], {"name": "push", "point": [0.33, 0.352]}),
     "example.contacts[0].point"),
    ("contact-edge-too-big", setter(["example", "contacts", 0, "edge"], 4), "example.contacts[0].edge"),
    ("contact-edge-negative", setter(["example", "contacts", 1, "edge"], -1), "example.contacts[1].edge"),
    ("negative-mu-hand", setter(["mu_hand"], -0.1), "mu_hand"),
    ("negative-mu-ground", setter(["mu_ground"], -1.0), "mu_ground"),
    ("beta-zero", setter(["beta"], 0.0), "beta"),
    ("beta-negative", setter(["beta"], -0.5), "beta"),
    ("beta-above-one", setter(["beta"], 1.5), "beta"),
]


def single_frictionless_contact(d):
    d["mu_hand"] = 0.0
    d["example"]["contacts"] = [{"name": "push", "edge": 1, "u": 0.8}]


CASES.append(("example-cannot-resist", single_frictionless_contact, "example"))


def field_of(stderr):
    lines = stderr.splitlines()
    assert len(lines) == 1, f"expected exactly one line on stderr, got {len(lines)}: {stderr!r}"
    m = ERROR_LINE.match(lines[0])
    assert m, f"stderr is not `exemplar-plan: error: <field>: <what>`: {lines[0]!r}"
    return m["field"]


def names_field(got, want):
    return got == want or got.startswith(want + "[") or got.startswith(want + ".")


def check_error(r, out, want_field):
    assert r.returncode == 2, f"exit status {r.returncode}, stderr {r.stderr!r}"
    got = field_of(r.stderr)
    assert names_field(got, want_field), f"error names field {got!r}, expected {want_field!r}: {r.stderr!r}"
    assert "nan" not in r.stdout.lower()
    assert not out.exists(), "an output file was written on error"


def write(path, obj):
    path.write_text(json.dumps(obj) if not isinstance(obj, str) else obj)
    return path


@pytest.fixture
def points_file(tmp_path):
    return write(tmp_path / "points.json", [{"edge": 1, "u": 0.5}, {"edge": 2, "u": 0.3}])


@pytest.mark.parametrize("command", ["regions", "beta"])
@pytest.mark.parametrize("mutate,field", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_problem(run_plan, tmp_path, shipped_problem, points_file, command, mutate, field):
    d = copy.deepcopy(shipped_problem)
    mutate(d)
    problem = write(tmp_path / "problem.json", d)
    out = tmp_path / "out.json"
    extra = [points_file] if command == "beta" else []
    check_error(run_plan(command, problem, *extra, "-o", out), out, field)


def test_reference_agrees_example_cannot_resist(shipped_problem):
    """The `example` case really is one (per the independent reference), not just a CLI opinion."""
    d = copy.deepcopy(shipped_problem)
    single_frictionless_contact(d)
    with pytest.raises(ref.SpecError) as e:
        ref.load(d)
    assert e.value.field == "example"


MALFORMED = {"garbage": "{not json", "truncated": '{"example": {"object": ', "empty": "", "trailing-comma": '{"beta": 0.5,}'}


@pytest.mark.parametrize("command", ["regions", "beta"])
@pytest.mark.parametrize("text", MALFORMED.values(), ids=MALFORMED.keys())
def test_malformed_problem_json(run_plan, tmp_path, points_file, command, text):
    problem = write(tmp_path / "problem.json", text)
    out = tmp_path / "out.json"
    extra = [points_file] if command == "beta" else []
    r = run_plan(command, problem, *extra, "-o", out)
    assert r.returncode == 2, r.stderr
    got = field_of(r.stderr)
    assert got == "json" or "problem.json" in got, f"error names {got!r}, not the file or json"
    assert "nan" not in r.stdout.lower() and not out.exists()


def test_malformed_points_json(run_plan, tmp_path, shipped_problem):
    problem = write(tmp_path / "problem.json", shipped_problem)
    points = write(tmp_path / "points.json", "[{\"edge\": 1, \"u\": ")
    out = tmp_path / "out.json"
    r = run_plan("beta", problem, points, "-o", out)
    assert r.returncode == 2, r.stderr
    got = field_of(r.stderr)
    assert got == "json" or "points.json" in got, f"error names {got!r}, not the file or json"
    assert not out.exists()


@pytest.mark.parametrize("command", ["regions", "beta"])
def test_valid_problem_succeeds(run_plan, tmp_path, shipped_problem, points_file, command):
    """Positive control for the cases above: the unmutated problem works."""
    problem = write(tmp_path / "problem.json", shipped_problem)
    out = tmp_path / "out.json"
    extra = [points_file] if command == "beta" else []
    r = run_plan(command, problem, *extra, "-o", out)
    assert r.returncode == 0, r.stderr
    assert "nan" not in out.read_text().lower()


def test_point_within_1mm_is_projected(run_plan, tmp_path, shipped_problem):
    """A contact "point" 0.5 mm off the right face means the same contact as edge 1, u 0.8."""
    by_point = copy.deepcopy(shipped_problem)
    by_point["example"]["contacts"][0] = {"name": "push", "point": [0.3205, 0.352]}
    outs = []
    for k, d in enumerate((shipped_problem, by_point)):
        out = tmp_path / f"out{k}.json"
        r = run_plan("regions", write(tmp_path / f"p{k}.json", d), "-o", out)
        assert r.returncode == 0, r.stderr
        outs.append(json.loads(out.read_text()))
    assert close(outs[0], outs[1]), (outs[0], outs[1])


def close(a, b, tol=1e-9):
    """Equal JSON values, numbers to within tol."""
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(close(a[k], b[k], tol) for k in a)
    if isinstance(a, list):
        return isinstance(b, list) and len(a) == len(b) and all(close(x, y, tol) for x, y in zip(a, b))
    if isinstance(a, (int, float)) and not isinstance(a, bool) and isinstance(b, (int, float)):
        return abs(a - b) <= tol * max(1.0, abs(a))
    return a == b


@pytest.mark.parametrize("args", [["--help"], ["regions", "--help"], ["beta", "--help"]],
                         ids=["top", "regions", "beta"])
def test_help(run_plan, args):
    r = run_plan(*args)
    assert r.returncode == 0, r.stderr
    assert "usage" in r.stdout.lower(), r.stdout
    if args == ["--help"]:
        assert "regions" in r.stdout and "beta" in r.stdout
    else:
        assert args[0] in r.stdout
