"""The Python package itself (python/exemplar): no import cycle between its
modules, and the firmware's codes in Python are the header's
(exemplar.formats.fw_codes, generated at build time from
firmware/core/include/exemplar_fw/fw_codes.h by tools/codegen/gen_fw_codes.py),
as are the LCM messages' constants that name the same codes."""
from __future__ import annotations

import ast
import pathlib
import re
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
PKG = ROOT / "python" / "exemplar"
HEADER = ROOT / "firmware" / "core" / "include" / "exemplar_fw" / "fw_codes.h"
GEN = ROOT / "tools" / "codegen" / "gen_fw_codes.py"


def module_name(path: pathlib.Path) -> str:
    parts = path.relative_to(PKG.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def import_graph() -> dict[str, set[str]]:
    """module -> the package's modules it imports (anywhere in it, lazily too)."""
    modules = {module_name(p): p for p in PKG.rglob("*.py")}
    graph = {m: set() for m in modules}
    for m, path in modules.items():
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            targets = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                targets = [f"{node.module}.{a.name}" if f"{node.module}.{a.name}" in modules else node.module
                           for a in node.names]
            for t in targets:
                while t and t not in modules:  # a name inside a module: the module
                    t = t.rpartition(".")[0]
                if t and t != m:
                    graph[m].add(t)
    return graph


def find_cycle(graph):
    colour, stack = {}, []

    def visit(m):
        colour[m] = "grey"
        stack.append(m)
        for n in sorted(graph[m]):
            if colour.get(n) == "grey":
                return stack[stack.index(n):] + [n]
            if n not in colour:
                c = visit(n)
                if c:
                    return c
        stack.pop()
        colour[m] = "black"
        return None

    for m in sorted(graph):
        if m not in colour:
            c = visit(m)
            if c:
                return c
    return None


def test_the_package_has_no_import_cycle():
    graph = import_graph()
    assert "exemplar.run.sequence" in graph and "exemplar.run.lcm_link" in graph["exemplar.run.cli"]
    cycle = find_cycle(graph)
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_the_cycle_finder_finds_one():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set()}) is None


def test_every_module_imports():
    """Each module on its own, in a fresh interpreter (what `python -m` does)."""
    skip = {"exemplar.run.__main__"}
    names = sorted(m for m in import_graph() if m not in skip and not m.startswith("exemplar.canbus"))
    code = "import importlib, sys\nfor m in sys.argv[1:]:\n    importlib.import_module(m)\n"
    r = subprocess.run([sys.executable, "-c", code, *names], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr


def header_codes() -> dict[str, int]:
    """Every FW_* name of the header with its value, read here independently of the generator."""
    text = re.sub(r"/\*.*?\*/", "", HEADER.read_text(), flags=re.S)
    codes = {}
    for body in re.findall(r"typedef\s+enum\s*\{(.*?)\}", text, re.S):
        nxt = 0
        for item in body.split(","):
            if not item.strip():
                continue
            name, _, value = item.partition("=")
            nxt = int(value) if value.strip() else nxt
            codes[name.strip()] = nxt
            nxt += 1
    for name, value in re.findall(r"^\s*#define\s+(FW_\w+)\s+(.+?)\s*$", text, re.M):
        if name.endswith("_H"):
            continue
        expr = re.sub(r"(\d+)[uU]\b", r"\1", value)
        codes[name] = eval(expr, {"__builtins__": {}})  # integers, <<, |, - and parentheses only
    return codes


def test_the_generated_module_is_the_headers():
    from exemplar.formats import fw_codes

    codes = header_codes()
    assert len(codes) >= 45 and codes["FW_STATE_DONE"] == 4 and codes["FW_FAULT_ABORTED"] == 1 << 6
    for name, value in codes.items():
        assert getattr(fw_codes, name) == value, name
    generated = {k: v for k, v in vars(fw_codes).items() if k.startswith("FW_")}
    assert generated == codes
    # and the module is what the header gives now (the build regenerated it)
    r = subprocess.run([sys.executable, str(GEN), str(HEADER), "--check", fw_codes.__file__],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


def test_the_groups_are_named_as_in_the_header():
    from exemplar.formats.fw_codes import Cmd, Fault, Mode, PlanReason, Refuse, State, Upload

    codes = header_codes()
    for cls, prefix in ((State, "FW_STATE_"), (Fault, "FW_FAULT_"), (PlanReason, "FW_PLAN_"), (Refuse, "FW_REFUSE_"),
                        (Cmd, "FW_CMD_"), (Mode, "FW_MODE_"), (Upload, "FW_UPLOAD_")):
        assert {prefix + m.name: m.value for m in cls} == {k: v for k, v in codes.items() if k.startswith(prefix)}
    assert Fault.JOINT_STALE | Fault.BOX_STALE == 3 and State.DONE == 4 and State(5).name == "FAULT"


def test_the_generator_reads_new_codes_generically(tmp_path):
    h = tmp_path / "codes.h"
    h.write_text(HEADER.read_text().replace("#endif", "#define FW_FAULT_NEW_TEST_BIT (1u << 15) /* a bit no header has yet */\n"
                                                      "typedef enum { FW_SIDE_LEFT = 0, FW_SIDE_RIGHT } fw_side_t;\n#endif"))
    out = tmp_path / "codes.py"
    r = subprocess.run([sys.executable, str(GEN), str(h), str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    ns: dict = {}
    exec(out.read_text(), ns)
    assert ns["Fault"].NEW_TEST_BIT == 1 << 15 and ns["FW_FAULT_NEW_TEST_BIT"] == 1 << 15 and ns["Side"].RIGHT == 1
    assert ns["COMMENTS"]["FW_FAULT_NEW_TEST_BIT"] == "a bit no header has yet"
    bad = tmp_path / "bad.h"
    bad.write_text("#define FW_X_Y sizeof(int)\n")
    r = subprocess.run([sys.executable, str(GEN), str(bad), str(tmp_path / "bad.py")], capture_output=True, text=True)
    assert r.returncode == 2 and "FW_X_Y" in r.stderr


def test_the_lcm_constants_are_the_firmwares_codes():
    from exemplar_lcm.exemplar import fw_command_t, fw_status_t, joint_command_t, plan_ack_t

    from exemplar.formats.fw_codes import Cmd, Mode, State, Upload

    for cls, prefix, group in ((fw_status_t, "STATE_", State), (fw_command_t, "CMD_", Cmd),
                               (joint_command_t, "MODE_", Mode), (plan_ack_t, "STATUS_", Upload)):
        consts = {k[len(prefix):]: v for k, v in vars(cls).items() if k.startswith(prefix)}
        assert consts, cls
        for name, value in consts.items():
            assert group[name] == value, f"{cls.__name__}.{prefix}{name}"
