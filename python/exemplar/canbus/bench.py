"""`make bench` for CAN: the worst-case bus load table (from the DBC alone), then
the CAN FD round trip between two processes on vcan, measured by
build/bin/exemplar-can-ping (C, raw sockets) inside tests/vcan/run.sh, once
waiting in poll() and once busy-polling, with the VM's boot time.

    python -m exemplar.canbus.bench [--count N] [--no-vcan]
Exit status non-zero if a bus is over its limit or the round trip could not be measured (and why).
"""
import argparse
import os
import pathlib
import re
import subprocess
import sys

from exemplar.canbus import bus_load
from exemplar.paths import BIN

ROOT = pathlib.Path(__file__).resolve().parents[3]
RUN = ROOT / "tests" / "vcan" / "run.sh"
PING = BIN / "exemplar-can-ping"


def round_trip(count):
    script = (f'for s in 0 1; do EXEMPLAR_CAN_SPIN=$s {PING} echo vcan0 0.5 & sleep 0.1; '
              f'EXEMPLAR_CAN_SPIN=$s {PING} ping vcan0 {count} || exit 1; wait; done')
    r = subprocess.run([str(RUN), "--", "bash", "-c", script], capture_output=True, text=True, timeout=600,
                       env={**os.environ, "EXEMPLAR_VCAN_TIMES": "1"})
    return r.returncode, r.stdout, r.stderr


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=2000, help="round trips per measurement, a count")
    ap.add_argument("--no-vcan", action="store_true", help="only the load table")
    a = ap.parse_args(argv)
    status = bus_load.main([])
    if a.no_vcan:
        return status
    if not PING.is_file():
        print(f"CAN round trip: NOT MEASURED: {PING} is missing (make build)")
        return 1
    rc, out, err = round_trip(a.count)
    pings = [ln for ln in out.splitlines() if ln.startswith("ping ")]
    boot = re.search(r"VM kernel (\S+): guest uptime at command ([0-9.?]+) s; whole run ([0-9.]+) s", err)
    where = (f"QEMU/TCG VM, kernel {boot.group(1)}, command started {boot.group(2)} s after boot, "
             f"whole run {float(boot.group(3)):.1f} s") if boot else "network namespace"
    if rc != 0 or len(pings) != 2:
        print(f"CAN round trip: NOT MEASURED (tests/vcan/run.sh exit {rc}):\n{out}{err}")
        return 1
    print(f"CAN FD round trip on vcan0, SERVO_TORSO -> WAIST_YAW_FEEDBACK, {a.count} each ({where}):")
    for mode, ln in zip(("waiting in poll()", "busy-polling    "), pings):
        print(f"  {mode}: {ln.split(': ', 1)[1]}")
    return status


if __name__ == "__main__":
    sys.exit(main())
