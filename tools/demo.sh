#!/usr/bin/env bash
# make demo: the whole mission on the shipped demonstration and a new box
# (0.30 x 0.52 m, 5.4 kg), into one output folder:
#  1. the region planner on the paper's example (Fig 7-style plot) and the
#     Fig 8/9 sweeps;
#  2. the closed loop (python -m exemplar.run): the vision node sees the box,
#     the planner adapts the demonstration to it (Eq 13, forces, IK: the Fig 3
#     force plot, the regions, the joints), the plan goes to the firmware over
#     LCM, the firmware and the ODE simulator run it in lockstep over real UDP
#     multicast on loopback inside a private network namespace, and the task
#     is judged from the simulator's ground truth; planned vs measured, the
#     Fig 10 filmstrip and the LCM log (lcm-logplayer / lcm-spy) are written;
#  3. the strategy library's coverage map (data/strategies/, when it exists):
#     which boxes each strategy serves and which wins (docs/strategy-library.md).
#   tools/demo.sh [OUT] [DEMO]   DEMO: a demonstration or a library for the
#   closed loop (default data/demonstration.json; make demo DEMO=data/strategies)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=${1:-$root/out/demo}
demo=${2:-$root/data/demonstration.json}
library=$root/data/strategies
bin=${EXEMPLAR_BIN_DIR:-build/bin}  # python/exemplar/paths.py: the same override
[[ $bin == /* ]] || bin=$root/$bin
plan=$bin/exemplar-plan
py=$root/.venv/bin/python
problem=$root/data/example_problem.json
mkdir -p "$out"
t0=$(date +%s)

echo "== regions: example box 0.32 x 0.44 m -> target box 0.30 x 0.52 m"
"$plan" regions "$problem" -o "$out/regions-example-problem.json" --plot "$out/regions-example-problem.png"
for vary in aspect mu beta; do
  echo "== sweep over $vary"
  "$plan" sweep "$problem" --vary "$vary" -o "$out/sweep-$vary.json" --plot "$out/sweep-$vary.png"
done

if [ -d "$library" ]; then
  echo "== coverage map of the strategy library $library (pivot-to-COM angle x mu_hand)"
  "$plan" coverage "$library" -o "$out/coverage.json" --plot "$out/coverage.png"
else
  echo "== coverage map: skipped ($library does not exist yet)"
fi

echo "== closed loop: $(basename "$demo") -> 0.30 x 0.52 m, 5.4 kg box (planner, firmware over LCM, ODE simulator)"
status=0
"$py" -m exemplar.run "$demo" "$root/data/targets/box-30x52.json" --out "$out" || status=$?
"$plan" inspect "$out/plan.bin" > "$out/plan-inspect.txt" 2>/dev/null || true

echo "== outputs in $out ($(( $(date +%s) - t0 )) s):"
for f in plan/regions.png plan/fig3-forces.png plan/joints.png planned-vs-measured.png filmstrip.png run.lcm result.json \
         $([ -d "$library" ] && echo coverage.png); do
  [ -e "$out/$f" ] && echo "  $f" || echo "  $f (missing)"
done
echo "  replay the log: $root/.venv/bin/lcm-logplayer $out/run.lcm  (and lcm-spy with build/lcmtypes on its class path)"
exit $status
