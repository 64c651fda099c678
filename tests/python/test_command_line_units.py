"""The unit rule of docs/command-line.md, on every command line of the project.

A flag whose value has a physical unit ends in that unit (-s, -hz, -m, -deg,
-rad, -n, -kg), every time is in seconds (no flag ends in -ms), and counts and
dimensionless values carry no suffix. This test reads the --help of every CLI
(exemplar-plan and each subcommand, exemplar-sim, exemplar-fw, exemplar-bench-fw,
exemplar-fw-plan-check, every Python module and tools/ script with an argparse
parser, and their subcommands), collects the flags that take a value, and fails when a flag's help
names a unit (as its metavar, as the first word of the help, first in
parentheses, after a comma, after "in", or after a default value) that the
flag's name does not end in. Compound units (N m/rad, rad^-2) are gains and
weights: no suffix. The synthetic cases below show that it does fail on the old
flags, and the old names are refused, not taken as abbreviations."""
from __future__ import annotations

import os
import pathlib
import re
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

import pytest

from exemplar.paths import BIN

ROOT = pathlib.Path(__file__).resolve().parents[2]
PY = sys.executable
ENV = {**os.environ, "COLUMNS": "200"}  # argparse wraps less; the parser joins the wrapped lines anyway

# unit word -> the suffix a flag with that unit must end in ("ms": none may)
UNITS = {
    "s": "s", "sec": "s", "secs": "s", "second": "s", "seconds": "s",
    "ms": "ms", "millisecond": "ms", "milliseconds": "ms", "us": "ms",
    "Hz": "hz",
    "m": "m", "mm": "mm", "cm": "cm", "metre": "m", "metres": "m", "meter": "m", "meters": "m",
    "deg": "deg", "degree": "deg", "degrees": "deg",
    "rad": "rad", "radian": "rad", "radians": "rad",
    "N": "n", "newton": "n", "newtons": "n",
    "kg": "kg",
}
# as a metavar (N and M are counts there: --joints N, --after-torque M)
METAVAR_UNITS = {"S": "s", "SEC": "s", "SECS": "s", "SECONDS": "s", "MS": "ms", "HZ": "hz", "DEG": "deg",
                 "DEGREES": "deg", "RAD": "rad", "KG": "kg", "NEWTONS": "n", "METRES": "m", "METERS": "m"}
U = "(?:" + "|".join(sorted(map(re.escape, UNITS), key=len, reverse=True)) + ")"
END = r"(?=$|[\s;:,.)(])"
CONTEXTS = [  # where a unit word in the help is the unit of the flag's value
    re.compile(rf"^({U}){END}"),                       # "s to wait ...", "degrees above ..."
    re.compile(rf"\(({U}){END}"),                      # "(Hz)", "(s of sim_truth_t.utime; ...)"
    re.compile(rf",\s*({U}){END}"),                    # "..., N", "simulated time, s (0: ...)"
    re.compile(rf"\bin ({U}){END}"),                   # "control rate in Hz"
    re.compile(rf"\bdefault:? [-+0-9.e]+ ?({U}){END}"),  # "(default 0.05 s)"
]
COMPOUND = re.compile(rf"\s*[/^*\u00b7]|\s+{U}(?=[\s/^)]|$)")  # N m/rad, rad^-2, N m s/rad


def parse_help(text: str) -> list[dict]:
    """Flags of a --help text (argparse, CLI11, exemplar-fw's own) as
    {"name", "names", "metavar", "help"}; flags that take no value or a choice are left out."""
    flags, cur = [], None
    for line in text.splitlines():
        if re.match(r"^\s{1,8}-", line):
            head, help_ = (re.split(r"\s{2,}", line.strip(), maxsplit=1) + [""])[:2]
            names = re.findall(r"(?<![\w-])(--[a-z0-9][a-z0-9-]*)", head)
            cur = None
            if not names:
                continue
            last = max(head.rfind(n) + len(n) for n in names)
            rest = head[last:]
            if rest.startswith("{"):  # CLI11 --no-plots{false}: a flag, no value
                continue
            metavar = rest.strip()
            if not metavar or re.search(r"\{[^}]*,[^}]*\}", metavar):
                continue  # no value, or one of a set of words
            cur = {"name": names[-1], "names": names, "metavar": metavar, "help": help_.strip()}
            flags.append(cur)
        elif cur is not None and re.match(r"^\s{4,}\S", line):
            cur["help"] = (cur["help"] + " " + line.strip()).strip()
        else:
            cur = None
    return flags


