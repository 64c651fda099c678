"""Generates the Python module of the firmware's codes from the C header that
defines them (firmware/core/include/exemplar_fw/fw_codes.h), so that every
state, fault bit, refusal, plan reason, command id, mode and upload status is
written once, in C, and Python never holds a hand copy.

    python tools/codegen/gen_fw_codes.py HEADER OUT.py      (the build: lcmtypes/CMakeLists.txt)
    python tools/codegen/gen_fw_codes.py HEADER --check OUT.py   (exit 1 if OUT.py is not what HEADER gives)

The header's two forms are parsed generically (new codes need no change here):
  typedef enum { FW_STATE_IDLE = 0, ... } fw_state_t;      -> class State(enum.IntEnum): IDLE = 0 ...
  #define FW_FAULT_JOINT_STALE (1u << 0) /* comment */     -> class Fault(enum.IntFlag): JOINT_STALE = 1 ...
An enum's class is named after its typedef (fw_plan_reason_t -> PlanReason) and
its members lose their common prefix; the #defines are grouped by their second
word (FW_FAULT_* -> Fault, FW_REFUSE_* -> Refuse, FW_CMD_* -> Cmd, ...), a group
whose values are all single bits written with << being an IntFlag (a group with
a non-integer value: a plain class of constants). Every name
is also a plain module constant (FW_STATE_DONE = 4), and COMMENTS maps each C
name to its comment. Values may use integer and float literals (u/U/l/L/f
suffixes), earlier codes' names, casts, parentheses, unary minus, + - * << >> | &;
anything else is an error naming the line.
"""
from __future__ import annotations

import argparse
import ast
import operator
import pathlib
import re
import sys

PREFIX = "FW_"
_COMMENT = re.compile(r"/\*(.*?)\*/", re.S)
_ENUM = re.compile(r"typedef\s+enum\s*\{(?P<body>.*?)\}\s*(?P<name>\w+)\s*;", re.S)
_DEFINE = re.compile(r"^[ \t]*#[ \t]*define[ \t]+(?P<name>FW_\w+)[ \t]+(?P<value>[^/\n]+?)[ \t]*(?:/\*(?P<comment>.*?)\*/)?[ \t]*$",
                     re.M)
_OPS = {ast.Mult: operator.mul, ast.LShift: operator.lshift, ast.RShift: operator.rshift, ast.BitOr: operator.or_, ast.BitAnd: operator.and_,
        ast.Add: operator.add, ast.Sub: operator.sub}


class HeaderError(ValueError):
    pass


def c_int(text: str, where: str, known: dict | None = None):
    """The value of a C constant expression of the restricted form above (names: earlier codes)."""
    py = re.sub(r"\b(0[xX][0-9a-fA-F]+|\d+\.\d*(?:[eE][-+]?\d+)?|\.\d+|\d+)[uUlLfF]*\b", r"\1", text.strip())
    py = re.sub(r"\((?:u?int\d+_t|unsigned|int|float|double)\)", "", py)  # C casts
    try:
        tree = ast.parse(py, mode="eval")
    except SyntaxError as e:
        raise HeaderError(f"{where}: cannot read the value {text.strip()!r}") from e

    def ev(n):
        if isinstance(n, ast.Expression):
            return ev(n.body)
        if isinstance(n, ast.Constant) and isinstance(n.value, (int, float)):
            return n.value
        if isinstance(n, ast.Name) and known is not None and n.id in known:
            return known[n.id]
        if isinstance(n, ast.UnaryOp) and isinstance(n.op, ast.USub):
            return -ev(n.operand)
        if isinstance(n, ast.BinOp) and type(n.op) in _OPS:
            return _OPS[type(n.op)](ev(n.left), ev(n.right))
        raise HeaderError(f"{where}: unsupported value {text.strip()!r}")

    return ev(tree)


def camel(words) -> str:
    return "".join(w.capitalize() for w in words)


def common_prefix(names) -> str:
    parts = [n.split("_") for n in names]
    k = 0
    while all(len(p) > k + 1 for p in parts) and len({p[k] for p in parts}) == 1:
        k += 1
    return "_".join(parts[0][:k]) + "_" if k else ""


