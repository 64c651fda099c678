#!/usr/bin/env bash
# make bench: the closed loop's wall time per simulated second over CAN, with
# exemplar-sim --transport can --lockstep against the firmware stand-in of the
# tests (build/bin/exemplar-sim-can-standin, a PD hold), on vcan0..4 inside
# tests/vcan/run.sh (a namespace where the kernel has vcan, else the QEMU VM).
# Prints one line; exits non-zero only if the runner or a process failed.
set -u
root=$(cd "$(dirname "$0")/../.." && pwd)
if [[ ${1:-} != --inside ]]; then
  exec "$root/tests/vcan/run.sh" --buses 5 --timeout-s 240 -- "$0" --inside
fi
bin=${EXEMPLAR_BIN_DIR:-build/bin}  # python/exemplar/paths.py: the same override
[[ $bin == /* ]] || bin=$root/$bin
ifs=(vcan0 vcan1 vcan2 vcan3 vcan4)
"$bin/exemplar-sim-can-standin" --lockstep --idle-exit-s 1.5 "${ifs[@]}" 2>/dev/null & sp=$!
err=$("$bin/exemplar-sim" --transport can --lockstep --lcm-url memq:// --duration-s 1 --command-timeout-s 3 2>&1)
rc=$?
wait $sp
line=$(grep "exemplar-sim: done:" <<<"$err")
wall=$(sed -E 's/.* in ([0-9.]+) s wall.*/\1/' <<<"$line")
where=$([[ ${EXEMPLAR_VCAN_VM:-} == 1 ]] && echo "QEMU/TCG VM" || echo "network namespace")
echo "sim over CAN (lockstep, 5 vcan buses, $where, C stand-in PD): ${wall} s wall per simulated s ($(sed -E 's/.*\(([0-9]+ steps\/s)\).*/\1/' <<<"$line"))"
exit $rc
