#!/usr/bin/env bash
# Builds the libFuzzer harnesses (build-fuzz/, clang) and runs them: `make fuzz`
# and `make fuzz-replay` (fuzz/README.md).
#
#   fuzz/run.sh [--runs N] [--seconds S] [--replay | --merge] [HARNESS...]
#
#   (default)   fuzz each harness (all of them, or those named) for --runs N
#               executions or --seconds S, whichever ends first (neither
#               given: 60 s), growing its working corpus build-fuzz/corpus/HARNESS
#               from the committed inputs (below); crashes go to
#               build-fuzz/artifacts/HARNESS/
#   --replay    run every committed input of each harness once: fuzz/corpus/HARNESS,
#               fuzz/regressions/HARNESS, and for fuzz_fw_upload the plan
#               conformance corpus tests/data/plan-conformance/*.bin (the CI
#               check: seconds, no timed fuzzing); with --seconds S, then also
#               fuzz each harness for S seconds
#   --merge     keep a campaign's finds: merge each working corpus into
#               fuzz/corpus/HARNESS, adding only the inputs that reach coverage
#               the committed ones do not (libFuzzer -merge=1; named by hash)
#
# ccache is used when installed (CCACHE_DISABLE=1: not). FUZZ_BUILD: the build
# folder (build-fuzz); FUZZ_NO_BUILD=1: use the binaries as they are (for
# several run.sh at once on one build folder).
# Prints one line per harness: for --replay the inputs run; when fuzzing,
# executions, cov and ft (libFuzzer's edge and feature coverage at the end),
# exec/s, seconds. Exit 1 if a committed input fails or a harness found a crash
# (its input is in build-fuzz/artifacts/HARNESS/), 2 on bad usage.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${FUZZ_BUILD:-$root/build-fuzz}
all=(fuzz_fw_upload fuzz_fw_commands fuzz_fw_can fuzz_fw_lcm fuzz_sim_can fuzz_sim_lcm fuzz_json)
runs="" seconds="" replay=0 merge=0 names=()

usage() { sed -n '2,27p' "$0" | sed 's/^# \{0,1\}//'; }
while (($#)); do
  case $1 in
    --runs) runs=${2:?--runs needs a number}; shift 2 ;;
    --seconds) seconds=${2:?--seconds needs a number}; shift 2 ;;
    --replay) replay=1; shift ;;
    --merge) merge=1; shift ;;
    -h|--help) usage; exit 0 ;;
    -*) echo "fuzz/run.sh: unknown option $1" >&2; usage >&2; exit 2 ;;
    *) names+=("$1"); shift ;;
  esac
done
((${#names[@]})) || names=("${all[@]}")
for n in "${names[@]}"; do
  [[ " ${all[*]} " == *" $n "* ]] || { echo "fuzz/run.sh: no harness '$n' (${all[*]})" >&2; exit 2; }
done
if ((!replay)) && [[ -z $runs && -z $seconds ]]; then seconds=60; fi

command -v clang >/dev/null || { echo "fuzz/run.sh: clang is missing (tools/apt-packages.txt: clang, libclang-rt-14-dev)" >&2; exit 1; }
if [[ ! -f $build/build.ninja ]]; then
  CC=clang CXX=clang++ cmake -S "$root" -B "$build" -G Ninja -DEXEMPLAR_VENV="$root/.venv" -DEXEMPLAR_FUZZ=ON \
    $(command -v ccache >/dev/null && echo -DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache) >/dev/null
fi
[[ -n ${FUZZ_NO_BUILD:-} ]] || cmake --build "$build" --target fuzz -j "$(nproc)" >/dev/null

# committed_inputs HARNESS: every committed input of a harness, one a line
committed_inputs() {
  local d
  for d in "$root/fuzz/corpus/$1" "$root/fuzz/regressions/$1"; do
    [[ -d $d ]] && find "$d" -type f | sort
  done
  if [[ $1 == fuzz_fw_upload ]]; then ls "$root"/tests/data/plan-conformance/*.bin; fi
}

status=0
for n in "${names[@]}"; do
  bin=$build/fuzz/$n
  work=$build/corpus/$n
  art=$build/artifacts/$n
  log=$build/logs/$n.log
  mkdir -p "$work" "$art" "$(dirname "$log")"
  opts=(-max_len=4096 -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$art/")
  mapfile -t inputs < <(committed_inputs "$n")
  if ((merge)); then
    before=$(find "$root/fuzz/corpus/$n" -type f | wc -l)
    "$bin" "${opts[@]}" -merge=1 "$root/fuzz/corpus/$n" "$work" >"$log.merge" 2>&1 ||
      { echo "$n: merge failed (log: $log.merge)" >&2; status=1; continue; }
    printf '%-17s fuzz/corpus/%s: %s inputs, %s added\n' "$n" "$n" "$(find "$root/fuzz/corpus/$n" -type f | wc -l)" \
      "$(($(find "$root/fuzz/corpus/$n" -type f | wc -l) - before))"
    continue
  fi
  if ((replay)); then
    t0=$(date +%s.%N)
    if ! "$bin" "${opts[@]}" -runs=1 "${inputs[@]}" >"$log.replay" 2>&1; then
      echo "$n: a committed input fails (log: $log.replay)" >&2
      status=1
      continue
    fi
    printf '%-17s replayed %-5s committed inputs, %s s\n' "$n" "${#inputs[@]}" \
      "$(awk "BEGIN { printf \"%.1f\", $(date +%s.%N) - $t0 }")"
    [[ -n $seconds ]] || continue
  fi
  # the seeds: a folder of the committed inputs (libFuzzer reads corpora as folders)
  seeds=$build/seeds/$n
  rm -rf "$seeds" && mkdir -p "$seeds"
  for f in "${inputs[@]}"; do ln -s "$f" "$seeds/$(basename "$(dirname "$f")")-$(basename "$f")"; done
  limit=()
  [[ -n $runs ]] && limit+=(-runs="$runs")
  [[ -n $seconds ]] && limit+=(-max_total_time="$seconds")
  t0=$(date +%s.%N)
  if ! "$bin" "${opts[@]}" "${limit[@]}" "$work" "$seeds" >"$log" 2>&1; then
    echo "$n: CRASH (input in $art/, log: $log)" >&2
    status=1
  fi
  t1=$(date +%s.%N)
  line=$(grep -E '^#[0-9]+' "$log" | tail -1 || true)
  execs=$(grep -oP 'stat::number_of_executed_units: *\K[0-9]+' "$log" || echo "?")
  rate=$(grep -oP 'stat::average_exec_per_sec: *\K[0-9]+' "$log" || echo "?")
  cov=$(grep -oP 'cov: \K[0-9]+' <<<"$line" || echo "?")
  ft=$(grep -oP 'ft: \K[0-9]+' <<<"$line" || echo "?")
  corp=$(grep -oP 'corp: \K[0-9]+' <<<"$line" || echo "?")
  printf '%-17s executions %-10s cov %-5s ft %-6s corpus %-5s exec/s %-7s %s s\n' "$n" "$execs" "$cov" "$ft" \
    "$corp" "$rate" "$(awk "BEGIN { printf \"%.0f\", $t1 - $t0 }")"
done
exit $status
