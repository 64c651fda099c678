#!/usr/bin/env bash
# make test-sanitize (docs/hardening.md, "Sanitizers"): every C and C++ part
# built with AddressSanitizer + UndefinedBehaviorSanitizer (LeakSanitizer
# included) in its own build folder, then the unit tests (ctest) and the
# process and closed-loop tests (pytest) run against those binaries. Any
# sanitizer report fails the run: each sanitized process writes its report
# into one folder (log_path) and exits 99; the folder must stay empty.
#   tools/test_sanitize.sh            configure, build, ctest, pytest
#   SAN_BUILD=DIR JOBS=N              another build folder, parallelism
#   SAN_PYTEST="tests/python/x.py"    another pytest selection
#   SAN_STEPS="ctest pytest"          only these of: build ctest pytest (default all three)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${SAN_BUILD:-$root/build-sanitize}
jobs=${JOBS:-$(nproc)}
py=$root/.venv/bin/python
steps=" ${SAN_STEPS:-build ctest pytest} "
export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$root}
t0=$(date +%s)

# -O1 -g1 (line tables: the reports' stacks name file and line) and a unity build:
# measured cold on 2 cores, -O2 -g file by file took 576 s (SAN_FLAGS/SAN_UNITY: others).
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
if [[ $steps == *" build "* ]]; then
  cmake -S "$root" -B "$build" -G Ninja -DEXEMPLAR_VENV="$root/.venv" -DEXEMPLAR_SANITIZE=ON \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_FLAGS_RELWITHDEBINFO="${SAN_FLAGS:--O1 -g1}" \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="${SAN_FLAGS:--O1 -g1}" -DEXEMPLAR_SANITIZE_UNITY="${SAN_UNITY:-ON}" \
    "${launcher[@]}" >/dev/null
  cmake --build "$build" -j "$jobs"
fi
t1=$(date +%s)

# One folder for every report; world-writable (sticky, like /tmp) for the
# tests that drop to an unprivileged user.
reports=$build/sanitizer-reports
rm -rf "$reports"
mkdir -p "$reports"
chmod 1777 "$reports"
supp=$root/tools/sanitizers
# UB traps (CMakeLists.txt: -fsanitize-undefined-trap-on-error), so ASan reports it:
# handle_sigill. No UBSAN_OPTIONS: there is no UBSan runtime to read them.
export ASAN_OPTIONS="halt_on_error=1:exitcode=99:handle_sigill=1:detect_leaks=1:abort_on_error=0:strict_string_checks=1:check_initialization_order=1:detect_stack_use_after_return=1:log_path=$reports/asan"
export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0"

# The process tests, the command lines, and ONE closed loop: the robustness
# batches and the campaign repeat the same code paths at many times the cost.
default_tests=(
  tests/python/test_firmware_cli.py
  tests/python/test_firmware_lockstep.py
  tests/python/test_firmware_upload.py
  tests/python/test_firmware_realtime.py
  tests/python/test_sim_lockstep.py
  tests/python/test_sim_filmstrip.py
  tests/python/test_plan_cli.py
  tests/python/test_cli_errors.py
  tests/python/test_plan_table.py
  tests/python/test_plan_conformance.py
  tests/python/test_can_dbc.py
  tests/python/test_command_line_units.py
  tests/python/test_run_orchestrator.py
  "tests/python/test_closed_loop.py::test_the_task_succeeds[box-30x52]"
  tests/python/test_closed_loop.py::test_a_corrupt_plan_upload_is_never_armed
)
read -r -a tests <<< "${SAN_PYTEST:-${default_tests[*]}}"

status=0
# ctest's one `slow` test is the Cortex-M4F image under QEMU: cross-built, not sanitized.
if [[ $steps == *" ctest "* ]]; then
  ctest --test-dir "$build" --output-on-failure -j "$jobs" -LE slow || status=1
fi
t2=$(date +%s)
if [[ $steps == *" pytest "* ]]; then
  EXEMPLAR_BIN_DIR=$build/bin EXEMPLAR_SANITIZER_LOG_DIR=$reports \
    "$py" -m pytest -q -p no:cacheprovider -m "not vm and not slow" "${tests[@]}" || status=1
fi
t3=$(date +%s)

found=$(find "$reports" -type f | sort)
if [[ -n $found ]]; then
  status=1
  echo "test-sanitize: $(echo "$found" | wc -l) sanitizer report(s):" >&2
  for f in $found; do echo "--- $f" >&2; head -n 40 "$f" >&2; done
fi
echo "test-sanitize: build $((t1 - t0)) s, ctest $((t2 - t1)) s, pytest $((t3 - t2)) s, total $((t3 - t0)) s;" \
     "$( ((status)) && echo FAILED || echo "no sanitizer report")"
exit $status