def parse_usage(text: str) -> list[dict]:
    """Flags of a one-line usage such as `usage: tool [--duration-s S] [--plan FILE]`."""
    return [{"name": n, "names": [n], "metavar": m, "help": ""}
            for n, m in re.findall(r"\[(--[a-z0-9][a-z0-9-]*) ([A-Z][A-Z0-9_]*)\]", text)]


def units_of(flag: dict) -> list[tuple[str, str]]:
    """(unit word, where) for every simple unit the flag's --help gives its value."""
    found = []
    first = flag["metavar"].split()[0].split(":")[0]
    if first.upper() in METAVAR_UNITS and first.isupper():
        found.append((first, "metavar"))
    text = flag["help"]
    for rx in CONTEXTS:
        for m in rx.finditer(text):
            if not COMPOUND.match(text, m.end(1)):
                found.append((m.group(1), "help"))
    return found


def problems(flag: dict) -> list[str]:
    name, out = flag["name"], []
    if re.search(r"-(ms|us)$", name):
        out.append(f"{name}: times on a command line are in seconds (-s), not {name.rsplit('-', 1)[1]}")
    for word, where in units_of(flag):
        suffix = METAVAR_UNITS[word.upper()] if where == "metavar" else UNITS[word]
        if suffix == "ms":
            out.append(f"{name}: its {where} says {word!r}: times on a command line are in seconds (-s)")
        elif not name.endswith("-" + suffix):
            out.append(f"{name}: its {where} says {word!r}, so its name must end in -{suffix} "
                       f"(help: {flag['metavar']} {flag['help']!r})")
    return out


# -- every CLI's --help ------------------------------------------------------------

def python_clis() -> list[list[str]]:
    """Every module of python/exemplar and every tools/ script with an argparse parser."""
    cmds = []
    for f in sorted((ROOT / "python" / "exemplar").rglob("*.py")):
        if "ArgumentParser(" in f.read_text():
            mod = ".".join(f.relative_to(ROOT / "python").with_suffix("").parts)
            cmds.append([PY, "-m", "exemplar.run" if mod == "exemplar.run.cli" else mod])
    for f in sorted((ROOT / "tools").rglob("*.py")):
        if "ArgumentParser(" in f.read_text():
            cmds.append([PY, str(f)])
    return cmds


def run_help(cmd: list[str]) -> str:
    r = subprocess.run([*cmd, "--help"], capture_output=True, text=True, timeout=60, env=ENV, cwd=ROOT)
    assert r.returncode == 0, f"{' '.join(cmd)} --help: exit {r.returncode}\n{r.stderr}"
    return r.stdout


@pytest.fixture(scope="module")
def helps() -> dict[str, list[dict]]:
    for b in ("exemplar-plan", "exemplar-sim", "exemplar-fw", "exemplar-bench-fw", "exemplar-fw-plan-check"):
        if not (BIN / b).is_file():
            pytest.fail(f"{BIN / b} is missing: build first (make)", pytrace=False)
    cmds = [[str(BIN / "exemplar-plan")], [str(BIN / "exemplar-sim")], [str(BIN / "exemplar-fw")],
            [str(BIN / "exemplar-fw-plan-check")]] + python_clis()
    with ThreadPoolExecutor(4) as pool:
        texts = dict(zip(map(tuple, cmds), pool.map(run_help, cmds)))
    # subcommands: exemplar-plan's (CLI11 "Subcommands:") and argparse's "{a,b,...}"
    subs = []
    for cmd, text in texts.items():
        m = re.search(r"^Subcommands:\n((?:  \S.*\n?)+)", text, re.M)
        names = [ln.split()[0] for ln in m.group(1).splitlines()] if m else []
        m = re.search(r"^positional arguments:\n\s+\{([\w,-]+)\}", text, re.M)
        names += m.group(1).split(",") if m else []
        subs += [[*cmd, n] for n in names]
    with ThreadPoolExecutor(4) as pool:
        texts.update(zip(map(tuple, subs), pool.map(run_help, subs)))
    def key(cmd):
        return " ".join("python" if c == PY else pathlib.Path(c).name if i == 0 else
                        str(pathlib.Path(c).relative_to(ROOT)) if c.startswith(str(ROOT)) else c
                        for i, c in enumerate(cmd))

    out = {key(cmd): parse_help(t) for cmd, t in texts.items()}
    r = subprocess.run([str(BIN / "exemplar-bench-fw"), "--help"], capture_output=True, text=True, timeout=10)
    out["exemplar-bench-fw"] = parse_usage(r.stdout)
    return out