def parse(text: str, path: str = "header"):
    """[(class name, kind 'enum'|'flag', [(member, C name, value, comment)])] in the header's order."""
    groups: dict[str, dict] = {}
    known: dict[str, int | float] = {}
    order: list[tuple[int, str]] = []
    for m in _ENUM.finditer(text):
        typedef = m["name"]
        line = text.count("\n", 0, m.start()) + 1
        entries = []
        body = m["body"]
        # NAME [= value] entries separated by commas; a comment belongs to the entry before it
        for item in re.finditer(r"/\*(?P<comment>.*?)\*/|(?P<name>[A-Za-z_]\w*)\s*(?:=\s*(?P<value>[^,/]+))?|,", body, re.S):
            if item["name"]:
                entries.append([item["name"], item["value"], ""])
            elif item["comment"] is not None and entries:
                entries[-1][2] = (entries[-1][2] + " " + item["comment"]).strip()
        if not entries:
            raise HeaderError(f"{path}:{line}: enum {typedef} has no members")
        prefix = common_prefix([e[0] for e in entries])
        words = typedef.removesuffix("_t").split("_")
        if words and words[0].upper() + "_" == PREFIX:
            words = words[1:]
        cls = camel(words)
        members, nxt = [], 0
        for name, value, comment in entries:
            v = c_int(value, f"{path}:{line}: {name}", known) if value is not None else nxt
            known[name] = v
            members.append((name[len(prefix):], name, v, " ".join(comment.split())))
            nxt = v + 1
        groups[cls] = {"kind": "enum", "members": members, "source": f"typedef enum ... {typedef}"}
        order.append((m.start(), cls))
    for m in _DEFINE.finditer(text):
        name = m["name"]
        line = text.count("\n", 0, m.start()) + 1
        words = name.split("_")
        if len(words) < 3:
            raise HeaderError(f"{path}:{line}: #define {name}: want FW_GROUP_NAME")
        if name.endswith("_H"):
            continue
        cls = camel([words[1]])
        value = c_int(m["value"], f"{path}:{line}: {name}", known)
        known[name] = value
        g = groups.get(cls)
        if g is None:
            g = groups[cls] = {"kind": "define", "members": [], "source": f"#define FW_{words[1]}_*", "shifts": True}
            order.append((m.start(), cls))
        elif g["kind"] == "enum":
            raise HeaderError(f"{path}:{line}: #define {name} names the group of enum {cls}")
        g["shifts"] = g["shifts"] and "<<" in m["value"]
        g["members"].append(("_".join(words[2:]), name, value, " ".join((m["comment"] or "").split())))
    out = []
    for _, cls in sorted(order):
        g = groups[cls]
        vals = [v for _, _, v, _ in g["members"]]
        ints = all(isinstance(v, int) for v in vals)
        flag = ints and g["kind"] == "define" and g["shifts"] and all(v > 0 and v & (v - 1) == 0 for v in vals)
        seen = {}
        for member, cname, _, _ in g["members"]:
            if member in seen:
                raise HeaderError(f"{path}: {cname} and {seen[member]} give the same name {cls}.{member}")
            seen[member] = cname
        out.append((cls, "flag" if flag else "enum" if ints else "plain", g["members"], g["source"]))
    if not out:
        raise HeaderError(f"{path}: no FW_* enums or #defines found")
    return out


def generate(header: pathlib.Path) -> str:
    groups = parse(header.read_text(), str(header))
    try:
        rel = header.resolve().relative_to(pathlib.Path(__file__).resolve().parents[2])
    except ValueError:
        rel = header
    lines = [f'"""The firmware\'s codes, generated from {rel} by',
             "tools/codegen/gen_fw_codes.py at build time: do not edit (change the header).",
             "",
             "Each group is an IntEnum (IntFlag for bit sets); every C name is also a constant",
             'here, and COMMENTS[C name] is its comment in the header."""',
             "import enum", "", "__all__ = [" + ", ".join(repr(c) for c, *_ in groups) + ', "COMMENTS"]', ""]
    comments = {}
    for cls, kind, members, source in groups:
        base = {"flag": "(enum.IntFlag)", "enum": "(enum.IntEnum)", "plain": ""}[kind]
        lines += ["", f"class {cls}{base}:", f'    """{source}"""', ""]
        for member, cname, value, comment in members:
            ident = member if member.isidentifier() and not member[0].isdigit() else f"_{member}"
            lines.append(f"    {ident} = {value}" + (f"  # {comment}" if comment else ""))
            comments[cname] = comment
    lines += ["", ""]
    for cls, kind, members, source in groups:
        for member, cname, value, comment in members:
            lines.append(f"{cname} = {value}")
    lines += ["", "COMMENTS = {"] + [f"    {k!r}: {v!r}," for k, v in comments.items()] + ["}", ""]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="gen_fw_codes.py", description=__doc__.split("\n\n")[0])
    ap.add_argument("header", help="firmware/core/include/exemplar_fw/fw_codes.h")
    ap.add_argument("out", help="the Python module to write")
    ap.add_argument("--check", action="store_true", help="exit 1 if OUT differs from what HEADER gives, write nothing")
    a = ap.parse_args(argv)
    try:
        text = generate(pathlib.Path(a.header))
    except (OSError, HeaderError) as e:
        print(f"gen_fw_codes: {e}", file=sys.stderr)
        return 2
    out = pathlib.Path(a.out)
    if a.check:
        same = out.exists() and out.read_text() == text
        if not same:
            print(f"gen_fw_codes: {out} is not what {a.header} gives: rebuild", file=sys.stderr)
        return 0 if same else 1
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(".tmp")
    tmp.write_text(text)
    tmp.replace(out)  # atomic: a concurrent import never sees half a module
    return 0


if __name__ == "__main__":
    sys.exit(main())
