"""`make bench` for the firmware on CAN: exemplar-fw --transport can with the C drive
stand-in (build/bin/exemplar-can-drive-emu, all 17 drives and the vision node) on five
vcan buses inside tests/vcan/run.sh (QEMU/TCG where the kernel has no vcan):

  lockstep   N steps as fast as the two processes go: steps/s, i.e. wall time per
             simulated second, and the firmware's per-cycle CAN handling time
             (read + decode every frame of the cycle; pack + send the five SERVO frames)
  timer      the 1 kHz timer for S seconds (--duration-s), the drives answering every SERVO frame:
             cycles, overruns, the same per-cycle times

    python -m exemplar.canbus.fw_bench [--steps N] [--duration-s S]
Exit status non-zero if it could not be measured (and why).
"""
import argparse
import os
import pathlib
import re
import subprocess
import sys
import tempfile

from exemplar.paths import BIN

ROOT = pathlib.Path(__file__).resolve().parents[3]
RUN = ROOT / "tests" / "vcan" / "run.sh"
FW = BIN / "exemplar-fw"
EMU = BIN / "exemplar-can-drive-emu"


def script(d, steps, seconds):
    return f"""
{FW} --transport can --lockstep > {d}/ls.fw 2>&1 & FW=$!
sleep 0.3
{EMU} lockstep --steps {steps} --log {d}/ls.log > {d}/ls.emu 2>&1 || exit 3
kill $FW; wait $FW
{FW} --transport can > {d}/rt.fw 2>&1 & FW=$!
sleep 0.3
chrt -f 70 {EMU} echo --duration-s {seconds} > {d}/rt.emu 2>&1 || exit 4
kill $FW; wait $FW
"""


def per_cycle(text):
    m = re.search(r"per cycle: rx \(read \+ decode\) median ([0-9.]+) us, p99 ([0-9.]+) us, max ([0-9.]+) us; "
                  r"tx \(pack \+ send 5 SERVO\) median ([0-9.]+) us, p99 ([0-9.]+) us, max ([0-9.]+) us", text)
    return [float(x) for x in m.groups()] if m else None


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m exemplar.canbus.fw_bench", allow_abbrev=False,
                                 description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=3000, help="lockstep steps, a count (default 3000)")
    ap.add_argument("--duration-s", type=float, default=3.0, help="s on the 1 kHz timer (default 3)")
    a = ap.parse_args(argv)
    for exe in (FW, EMU):
        if not exe.is_file():
            print(f"firmware on CAN: NOT MEASURED: {exe} is missing (make build)")
            return 1
    with tempfile.TemporaryDirectory(prefix="can-fw-bench-") as d:
        r = subprocess.run([str(RUN), "--buses", "5", "--rw", d, "--timeout-s", "300", "--",
                            "bash", "-c", script(d, a.steps, a.duration_s)],
                           capture_output=True, text=True, timeout=400, env={**os.environ, "EXEMPLAR_VCAN_TIMES": "1"})
        p = pathlib.Path(d)
        outs = {n: (p / n).read_text() if (p / n).exists() else "" for n in ("ls.fw", "rt.fw", "rt.emu")}
        ts = [int(ln.split()[1]) for ln in (p / "ls.log").read_text().splitlines()
              if ln and not ln.startswith("#")] if (p / "ls.log").exists() else []
    boot = re.search(r"VM kernel (\S+): guest uptime at command ([0-9.?]+) s; whole run ([0-9.]+) s", r.stderr)
    where = f"QEMU/TCG VM, kernel {boot.group(1)}" if boot else "network namespace"
    ls, rt = per_cycle(outs["ls.fw"]), per_cycle(outs["rt.fw"])
    cyc = re.search(r"stopped after (\d+) cycles \((\d+) overruns\)", outs["rt.fw"])
    if r.returncode != 0 or len(ts) < 100 or not ls or not rt or not cyc:
        print(f"firmware on CAN: NOT MEASURED (tests/vcan/run.sh exit {r.returncode}):\n{r.stdout}{r.stderr}\n"
              + "\n".join(outs.values()))
        return 1
    sps = (len(ts) - 1) / ((ts[-1] - ts[0]) * 1e-6)
    print(f"Firmware on CAN FD, 5 vcan buses, 17 drives + vision in C ({where}; TCG runs C ~7x slower):")
    print(f"  lockstep, {len(ts)} steps: {sps:.0f} steps/s = {1000.0 / sps:.2f} s of wall time per simulated s; "
          f"per cycle rx median {ls[0]:.0f} us (p99 {ls[1]:.0f}), tx median {ls[3]:.0f} us (p99 {ls[4]:.0f})")
    print(f"  timer 1 kHz, {a.duration_s:g} s: {cyc.group(1)} cycles, {cyc.group(2)} overruns; "
          f"per cycle rx median {rt[0]:.0f} us (p99 {rt[1]:.0f}), tx median {rt[3]:.0f} us (p99 {rt[4]:.0f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
