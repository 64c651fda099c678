"""Decode candump logs (`candump -l` / `candump -L`) with can/exemplar.dbc.

    python -m exemplar.canbus.decode LOG [--dbc FILE] [--json] [--message NAME]...

One line per frame: time, interface, message name and its signals with units
(choices by name). Frames the DBC does not know, frames of a wrong length and
frames seen on an interface that is not their bus (vcan<i> is the i-th bus of
the DBC's Buses attribute) are printed as such and counted; error frames are
counted. --json prints one JSON object per frame instead. Exit status 0, or
1 if the log has a line that is not a candump log line.
"""
import argparse
import json
import pathlib
import re
import sys

import cantools

from exemplar.canbus.layout import DBC
LINE = re.compile(r"^\((?P<ts>[0-9.]+)\)\s+(?P<iface>\S+)\s+(?P<id>[0-9A-Fa-f]+)(?P<sep>##?)(?P<rest>\S*)")
CAN_ERR_FLAG = 0x20000000


def parse_line(line):
    """dict(ts, iface, id, data, fd, brs, error) or None for a blank line; ValueError if malformed."""
    line = line.strip()
    if not line:
        return None
    m = LINE.match(line)
    if not m:
        raise ValueError(f"not a candump log line: {line!r}")
    can_id = int(m["id"], 16)
    rest, fd, flags = m["rest"], m["sep"] == "##", 0
    if fd:
        flags, rest = int(rest[:1], 16), rest[1:]
    if rest.startswith("R"):
        data = b""
    else:
        if len(rest) % 2:
            raise ValueError(f"odd number of data digits: {line!r}")
        data = bytes.fromhex(rest)
    return {"ts": float(m["ts"]), "iface": m["iface"], "id": can_id & 0x1FFFFFFF if len(m["id"]) > 3 else can_id,
            "extended": len(m["id"]) > 3, "data": data, "fd": fd, "brs": bool(flags & 1),
            "error": len(m["id"]) > 3 and bool(can_id & CAN_ERR_FLAG)}


class Decoder:
    def __init__(self, dbc=DBC):
        self.db = cantools.database.load_file(str(dbc), strict=True)
        a = self.db.dbc.attributes.get("Buses")
        self.buses = a.value.split(",") if a else []
        self.counts = {"frames": 0, "decoded": 0, "unknown": 0, "bad_length": 0, "wrong_bus": 0, "error_frames": 0}

    def bus_of_iface(self, iface):
        m = re.search(r"(\d+)$", iface)
        return self.buses[int(m.group(1))] if m and int(m.group(1)) < len(self.buses) else None

    def decode(self, fr):
        """Adds name, signals (physical, choices as names) or problem to the frame dict."""
        self.counts["frames"] += 1
        if fr["error"]:
            self.counts["error_frames"] += 1
            fr["problem"] = "error frame"
            return fr
        try:
            msg = None if fr["extended"] else self.db.get_message_by_frame_id(fr["id"])
        except KeyError:
            msg = None
        if msg is None:
            self.counts["unknown"] += 1
            fr["problem"] = "unknown id"
            return fr
        fr["name"] = msg.name
        if len(fr["data"]) != msg.length:
            self.counts["bad_length"] += 1
            fr["problem"] = f"bad length {len(fr['data'])} (DBC: {msg.length})"
            return fr
        fr["signals"] = {k: (str(v) if isinstance(v, cantools.database.namedsignalvalue.NamedSignalValue) else v)
                         for k, v in msg.decode(fr["data"], decode_choices=True).items()}
        bus = msg.dbc.attributes["Bus"].value if msg.dbc and "Bus" in msg.dbc.attributes else "*"
        here = self.bus_of_iface(fr["iface"])
        if bus != "*" and here is not None and bus != here:
            self.counts["wrong_bus"] += 1
            fr["problem"] = f"on {fr['iface']} ({here}) but its bus is {bus}"
        self.counts["decoded"] += 1
        return fr

    def format(self, fr):
        head = f"({fr['ts']:.6f}) {fr['iface']} {fr['id']:03X}"
        if "signals" not in fr:
            return f"{head} {fr.get('name', '?')}: {fr['problem']} [{fr['data'].hex()}]"
        msg = self.db.get_message_by_name(fr["name"])
        parts = []
        for sig in msg.signals:
            v = fr["signals"][sig.name]
            if isinstance(v, float):
                v = f"{v:.9g}"
            parts.append(f"{sig.name}={v}{(' ' + sig.unit) if sig.unit else ''}")
        tail = f"  !! {fr['problem']}" if "problem" in fr else ""
        return f"{head} {fr['name']} " + ", ".join(parts) + tail


def decode_file(path, dbc=DBC):
    """(list of decoded frame dicts, counts) for a candump log file."""
    dec = Decoder(dbc)
    out = []
    for line in pathlib.Path(path).read_text().splitlines():
        fr = parse_line(line)
        if fr is not None:
            out.append(dec.decode(fr))
    return out, dec.counts


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("log")
    ap.add_argument("--dbc", default=str(DBC))
    ap.add_argument("--json", action="store_true", help="one JSON object per frame")
    ap.add_argument("--message", action="append", help="only these message names")
    a = ap.parse_args(argv)
    dec = Decoder(a.dbc)
    status = 0
    with open(a.log) as f:
        for n, line in enumerate(f, 1):
            try:
                fr = parse_line(line)
            except ValueError as e:
                print(f"{a.log}:{n}: {e}", file=sys.stderr)
                status = 1
                continue
            if fr is None:
                continue
            dec.decode(fr)
            if a.message and fr.get("name") not in a.message:
                continue
            if a.json:
                print(json.dumps({**fr, "data": fr["data"].hex()}))
            else:
                print(dec.format(fr))
    c = dec.counts
    print(f"# {c['frames']} frames: {c['decoded']} decoded, {c['unknown']} unknown id, {c['bad_length']} bad length, "
          f"{c['wrong_bus']} on a wrong bus, {c['error_frames']} error frames", file=sys.stderr)
    return status


if __name__ == "__main__":
    sys.exit(main())
