#!/usr/bin/env bash
# check_no_planner_deps.sh absent|present BINARY
# Looks for the planner's solver and kinematics libraries in BINARY: shared
# libraries (ldd) named nlopt, qhull, orocos-kdl or kdl_parser, and symbols
# (nm, defined or undefined, demangled) of NLopt (nlopt_*), Qhull (qh_*,
# qhull) and KDL (KDL::, kdl_parser::).
#   absent:  exit 0 when none is there (the simulator links exemplar_common only)
#   present: exit 0 when some are there (the negative control: this check can fail)
set -euo pipefail
mode=${1:?absent|present}
bin=${2:?binary}
[[ -x $bin ]] || { echo "$bin: not an executable (build it first)" >&2; exit 2; }
command -v nm >/dev/null && command -v ldd >/dev/null || { echo "nm and ldd are needed (binutils, libc-bin)" >&2; exit 2; }

libs=$(ldd "$bin" | grep -Ei 'nlopt|qhull|orocos-kdl|kdl_parser' || true)
syms=$(nm -C "$bin" | grep -E ' (nlopt_|qh_|qhull|KDL::|kdl_parser::)|[ :](KDL|kdl_parser)::' || true)
# A symbol table stripped away would hide symbols: refuse to pass on an empty one.
[[ -n $(nm "$bin" 2>/dev/null | head -1) ]] || { echo "$bin: no symbol table (stripped?)" >&2; exit 2; }

found=0
if [[ -n $libs ]]; then found=1; echo "libraries in $bin:"; echo "$libs" | sed 's/^/  /'; fi
if [[ -n $syms ]]; then found=1; echo "symbols in $bin ($(echo "$syms" | wc -l)), first ones:"; echo "$syms" | head -5 | sed 's/^/  /'; fi

case $mode in
  absent)
    if ((found)); then echo "FAIL: $bin links NLopt, Qhull or KDL" >&2; exit 1; fi
    echo "ok: no NLopt, Qhull or KDL library or symbol in $bin" ;;
  present)
    if ((!found)); then echo "FAIL: the check found nothing in $bin, which links them" >&2; exit 1; fi
    echo "ok: the check finds them in $bin" ;;
  *) echo "mode must be absent or present" >&2; exit 2 ;;
esac