def test_every_cli_was_read(helps):
    """The parser sees the flags (so the rule below is not checked on nothing)."""
    names = {k: {f["name"] for f in v} for k, v in helps.items()}
    seen = set().union(*names.values())
    assert {"--lockstep-timeout-s", "--approach-s", "--rate-hz", "--can-step-timeout-s"} <= names["exemplar-fw"]
    assert {"--robot", "--joints", "--buffer-bytes", "--expect"} <= names["exemplar-fw-plan-check"]
    assert {"--duration-s", "--command-timeout-s", "--can-bus-grace-s", "--stop-vision-at-s"} <= names["exemplar-sim"]
    assert {"--rate-hz", "--preload-n", "--carry-weight"} <= names["exemplar-plan plan"]
    assert {"--settle-s", "--timeout-s", "--lockstep-timeout-s", "--box-kp"} <= names["python -m exemplar.run"]
    assert {"--every-s", "--start-s", "--end-s", "--azimuth-deg", "--elevation-deg"} <= seen
    assert {"--duration-s"} <= names["exemplar-bench-fw"]
    assert "--box-kp" in names["python -m exemplar.run.fw_upload gains"]
    assert len(helps) >= 20, sorted(helps)
    assert sum(map(len, names.values())) >= 60


def test_every_flag_follows_the_unit_rule(helps):
    bad = [f"{cli}: {p}" for cli, flags in sorted(helps.items()) for f in flags for p in problems(f)]
    assert not bad, "flags against docs/command-line.md:\n" + "\n".join(bad)


# -- the check itself: it fails on the flags that were renamed ------------------------

OLD_FW = """\
  --can-step-timeout S can lockstep: a step whose FEEDBACK frames stay incomplete
                       this long runs without a joint state (default 0.05)
  --rate HZ            control rate in Hz (default 1000)
  --joints N           the robot's actuated joints (default 17)
  --approach S         ARMED: seconds to move to the plan's first pose (default 1)
  --joint-stale-cycles N  cycles in a row without a joint state that fault the
                       loop (default 3)
  --lockstep-timeout S lockstep: without a joint state for S seconds while
                       driving, step on the timer (faults follow) (default 0.5)
  --quiet              no progress lines on stderr
"""
OLD_SIM = """\
Options:
  --duration FLOAT:NONNEGATIVE=0
                              stop after this much simulated time, s (0: run until SIGINT/SIGTERM)
  --truth-every INT:POSITIVE=1
                              publish (and log) sim_truth_t every N steps
  --stop-vision-at FLOAT:NONNEGATIVE
                              fault injection: from this simulated time (s) on, publish no box_state_t
  --stepper TEXT:{full,quick}=full
                              ODE stepper: full (dWorldStep) or quick (dWorldQuickStep)
  --can-bus-grace-ms INT:POSITIVE=20
                              --transport can --lockstep: when some but not all five SERVO frames of a step came, wait this long
  --command-timeout-ms INT:POSITIVE=100
                              no joint command this long: limp, with a message
"""
OLD_PLAN = """\
  --no-plots{false}           With --report: the JSON documents only (the plots take ~3 s)
  --rate FLOAT:FLOAT in [50 - 1000]=100
                              Table sample rate (Hz)
  --preload FLOAT:FLOAT in [0 - 100]=10
                              Least normal force of every active hand, N
  --carry-weight FLOAT:FLOAT in [0 - 10000]=1
                              IK weight on an active hand turning with the box (rad^-2)
"""
OLD_PY = """\
options:
  -h, --help            show this help message and exit
  --realtime            firmware on its 1 kHz timer, simulator in real time
  --settle SETTLE       s to wait after the plan before judging (>= 1)
  --box-kp BOX_KP       box servo kp override, N m/rad (< 0: the plan's)
  --box-kd BOX_KD       box servo kd override, N m s/rad (< 0: the plan's)
  --transport {lcm,can}
                        the firmware's link to the drives
  --lockstep-timeout LOCKSTEP_TIMEOUT
                        s either side waits for the other in lockstep before stepping on its own (and faulting)
  --every EVERY         seconds between frames (the paper: 0.33 and 0.67)
  --end END             last frame at or before this log time (s; default: the log's last)
  --azimuth AZIMUTH     degrees from straight in front, toward the robot's left
  --seconds SECONDS
  --duration DURATION   motion time T in s (default 3)
"""


