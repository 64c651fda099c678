#!/usr/bin/env bash
# make demo: the region planner on the shipped example adapted to a new object
# (data/example_problem.json) with the paper's Fig 7-style plot and the Fig 8/9
# sweeps; then the whole plan of the shipped demonstration onto a new box (plan
# table, Fig 3 forces, joint trajectories), all into one output folder.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=${1:-$root/out/demo}
plan=$root/build/bin/exemplar-plan
problem=$root/data/example_problem.json
mkdir -p "$out"

echo "== regions: example box 0.32 x 0.44 m -> target box 0.30 x 0.52 m"
"$plan" regions "$problem" -o "$out/regions.json" --plot "$out/regions.png"
for vary in aspect mu beta; do
  echo "== sweep over $vary"
  "$plan" sweep "$problem" --vary "$vary" -o "$out/sweep-$vary.json" --plot "$out/sweep-$vary.png"
done
echo "== plan: shipped demonstration -> 0.30 x 0.52 m, 5.4 kg box (Eq 13, forces, IK, table)"
"$plan" plan "$root/data/demonstration.json" "$root/data/targets/box-30x52.json" -o "$out/plan.bin" --report "$out/plan"
"$plan" inspect "$out/plan.bin" > "$out/plan-inspect.txt"
sed -n "1,16p" "$out/plan-inspect.txt"
echo "== outputs in $out:"
ls -1 "$out" "$out/plan"
