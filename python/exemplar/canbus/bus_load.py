"""Worst-case CAN bus load per bus, from can/exemplar.dbc alone.

    python -m exemplar.canbus.bus_load [--dbc FILE] [--detail]

The schedule is in the DBC: every message names its bus (attribute `Bus`, `*`
for every bus) and the frame rate the budget counts (`BudgetHz`: the cycle rate
of a periodic frame, the sender's enforced maximum for an event frame). The
bitrates are the database attributes `Baudrate` (arbitration) and
`BaudrateCANFD` (data phase, with BRS), the limit is `BusLoadLimit` (%).
vcan enforces no bitrate, so this is the check that a schedule fits a real bus.

Worst-case frame lengths, 11-bit identifier, n data bytes, counting every
stuff bit that can occur (a stuff bit after each 4 bits once the first 5 equal
bits have gone: floor((L - 1) / 4) for L dynamically stuffed bits):

Classic CAN: SOF..CRC is 34 + 8n bits, stuffed; then CRC delimiter, ACK slot,
ACK delimiter, 7 EOF and 3 intermission bits (13, unstuffed):
    bits = 34 + 8n + floor((33 + 8n) / 4) + 13        (n = 8: 135)

CAN FD (ISO 11898-1:2015), bit-rate switch at BRS and back at the CRC delimiter:
  arbitration rate: SOF, 11 id, RRS, IDE, FDF, res, BRS = 17 bits, up to 4 stuff
      bits among them (floor((17 - 1) / 4)); CRC delimiter, ACK, ACK delimiter,
      EOF 7, IFS 3 = 13 bits: 34 bits at the arbitration rate
  data rate: ESI, DLC 4, 8n data bits, the remaining dynamic stuff bits
      (floor((21 + 8n) / 4) - 4 over SOF..data end, minus the 4 counted above),
      stuff count 4 bits, CRC 17 (n <= 16) or 21 (n > 16), and the fixed stuff
      bits of the CRC field (one before the stuff count, then one after every 4
      bits: 6 for CRC-17, 7 for CRC-21)
    time = 34 / arbitration_rate + data_bits / data_rate
Counting all 4 possible arbitration-phase stuff bits at the slow rate is the
worst placement, so this bounds the real worst case from above.
"""
import argparse
import sys

import cantools

from exemplar.canbus.layout import DBC, ROOT, attr


def classic_bits(n):
    return 34 + 8 * n + (33 + 8 * n) // 4 + 13


def fd_bits(n):
    """(bits at the arbitration rate, bits at the data rate), worst case, 11-bit id."""
    crc, fixed = (17, 6) if n <= 16 else (21, 7)
    dynamic = 17 + 1 + 4 + 8 * n  # SOF .. end of data
    stuff = (dynamic - 1) // 4
    nominal = 17 + 4 + 13
    data = 1 + 4 + 8 * n + (stuff - 4) + 4 + crc + fixed
    return nominal, data


def load_db(path=DBC):
    return cantools.database.load_file(str(path), strict=True)


def bus_config(db):
    names = [b for b in attr(db, "Buses", "").split(",") if b]
    if not names:
        raise ValueError("the DBC has no Buses attribute")
    return {
        "buses": names,
        "arbitration_bitrate": int(attr(db, "Baudrate")),
        "data_bitrate": int(attr(db, "BaudrateCANFD")),
        "limit_percent": float(attr(db, "BusLoadLimit")),
    }


def frame_time(msg, cfg):
    """Worst-case seconds on the bus of one frame of msg."""
    if msg.is_extended_frame:
        raise ValueError(f"{msg.name}: extended ids are not part of this protocol")
    rn = cfg["arbitration_bitrate"]
    if not msg.is_fd:
        return classic_bits(msg.length) / rn
    nominal, data = fd_bits(msg.length)
    brs = str(attr(msg, "CANFD_BRS", "1")) == "1"
    return nominal / rn + data / (cfg["data_bitrate"] if brs else rn)


def message_buses(msg, cfg):
    bus = attr(msg, "Bus", "")
    if bus == "*":
        return list(cfg["buses"])
    if bus not in cfg["buses"]:
        raise ValueError(f"{msg.name}: Bus attribute {bus!r} is not one of {cfg['buses']}")
    return [bus]


def bus_loads(db):
    """{bus: {"load": fraction, "frames": frames/s, "items": [(msg, rate, seconds/s)]}}."""
    cfg = bus_config(db)
    out = {b: {"load": 0.0, "frames": 0.0, "items": []} for b in cfg["buses"]}
    for msg in db.messages:
        rate = float(attr(msg, "BudgetHz", 0))
        if rate <= 0:
            raise ValueError(f"{msg.name}: BudgetHz must be > 0 (every frame counts against the budget)")
        t = frame_time(msg, cfg)
        for b in message_buses(msg, cfg):
            out[b]["load"] += rate * t
            out[b]["frames"] += rate
            out[b]["items"].append((msg, rate, rate * t))
    return out


def report(db, detail=False):
    cfg = bus_config(db)
    loads = bus_loads(db)
    lines = [f"CAN bus load, worst-case bit stuffing, schedule and bitrates from {DBC.relative_to(ROOT)}: "
             f"CAN FD {cfg['arbitration_bitrate'] / 1e6:g} Mbit/s arbitration, {cfg['data_bitrate'] / 1e6:g} Mbit/s data (BRS)",
             f"{'bus':<12} {'if':<6} {'frames/s':>9} {'busy us/ms':>11} {'load':>7}  limit {cfg['limit_percent']:g}%"]
    for i, b in enumerate(cfg["buses"]):
        L = loads[b]
        ok = "ok" if L["load"] * 100 < cfg["limit_percent"] else "OVER"
        lines.append(f"{b:<12} {'vcan%d' % i:<6} {L['frames']:>9.0f} {L['load'] * 1e3:>11.1f} {L['load'] * 100:>6.1f}%  {ok}")
        if detail:
            for msg, rate, busy in sorted(L["items"], key=lambda x: -x[2]):
                lines.append(f"    {msg.name:<28} {msg.length:>2} B {rate:>7g}/s {frame_time(msg, cfg) * 1e6:>6.1f} us  {busy * 100:>5.2f}%")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dbc", default=str(DBC))
    ap.add_argument("--detail", action="store_true", help="every message's share")
    a = ap.parse_args(argv)
    db = load_db(a.dbc)
    print(report(db, a.detail))
    cfg = bus_config(db)
    worst = max(v["load"] for v in bus_loads(db).values())
    return 0 if worst * 100 < cfg["limit_percent"] else 1


if __name__ == "__main__":
    sys.exit(main())
