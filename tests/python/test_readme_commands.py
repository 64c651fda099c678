"""Every command a README shows is run here, so the READMEs stay true.

A README's ```sh blocks hold commands to run as written, from the repository
root; a line ending in `\\` continues on the next. A command's trailing comment
may say what it should end with: `# exit 1` (the default is 0). Usage
synopses with placeholders belong in ```text blocks, which are not run. The
`make` targets themselves are left out here (the tiers run them), and so are
commands that need CAN interfaces, which run in the vm tier.

Each command runs in a scratch folder that links the repository's data, build,
.venv, sim and tests folders, so what it writes (plan.bin, run.lcm, out/...)
lands there, not in the checkout.
"""
from __future__ import annotations

import os
import pathlib
import re
import shlex
import subprocess

import pytest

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


def case_id(c):
    return f"{c[0]}:{c[1]}"


COMMANDS = readme_commands()


def test_readmes_show_commands():
    assert len(COMMANDS) >= 10, COMMANDS  # the top-level README alone shows more


@pytest.mark.parametrize("readme,line,cmd,want", [
    pytest.param(*c, marks=[pytest.mark.vm] if "--transport can" in c[2] else [], id=case_id(c))
    for c in COMMANDS if not c[2].startswith("make ")])
def test_readme_command_runs(tmp_path, readme, line, cmd, want):
    for name in LINKED:
        if (ROOT / name).exists():
            (tmp_path / name).symlink_to(ROOT / name)
    env = {**os.environ, "EXEMPLAR_ROOT": str(ROOT)}
    r = subprocess.run(["bash", "-c", cmd], cwd=tmp_path, capture_output=True, text=True, timeout=300, env=env)
    assert r.returncode == want, (f"{readme}:{line}: `{cmd}` exited {r.returncode}, the README says {want}\n"
                                  f"stdout:\n{r.stdout[-3000:]}\nstderr:\n{r.stderr[-3000:]}")
