#!/usr/bin/env bash
# tests/vcan/run.sh [--buses N] [--rw DIR]... [--timeout-s S] [--vm] [--realtime] -- CMD ARGS...
# tests/vcan/run.sh [--vm] [--realtime] --print-way
#
# Runs CMD with CAN FD virtual buses vcan0..vcan{N-1} up (MTU 72) and returns
# its exit status, its stdout on stdout and its stderr on stderr, in one of
# these ways (tests/vcan/README.md has the measurements); auto takes netns,
# else kvm, else uml, else tcg:
#   * netns: the running kernel has vcan: a private network namespace
#     (unshare --net; nothing outside it sees the interfaces). Root.
#   * kvm: Debian's stock kernel under QEMU with KVM (/dev/kvm usable and the CPU
#     shows vmx or svm; a /dev/kvm without them, as on this machine kind's
#     nested PVM, runs a stock kernel instruction by instruction: unusable).
#   * uml: Debian's user-mode Linux (package user-mode-linux, vcan as a module),
#     the host's / as its root over hostfs. One CPU (run two for two loops), any
#     user; code runs natively, system calls cost ~45 us each on this machine kind.
#   * tcg: Debian's stock kernel under QEMU/TCG (-M microvm, PVH vmlinux, busybox
#     initramfs, the host's / read-only over 9p), cached under build/vcan/
#     (tests/vcan/vm_build.py). Compute 7-10x slower than native.
#     In kvm, uml and tcg the filesystem is read-only except /tmp, /run, /dev/shm
#     (tmpfs, lost at exit) and the directories given with --rw (written through).
# --vm forces a guest kernel even where vcan works (kvm, else uml, else tcg);
# --realtime: CMD's loops run on wall-clock rates: auto and --vm do not take uml;
# --print-way prints the way it would take (netns, kvm, uml or tcg) and exits 0;
# EXEMPLAR_VCAN_MODE=auto|netns|vm|kvm|uml|tcg chooses the way. With
# EXEMPLAR_VCAN_TIMES set it says on stderr which way it took and how long it ran.
# When it cannot run CMD it says why on stderr and exits 125 (never 0).
set -uo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../.." && pwd)
buses=1 timeout=600 mode=${EXEMPLAR_VCAN_MODE:-auto} rw=() print_way=0 realtime=0

say() { echo "vcan: $*" >&2; }
cannot() { say "CANNOT RUN: $*"; exit 125; }

while (($#)); do
  case $1 in
    --buses) buses=$2; shift 2 ;;
    --rw) rw+=("$(cd "$2" 2>/dev/null && pwd)") || cannot "--rw $2: no such directory"; shift 2 ;;
    --timeout-s) timeout=$2; shift 2 ;;
    --vm) mode=vm; shift ;;
    --print-way) print_way=1; shift ;;
    --realtime) realtime=1; shift ;;
    --) shift; break ;;
    *) cannot "unknown option $1 (usage: run.sh [--buses N] [--rw DIR]... [--timeout-s S] [--vm] [--realtime] [--print-way] -- CMD ARGS...)" ;;
  esac
done
(($#)) || ((print_way)) || cannot "no command given (usage: run.sh [--buses N] -- CMD ARGS...)"

# In the VM /tmp, /run and /dev/shm are fresh tmpfs: a checkout (CI clones
# into such places) or a working directory there would vanish, so they are
# shared through like --rw.
for d in "$root" "$PWD"; do
  case $d in
    /tmp|/tmp/*|/run|/run/*|/dev/shm|/dev/shm/*)
      dup=0
      for r in "${rw[@]}"; do [[ $r == "$d" ]] && dup=1; done
      ((dup)) || rw+=("$d") ;;
  esac
done
[[ $buses =~ ^[0-9]+$ ]] && ((buses >= 1 && buses <= 16)) || cannot "--buses must be 1..16, got $buses"

# The commands that bring the buses up, then CMD (used by both ways).
setup_buses() {
  printf 'ip link set lo up\n'
  printf 'ip route add 224.0.0.0/4 dev lo 2>/dev/null || true\n'
  printf 'for i in $(seq 0 %d); do\n' $((buses - 1))
  printf '  ip link add dev vcan$i type vcan && ip link set vcan$i mtu 72 && ip link set vcan$i up \\\n'
  printf '    || { echo "vcan: CANNOT RUN: could not create vcan$i" >&2; exit 125; }\n'
  printf 'done\n'
}

kernel_has_vcan() {
  [[ $(id -u) -eq 0 ]] || return 1
  unshare --net -- ip link add dev vcan0 type vcan 2>/dev/null
}

kvm_usable() {  # a /dev/kvm we may open, on a CPU with hardware virtualisation
  [[ -r /dev/kvm && -w /dev/kvm ]] && grep -qwE 'vmx|svm' /proc/cpuinfo
}

uml_kernel() {  # prints the UML kernel and its module directory if both are there
  local k m
  k=${EXEMPLAR_VCAN_UML:-$(command -v linux.uml 2>/dev/null || echo /usr/bin/linux.uml)}
  [[ -x $k ]] || return 1
  for m in /usr/lib/uml/modules/*/; do
    [[ -f $m/kernel/drivers/net/can/vcan.ko ]] && { printf '%s %s\n' "$k" "${m%/}"; return 0; }
  done
  return 1
}

chosen_by=$mode  # auto, vm: run.sh chose the way (a UML that cannot boot falls back to TCG)
if [[ $mode == auto ]]; then
  if kernel_has_vcan; then mode=netns; else mode=vm; fi
fi
if [[ $mode == vm ]]; then
  # UML before TCG: its system calls are slow here (~45 us), but it runs the code
  # natively, and on the CAN tier's real workloads it is the faster (README).
  # --realtime: CMD runs loops on a wall-clock rate beside other processes; UML's
  # one CPU (and its slow system calls) cannot give them that: not UML.
  if kvm_usable; then mode=kvm; elif ((!realtime)) && uml_kernel >/dev/null; then mode=uml; else mode=tcg; fi
fi
if ((print_way)); then
  case $mode in netns|kvm|uml|tcg) echo "$mode"; exit 0 ;; esac
  cannot "EXEMPLAR_VCAN_MODE must be auto, netns, vm, kvm, uml or tcg (got $mode)"