@pytest.mark.parametrize("text, bad, good", [
    (OLD_FW, {"--can-step-timeout", "--rate", "--approach", "--lockstep-timeout"}, {"--joints", "--joint-stale-cycles"}),
    (OLD_SIM, {"--duration", "--stop-vision-at", "--can-bus-grace-ms", "--command-timeout-ms"}, {"--truth-every"}),
    (OLD_PLAN, {"--rate", "--preload"}, {"--carry-weight"}),
    (OLD_PY, {"--settle", "--lockstep-timeout", "--every", "--end", "--azimuth", "--seconds", "--duration"},
     {"--box-kp", "--box-kd"}),
], ids=["exemplar-fw", "exemplar-sim", "exemplar-plan", "argparse"])
def test_the_check_fails_on_the_old_flags(text, bad, good):
    flags = {f["name"]: f for f in parse_help(text)}
    assert bad | good <= set(flags), sorted(flags)
    assert "--stepper" not in flags and "--transport" not in flags and "--no-plots" not in flags  # no unit to carry
    assert {n for n, f in flags.items() if problems(f)} == bad
    renamed = {n: dict(f, name=n + {"--rate": "-hz", "--preload": "-n", "--azimuth": "-deg"}.get(n, "-s"))
               for n, f in flags.items() if n in bad and not n.endswith("-ms")}
    assert not [p for f in renamed.values() for p in problems(f)]  # the new names pass


def test_ms_is_never_a_suffix():
    assert problems({"name": "--command-timeout-ms", "metavar": "FLOAT", "help": "no command this long"})
    assert problems({"name": "--timeout-s", "metavar": "FLOAT", "help": "how long (ms)"})
    assert not problems({"name": "--timeout-s", "metavar": "FLOAT", "help": "how long (s)"})


# -- the old names are gone: an error, not an alias or an abbreviation -------------------

@pytest.mark.parametrize("cmd, old", [
    (["exemplar-fw", "--transport", "lcm"], ["--lockstep-timeout", "1"]),
    (["exemplar-fw", "--transport", "lcm"], ["--rate", "1000"]),
    (["exemplar-sim"], ["--command-timeout-ms", "100"]),
    (["exemplar-sim"], ["--duration", "1"]),
    (["exemplar-plan", "plan", "d.json", "t.json", "-o", "x.bin"], ["--rate", "100"]),
    ([PY, "-m", "exemplar.run", "d.json", "t.json"], ["--settle", "1"]),
    ([PY, "-m", "exemplar.run", "d.json", "t.json"], ["--timeout", "1"]),
    ([PY, "-m", "exemplar.run", "d.json", "t.json"], ["--lockstep-timeout", "1"]),
    ([PY, "-m", "exemplar.run.trials", "d.json", "t.json", "--family", "offset"], ["--timeout", "1"]),
    ([PY, "-m", "exemplar.plots.filmstrip", "log.lcm", "out.png"], ["--every", "1"]),
    ([PY, "-m", "exemplar.canbus.fw_bench"], ["--seconds", "1"]),
    ([PY, str(ROOT / "tools" / "make_demonstration.py")], ["--duration", "3"]),
])
def test_old_names_are_refused(cmd, old, tmp_path):
    exe = [str(BIN / cmd[0]), *cmd[1:]] if cmd[0].startswith("exemplar-") else cmd
    r = subprocess.run([*exe, *old], capture_output=True, text=True, timeout=60, cwd=tmp_path, env=ENV)
    assert r.returncode == 2 or (r.returncode != 0 and cmd[0] == "exemplar-plan"), (r.returncode, r.stderr)
    assert old[0] in r.stderr, r.stderr
    assert not list(tmp_path.iterdir())
