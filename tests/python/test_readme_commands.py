"""Every command a README shows is run here, so the READMEs stay true.

A README's ```sh blocks hold commands to run as written, from the repository
root; a line ending in `\\` continues on the next. A command's trailing comment
may say what it should end with: `# exit 1` (the default is 0). Usage
synopses with placeholders belong in ```text blocks, which are not run.
`make demo` runs into the scratch folder; `make test`, `test-all` and `bench`
are left out (the tiers are what runs this file; bench has `make bench`);
a closed loop over CAN is shown in a ```text block, naming the vm-tier test
that runs it.

A README's commands run in the order shown, in one scratch folder that links
the repository's folders (data, build, .venv, sim, tests, ...), so what they
write (plan.bin, run.lcm, out/...) lands there, not in the checkout, and a
later command may read what an earlier one wrote.
"""
from __future__ import annotations

import pathlib
import re
import subprocess

import pytest

pytestmark = pytest.mark.slow  # ~2.5 min: make test-all

ROOT = pathlib.Path(__file__).resolve().parents[2]
LINKED = ("data", "build", ".venv", "sim", "tests", "docs", "can", "python", "tools", "firmware")


def readme_commands():
    """(README path relative to ROOT, line number, command, expected exit code) for every ```sh line."""
    out = []
    for readme in sorted(ROOT.glob("**/README.md")):
        rel = readme.relative_to(ROOT)
        if rel.parts[0] in (".venv", "build", "out") or "node_modules" in rel.parts:
            continue
        in_sh, pending, start = False, "", 0
        for n, line in enumerate(readme.read_text().splitlines(), 1):
            if line.startswith("```"):
                in_sh = line.strip() == "```sh"
                continue
            if not in_sh or not line.strip():
                continue
            if not pending:
                start = n
            if line.rstrip().endswith("\\"):
                pending += line.rstrip()[:-1] + " "
                continue
            cmd, pending = pending + line, ""
            code, _, comment = cmd.partition(" #")
            m = re.search(r"\bexit (\d+)\b", comment)
            out.append((str(rel), start, code.strip(), int(m[1]) if m else 0))
    return out


COMMANDS = readme_commands()
READMES = sorted({c[0] for c in COMMANDS})


def test_readmes_show_commands():
    assert len(COMMANDS) >= 10, COMMANDS  # the top-level README alone shows more


def test_can_commands_are_left_to_the_vm_tier():
    """A closed loop over CAN boots a VM for minutes: a README shows it in a ```text block and
    says which vm-tier test runs it (test_closed_loop_can.py), rather than in a ```sh block."""
    assert not [c for c in COMMANDS if "--transport can" in c[2]]


def run_in_order(tmp_path, readme):
    """A README's commands in the order it shows them, in one scratch folder (a later
    command may read what an earlier one wrote, as a reader following along would)."""
    cmds = [c for c in COMMANDS if c[0] == readme]
    for name in LINKED:
        if (ROOT / name).exists() and not (tmp_path / name).exists():
            (tmp_path / name).symlink_to(ROOT / name)
    for _, line, cmd, want in cmds:
        if cmd.startswith("make ") and not cmd.startswith("make demo"):
            continue  # the tiers are what runs this test; bench is `make bench`
        if cmd.startswith("make demo"):
            cmd = f"make -C {ROOT} demo OUT={tmp_path}/demo"
        r = subprocess.run(["bash", "-c", cmd], cwd=tmp_path, capture_output=True, text=True, timeout=900)
        assert r.returncode == want, (f"{readme}:{line}: `{cmd}` exited {r.returncode}, the README says {want}\n"
                                      f"stdout:\n{r.stdout[-3000:]}\nstderr:\n{r.stderr[-3000:]}")


@pytest.mark.parametrize("readme", READMES)
def test_readme_commands_run(tmp_path, readme):
    run_in_order(tmp_path, readme)