fi

if [[ $mode == netns ]]; then
  [[ $(id -u) -eq 0 ]] || cannot "creating vcan interfaces in a network namespace needs root"
  kernel_has_vcan || cannot "EXEMPLAR_VCAN_MODE=netns, but this kernel cannot create vcan interfaces"
  [[ -n ${EXEMPLAR_VCAN_TIMES:-} ]] && say "way: netns (this kernel has vcan; a private network namespace)"
  script=$(setup_buses; printf 'exec "$@"\n')
  exec unshare --net -- bash -c "$script" vcan-netns "$@"
fi

# ---- a guest kernel: kvm, uml or tcg ----
case $mode in kvm|uml|tcg) ;; *) cannot "EXEMPLAR_VCAN_MODE must be auto, netns, vm, kvm, uml or tcg (got $mode)" ;; esac
[[ $mode == kvm ]] && ! kvm_usable && cannot "EXEMPLAR_VCAN_MODE=kvm, but /dev/kvm is not usable here (needs read-write access and a CPU with vmx or svm)"
[[ $mode == uml ]] && ! uml_kernel >/dev/null && cannot "EXEMPLAR_VCAN_MODE=uml, but no user-mode Linux with vcan: install user-mode-linux (tools/apt-packages.txt)"
t0=$(date +%s.%N)

res=$(mktemp -d "${TMPDIR:-/tmp}/exemplar-vcan.XXXXXX") || cannot "mktemp failed"
cleanup() { [[ -n ${gpid:-} ]] && kill "$gpid" 2>/dev/null; [[ -z ${EXEMPLAR_VCAN_KEEP:-} ]] && rm -rf "$res"; }
trap cleanup EXIT
trap 'exit 130' INT TERM

rwlist=""
for d in "${rw[@]}"; do rwlist+="${rwlist:+:}$d"; done
[[ $rwlist == *" "* || $res == *" "* ]] && cannot "paths with spaces are not supported for --rw"

write_guest_script() {  # $1: the way (EXEMPLAR_VCAN_WAY inside), then CMD ARGS
  local w=$1; shift
  {
    echo '# generated by tests/vcan/run.sh: runs inside the guest kernel, in the host /'
    # not EXEMPLAR_VCAN_MODE: the guest's kernel has vcan, a run.sh inside chooses for itself
    export -p | grep -vE '^declare -x (TMPDIR|OLDPWD|SHLVL|_|EXEMPLAR_VCAN_MODE)='
    echo "export TMPDIR=/tmp PYTHONDONTWRITEBYTECODE=1 EXEMPLAR_VCAN_VM=1 EXEMPLAR_VCAN_WAY=$w"
    setup_buses
    printf 'cd %q || exit 125\n' "$PWD"
    printf 'exec'; printf ' %q' "$@"; printf '\n'
  } > "$res/guest.sh"
  : > "$res/stdout"; : > "$res/stderr"; rm -f "$res/rc" "$res/vm-error"; : > "$res/console.log"
}

