"""The firmware's cycle periods as measured on the bus, from a `candump -L` log.

    python -m exemplar.canbus.cycle_periods LOG [--iface vcan0] [--from-s T] [--to-s T] [--json]

On its own 1 kHz timer exemplar-fw sends one SERVO_TORSO frame on the torso bus
per cycle, its `seq` the cycle count mod 256 (firmware/port/linux/can_steps.c).
candump -L stamps every frame with the kernel's receive time (SO_TIMESTAMP,
CLOCK_REALTIME), so the differences of consecutive SERVO_TORSO stamps are the
periods of the firmware's cycles as the bus saw them: a measurement that does
not trust the firmware's own clock. An interval whose seq does not move by one
(a frame candump lost) spans more than one cycle: it is counted as lost, not
measured.

A deadline miss is the firmware's overrun (firmware/port/linux/loop_stats.c: a
cycle that starts more than one period after its deadline): here a cycle whose
period exceeds the nominal one by more than one period (period error > 1 ms at
1 kHz). The firmware's own count (FW_STATUS overruns) goes beside it.
"""
from __future__ import annotations

import argparse
import json
import pathlib
import re
import sys

import numpy as np

SERVO_TORSO_ID = 0x001  # can/exemplar.dbc's SERVO_TORSO (the torso bus's SERVO frame)


def servo_stamps(path: pathlib.Path, iface: str = "vcan0", frame_id: int = SERVO_TORSO_ID):
    """(receive times in s, seq) of the SERVO frames with `frame_id` on `iface`, in log order."""
    # a C regex over the whole file: under QEMU/TCG Python loops over ~150 000 lines are slow
    pat = re.compile(rb"^\((\d+\.\d+)\) " + re.escape(iface.encode()) + rb" %03X(?:#|##[0-9A-Fa-f])([0-9A-Fa-f]{2})"
                     % frame_id, re.M)
    found = pat.findall(pathlib.Path(path).read_bytes())
    ts = np.array([float(t) for t, _ in found], float)
    seq = np.array([int(s, 16) for _, s in found], np.int64)
    return ts, seq


def period_stats(ts, seq, nominal_s: float = 1e-3, t_from: float | None = None, t_to: float | None = None) -> dict:
    """Per-cycle periods of the frames stamped within [t_from, t_to] s: their error |period -
    nominal| (p50, p99, max, us), the mean period, and the cycles late by more than a period."""
    ts, seq = np.asarray(ts, float), np.asarray(seq, np.int64)
    keep = np.ones(len(ts), bool)
    if t_from is not None:
        keep &= ts >= t_from
    if t_to is not None:
        keep &= ts <= t_to
    ts, seq = ts[keep], seq[keep]
    step = (np.diff(seq) % 256) if len(seq) > 1 else np.zeros(0, np.int64)
    ok = step == 1
    periods = np.diff(ts)[ok] if len(ts) > 1 else np.zeros(0)
    err_us = np.abs(periods - nominal_s) * 1e6
    late = int(np.count_nonzero(periods - nominal_s > nominal_s))
    nan = float("nan")
    return {"source": "candump -L receive times of SERVO_TORSO", "frames": int(len(ts)), "periods": int(len(periods)),
            "lost_intervals": int(np.count_nonzero(~ok)),
            "span_s": float(ts[-1] - ts[0]) if len(ts) > 1 else 0.0,
            "period_mean_us": float(periods.mean() * 1e6) if len(periods) else nan,
            "period_error_us_p50": float(np.percentile(err_us, 50)) if len(periods) else nan,
            "period_error_us_p99": float(np.percentile(err_us, 99)) if len(periods) else nan,
            "period_error_us_max": float(err_us.max()) if len(periods) else nan,
            "late_cycles": late, "late_fraction": late / len(periods) if len(periods) else nan}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m exemplar.canbus.cycle_periods", description=__doc__.split("\n\n")[0])
    ap.add_argument("log", help="candump -L log (OUT/candump.log of a --transport can --realtime run)")
    ap.add_argument("--iface", default="vcan0", help="the torso bus's interface (default vcan0)")
    ap.add_argument("--from-s", type=float, help="only frames stamped at or after this CLOCK_REALTIME time, s")
    ap.add_argument("--to-s", type=float, help="only frames stamped at or before this CLOCK_REALTIME time, s")
    ap.add_argument("--nominal-s", type=float, default=1e-3, help="the firmware's period, s (default 0.001: 1 kHz)")
    ap.add_argument("--json", action="store_true", help="print the figures as one JSON object")
    args = ap.parse_args(argv)
    ts, seq = servo_stamps(args.log, args.iface)
    if len(ts) < 2:
        print(f"cycle_periods: fewer than 2 SERVO_TORSO frames on {args.iface} in {args.log}", file=sys.stderr)
        return 1
    st = period_stats(ts, seq, args.nominal_s, args.from_s, args.to_s)
    if args.json:
        print(json.dumps(st))
    else:
        print(f"{st['periods']} periods over {st['span_s']:.1f} s ({st['lost_intervals']} lost intervals): mean "
              f"{st['period_mean_us']:.1f} us, error p50 {st['period_error_us_p50']:.1f} us, p99 "
              f"{st['period_error_us_p99']:.1f} us, max {st['period_error_us_max']:.1f} us; {st['late_cycles']} cycles "
              f"more than one period late ({100 * st['late_fraction']:.3f} %)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
