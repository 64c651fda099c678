"""Build-time generator: docs/can-protocol.md from can/exemplar.dbc (the DBC is the source;
the page is generated and committed; tests/python/test_can_dbc.py fails while it is stale).

    python tools/codegen/gen_can_doc.py            rewrite docs/can-protocol.md
    python tools/codegen/gen_can_doc.py --check    exit 1 if it differs from what the DBC gives now
"""
import argparse
import difflib
import pathlib
import re
import sys

from exemplar.canbus import bus_load as can_load
from exemplar.canbus.layout import CONSTANTS, Layout, attr

ROOT = pathlib.Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "can-protocol.md"


def fmt(v):
    if isinstance(v, float):
        return f"{v:.12g}"
    return str(v)


def expand(text, lay, msg=None):
    """A DBC comment with the numbers of the attributes it names: 'DriveWatchdogMs' -> 'DriveWatchdogMs (5)',
    'GenMsgCycleTime ms' -> '10 ms' (the message's own)."""
    text = text or ""
    if msg is not None and attr(msg, "GenMsgCycleTime", 0):
        text = text.replace("GenMsgCycleTime ms", f"{attr(msg, 'GenMsgCycleTime')} ms")
    if msg is not None:
        text = text.replace("BudgetHz frames per s", f"{fmt(float(attr(msg, 'BudgetHz')))} frames per s (BudgetHz)")
    for a in CONSTANTS:
        text = re.sub(rf"\b{a}\b", f"{a} ({lay.constants[a]})", text)
    return text


def cell(text):
    return text.replace("|", "\\|")


def signal_rows(msg, lay, compress_bytes=True):
    rows = ["| signal | bits | type | scale | offset | range | unit | meaning |", "|---|---|---|---|---|---|---|---|"]
    sigs = list(msg.signals)
    data = [s for s in sigs if s.name.startswith("data_")] if compress_bytes else []
    for s in sigs:
        if s in data[1:]:
            continue
        name = s.name
        bits = f"{s.start}..{s.start + s.length - 1}" if s.length > 1 else f"{s.start}"
        meaning = cell(expand(s.comment, lay, msg))
        if data and s is data[0]:
            name = f"{data[0].name} .. {data[-1].name}"
            bits = f"{data[0].start}..{data[-1].start + data[-1].length - 1}"
            meaning = f"{len(data)} plan bytes, one per signal, in order"
        if s.choices:
            meaning += (" " if meaning else "") + "(" + ", ".join(f"{int(k)} {v}" for k, v in s.choices.items()) + ")"
        typ = f"{'i' if s.is_signed else 'u'}{s.length}"
        rng = f"{fmt(s.minimum)} .. {fmt(s.maximum)}" if s.minimum is not None else ""
        rows.append(f"| `{name}` | {bits} | {typ} | {fmt(s.scale)} | {fmt(s.offset)} | {rng} | {s.unit or ''} | {meaning} |")
    return rows


