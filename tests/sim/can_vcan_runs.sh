#!/usr/bin/env bash
# The runs of tests/python/test_sim_can_vcan.py, inside tests/vcan/run.sh
# --buses 5 (one VM boot or namespace for all): exemplar-sim --transport can
# against the firmware stand-in (exemplar-sim-can-standin), each with a
# `candump -l` of the five buses; the test decodes and checks what is left in
# OUT/<run>/ (candump-*.log, sim.err, standin.json/err, truth.lcm).
#   lockstep  0.6 s simulated: drive_error:8:2@0.2 (cleared by the stand-in's
#             REQUEST in round 350), bad_frames@0.25, drive_silent:17@0.45; the
#             stand-in mutes bus 2 (r_forearm) for rounds 300..329 and sends a
#             bad SERVO_TORSO and an unknown id in round 100
#   realtime  0.25 s simulated in real time; the stand-in mutes bus 1
#             (r_shoulder) while the simulator is at steps 80..139
# Both runs take --command-timeout-s 3 (and lockstep --can-bus-grace-s 0.04):
# on a loaded 2-core host the VM's processes stall now and then for 100 ms, and
# the loop's own limp episode is not what these runs test.
# Usage: can_vcan_runs.sh OUT [RUN...]   (default: both runs)
set -u
out=$1; shift
runs=("$@"); ((${#runs[@]})) || runs=(lockstep realtime)
root=$(cd "$(dirname "$0")/../.." && pwd)
bin=${EXEMPLAR_BIN_DIR:-build/bin}  # python/exemplar/paths.py: the same override
[[ $bin == /* ]] || bin=$root/$bin
ifs=(vcan0 vcan1 vcan2 vcan3 vcan4)
status=0

one_run() {  # NAME "SIM ARGS" "STANDIN ARGS"
  local d=$out/$1
  mkdir -p "$d" && cd "$d" || return 1
  candump -l "${ifs[@]}" 2>candump.err & local cd=$!
  sleep 0.2
  "$bin/exemplar-sim-can-standin" $3 --out standin.json --idle-exit-s 1.5 "${ifs[@]}" 2>standin.err & local sp=$!
  local t0=$(date +%s.%N)
  "$bin/exemplar-sim" --transport can --can-if "$(IFS=,; echo "${ifs[*]}")" --lcm-url memq:// \
      --log-truth truth.lcm $2 2>sim.err
  local rc=$?
  local t1=$(date +%s.%N)
  wait $sp; local src=$?
  sleep 0.2; kill -INT $cd; wait $cd
  echo "{\"sim_rc\": $rc, \"standin_rc\": $src, \"wall\": $(awk "BEGIN{print $t1 - $t0}")}" > run.json
  echo "run $1: sim rc $rc, stand-in rc $src, $(tail -2 sim.err | head -1)"
  ((rc == 0 && src == 0)) || status=1
}

for r in "${runs[@]}"; do
  case $r in
    lockstep) one_run lockstep \
        "--lockstep --duration-s 0.6 --command-timeout-s 3 --can-bus-grace-s 0.04 --can-fault drive_error:8:2@0.2 --can-fault bad_frames@0.25 --can-fault drive_silent:17@0.45" \
        "--lockstep --mute 2:300:330 --clear 8@350 --bad@100" ;;
    realtime) one_run realtime "--duration-s 0.25 --command-timeout-s 3" "--mute 1:80:140" ;;
    *) echo "can_vcan_runs.sh: unknown run $r" >&2; status=2 ;;
  esac
done
exit $status
