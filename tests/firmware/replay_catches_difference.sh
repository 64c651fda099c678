#!/bin/sh
# Negative control of the replay comparison: a copy of the recorded scenario
# with one recorded torque changed (record 2000, last joint: its third byte
# set to 0x41) must be refused by exemplar-fw-replay-check (exit 1), and the
# original accepted.
# usage: replay_catches_difference.sh CHECKER SCENARIO WORKDIR
set -eu
checker=$1
scenario=$2
copy=$3/replay-negative.scn
"$checker" "$scenario" 0 >/dev/null
cp "$scenario" "$copy"
# header 44 bytes, then the plan (its size: header bytes 16..19), then records of 52 + 16 x joints (bytes 8..11)
joints=$(od -An -tu4 -j8 -N4 "$scenario" | tr -d ' ')
plan=$(od -An -tu4 -j16 -N4 "$scenario" | tr -d ' ')
record=$((52 + 16 * joints))
offset=$((44 + plan + 2000 * record + record - 2))
printf '\101' | dd of="$copy" bs=1 seek="$offset" conv=notrunc 2>/dev/null
if "$checker" "$copy" 0; then echo "replay check accepted a changed torque"; exit 1; fi
echo "replay check refused the changed torque, as it should"