def generate(lay=None):
    lay = lay or Layout.default()
    db = lay.db
    cfg = can_load.bus_config(db)
    loads = can_load.bus_loads(db)
    L = ["# CAN protocol (generated)", "",
         "Generated from `can/exemplar.dbc` by `tools/codegen/gen_can_doc.py`; do not edit: change the DBC and run",
         "`.venv/bin/python tools/codegen/gen_can_doc.py` (tests/python/test_can_dbc.py fails while this page is stale).",
         "How the protocol works (cycle, watchdogs, plan upload, sockets): `can/README.md`.", "",
         f"CAN FD, 11-bit ids `node_id << {lay.id_shift} | cmd`, little-endian signals, "
         f"{cfg['arbitration_bitrate'] / 1e6:g} Mbit/s arbitration and {cfg['data_bitrate'] / 1e6:g} Mbit/s data phase "
         f"(bit-rate switch on every frame). Load limit {cfg['limit_percent']:g}% per bus at the 1 kHz cycle, "
         "counted with worst-case bit stuffing (`python/exemplar/canbus/bus_load.py`).", "",
         "## Protocol constants", "",
         "Database attributes of the DBC; the C names are in the generated `exemplar_can_layout.h`, "
         "Python reads them with `exemplar.canbus.layout.Layout`.", "",
         "| attribute | value | C | meaning |", "|---|---:|---|---|"]
    for a, (cname, what) in CONSTANTS.items():
        L.append(f"| `{a}` | {lay.constants[a]} | `EXEMPLAR_CAN_{cname}` | {cell(what)} |")
    for kind, v in lay.cmds.items():
        users = [m.name for m in db.messages if lay.message_kind(m) == kind]
        who = f"`{users[0]}`" if len(users) == 1 else f"{len(users)} frames (`{users[0]}`, ...)"
        L.append(f"| `{lay.cmd_attrs[kind]}` | 0x{v:02X} | `EXEMPLAR_CAN_CMD_{kind}` | cmd of {who} |")
    L += ["",
          f"Derived: cmd mask 0x{lay.cmd_mask:02X} (`EXEMPLAR_CAN_CMD_MASK`), node mask 0x{lay.node_mask:03X} "
          f"(`EXEMPLAR_CAN_NODE_MASK`, the kernel filter of one node's frames), a block of "
          f"{lay.upload_block_bytes} bytes (`EXEMPLAR_CAN_UPLOAD_BLOCK_BYTES`), the upload id and the command "
          f"sequence wrap at their signals' widths (0x{lay.upload_id_mask:X} `EXEMPLAR_CAN_UPLOAD_ID_MASK`, "
          f"0x{lay.command_sequence_mask:X} `EXEMPLAR_CAN_COMMAND_SEQUENCE_MASK`). Each message's `Cmd` attribute "
          "names its command; the SERVO frames have none (`SERVO_<bus i>` is cmd 1 + i of node FW_SERVO). "
          "Periods are the messages' `GenMsgCycleTime` (`EXEMPLAR_CAN_<MSG>_CYCLE_TIME_MS`).", "",
         "## Buses", "",
         "| bus | interface | joints (SERVO slot order) | other nodes | frames/s | worst-case load |",
         "|---|---|---|---|---:|---:|"]
    for i, b in enumerate(lay.buses):
        js = ", ".join(f"{j.name} ({j.node_id})" for j in lay.bus_joints(b))
        others = ", ".join(f"{n.name} ({lay.node_ids[n.name]})" for n in db.nodes
                           if int(attr(n, "JointIndex", -1)) < 0 and attr(n, "NodeBus") in (b, "*"))
        L.append(f"| {b} | can{i} / vcan{i} | {js} | {others} | {loads[b]['frames']:.0f} | {loads[b]['load'] * 100:.1f}% |")
    L += ["", "## Nodes", "", "| node | id | bus | role |", "|---|---:|---|---|"]
    for n in sorted(db.nodes, key=lambda n: lay.node_ids[n.name]):
        L.append(f"| {n.name} | {lay.node_ids[n.name]} | {attr(n, 'NodeBus')} | {n.comment or ''} |")
    L += ["", "## Frames", "",
          "Rate: cycle of a periodic frame; budget: the rate the load check counts (an event frame's enforced maximum).", "",
          "| id | node.cmd | message | bytes | from → to | bus | period | budget/s | worst-case frame |",
          "|---|---|---|---:|---|---|---|---:|---:|"]
    for m in sorted(db.messages, key=lambda m: m.frame_id):
        period = attr(m, "GenMsgCycleTime", 0)
        rx = ", ".join(sorted(m.receivers))
        if len(m.receivers) > 4:
            rx = f"{len(m.receivers)} nodes"
        L.append(f"| 0x{m.frame_id:03X} | {lay.node_of(m.frame_id)}.0x{lay.cmd_of(m.frame_id):02X} | `{m.name}` | {m.length} | "
                 f"{', '.join(m.senders)} → {rx} | {attr(m, 'Bus')} | {f'{period} ms' if period else 'event'} | "
                 f"{fmt(float(attr(m, 'BudgetHz')))} | {can_load.frame_time(m, cfg) * 1e6:.1f} µs |")
    L += ["", "## Signals", "",
          "Physical value = raw × scale + offset. Bits are Intel (little-endian) start bit .. end bit of the payload.", ""]
    shown = set()
    for m in sorted(db.messages, key=lambda m: m.frame_id):
        kind = None
        for j in lay.joints:
            if m.name.startswith(j.node + "_"):
                kind = m.name[len(j.node) + 1:]
        if kind is not None:
            if kind in shown:
                continue
            shown.add(kind)
            names = ", ".join(f"`{j.node}_{kind}`" for j in lay.joints)
            L += [f"### `<JOINT>_{kind}` (all {len(lay.joints)} joints, one layout)", "",
                  f"Ids `node_id << {lay.id_shift} | 0x{lay.cmd_of(m.frame_id):02X}`: {names}.", "",
                  expand(m.comment, lay, m).replace(lay.joints[0].name, "each joint's"), ""]
        else:
            L += [f"### `{m.name}` (0x{m.frame_id:03X}, {m.length} bytes)", "", expand(m.comment, lay, m), ""]
        L += signal_rows(m, lay) + [""]
    return "\n".join(L)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true")
    a = ap.parse_args(argv)
    text = generate()
    if a.check:
        old = DOC.read_text() if DOC.is_file() else ""
        if old != text:
            sys.stdout.writelines(difflib.unified_diff(old.splitlines(True), text.splitlines(True),
                                                       str(DOC), "generated"))
            print(f"{DOC} is stale: run `.venv/bin/python tools/codegen/gen_can_doc.py`", file=sys.stderr)
            return 1
        return 0
    DOC.write_text(text)
    print(f"wrote {DOC}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