start_qemu() {  # $1: kvm or tcg
  local qemu python build_out accel cpu rwopt=() i
  qemu=$(command -v qemu-system-x86_64) || cannot "qemu-system-x86_64 not found: install qemu-system-x86 (tools/apt-packages.txt, tools/bootstrap.sh)"
  python=$(command -v python3) || cannot "python3 not found"
  build_out=$("$python" "$here/vm_build.py") || cannot "could not prepare the VM kernel/initramfs (tests/vcan/vm_build.py, see above)"
  eval "$build_out"   # KERNEL INITRD VERSION TSC_KHZ
  if [[ $1 == kvm ]]; then
    accel=kvm cpu=${EXEMPLAR_VCAN_KVM_CPU:-host}
    what="QEMU/KVM VM, kernel $VERSION, -cpu $cpu"
  else
    accel=tcg cpu=${EXEMPLAR_VCAN_CPU:-max}
    what="QEMU/TCG VM, kernel $VERSION, -cpu $cpu"
  fi
  for i in "${!rw[@]}"; do
    rwopt+=(-fsdev "local,id=rw$((i + 1)),path=${rw[$i]},security_model=none"
            -device "virtio-9p-device,fsdev=rw$((i + 1)),mount_tag=rw$((i + 1))")
  done
  "$qemu" -M microvm,accel=$accel -cpu "$cpu" -smp "${EXEMPLAR_VCAN_SMP:-2}" -m 2048 \
    -nodefaults -no-user-config -nographic -no-reboot \
    -kernel "$KERNEL" -initrd "$INITRD" \
    -append "console=ttyS0 quiet loglevel=3 tsc=reliable tsc_early_khz=$TSC_KHZ panic=-1 vcan_res=$res vcan_rw=$rwlist" \
    -serial "file:$res/console.log" \
    -fsdev "local,id=hostroot,path=/,security_model=none,readonly=on,multidevs=remap" \
    -device virtio-9p-device,fsdev=hostroot,mount_tag=hostroot \
    -fsdev "local,id=vcanres,path=$res,security_model=none" \
    -device virtio-9p-device,fsdev=vcanres,mount_tag=vcanres \
    "${rwopt[@]}" </dev/null >"$res/qemu.log" 2>&1 &
  gpid=$!
}

start_uml() {
  local k m
  read -r k m < <(uml_kernel)
  VERSION=$(basename "$m")
  what="user-mode Linux $VERSION ($k)"
  # UML backs its memory with a deleted file in $TMPDIR: keep it in RAM.
  TMPDIR=/dev/shm "$k" mem=2048M root=/dev/root rootfstype=hostfs rootflags=/ ro \
    init="$here/uml_init.sh" con=null con0=null,fd:1 quiet \
    vcan_res="$res" vcan_rw="$rwlist" vcan_mod="$m" </dev/null >"$res/qemu.log" 2>&1 &
  gpid=$!
}

run_guest() {  # $1: the way; leaves rc set, or exits
  write_guest_script "$1" "${@:2}"
  if [[ $1 == uml ]]; then start_uml; else start_qemu "$1"; fi
  # Stream the command's output while the guest runs.
  tail -q -s 0.1 -n +1 --pid=$gpid -f "$res/stdout" &
  local t1=$! t2
  tail -q -s 0.1 -n +1 --pid=$gpid -f "$res/stderr" >&2 &
  t2=$!
  local deadline=$(( $(date +%s) + timeout )) grc
  while kill -0 $gpid 2>/dev/null; do
    if (( $(date +%s) > deadline )); then
      kill $gpid 2>/dev/null
      wait $t1 $t2 2>/dev/null
      say "CANNOT FINISH: the guest ($what) ran past --timeout-s ${timeout}; killed. Console:"
      tail -n 20 "$res/console.log" >&2; tail -n 20 "$res/qemu.log" >&2
      exit 124
    fi
    sleep 0.05
  done
  wait $gpid; grc=$?
  gpid=""
  wait $t1 $t2 2>/dev/null
  if [[ -f $res/vm-error ]]; then
    cannot "the guest ($what) could not start the command: $(cat "$res/vm-error"). Console: $(tail -n 20 "$res/console.log")"
  fi
  if [[ ! -s $res/rc ]]; then
    # A user-mode Linux that never reached the command (a kernel that panics on this
    # host's CPU at boot, say) is not the command's failure: the way auto chose is
    # retried under TCG, once. A command that started is never run twice.
    if [[ $1 == uml && ( $chosen_by == auto || $chosen_by == vm ) ]] && ! grep -q 'command starts at' "$res/console.log" 2>/dev/null; then
      say "user-mode Linux ($what) did not start the command (exit $grc: $(tail -n 3 "$res/qemu.log" | tr '\n' ' ')); taking tcg"
      run_guest tcg "${@:2}"
      return
    fi
    say "CANNOT RUN: the guest ($what) ended without the command's exit status (exit $grc)."
    say "it said: $(tail -n 5 "$res/qemu.log")"
    say "console:"; tail -n 30 "$res/console.log" >&2
    exit 125
  fi
  way=$1
}

run_guest "$mode" "$@"
t_end=$(date +%s.%N)
rc=$(cat "$res/rc")
if [[ -n ${EXEMPLAR_VCAN_TIMES:-} ]]; then
  start=$(grep -o 'command starts at [0-9.]*' "$res/console.log" | awk '{print $4}')
  printf 'vcan: way %s (%s): guest uptime at command %s s; whole run %.2f s wall\n' \
    "$way" "$what" "${start:-?}" "$(awk "BEGIN{print $t_end - $t0}")" >&2
fi
exit "$rc"
