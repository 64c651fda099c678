#!/bin/sh
# The Cortex-M4F report (and ctest firmware.cortex_m4.qemu): the image's and
# the core's flash and RAM (arm-none-eabi-size, nm), then the recorded scenario
# replayed bare-metal under QEMU (mps2-an386, -icount shift=0, semihosting):
# instructions per fw_step and the largest torque difference from the host
# build. Exits non-zero when QEMU's run does (a mismatch) or a tool is missing.
# usage: report.sh FW-CORTEX-M4.ELF SCENARIO.scn
set -eu
elf=$1
scenario=$2
dir=$(dirname "$elf")
for tool in arm-none-eabi-size arm-none-eabi-nm qemu-system-arm; do
  command -v "$tool" >/dev/null 2>&1 || {
    echo "report.sh: $tool not found (tools/apt-packages.txt: gcc-arm-none-eabi, qemu-system-arm)"; exit 1; }
done
[ -f "$elf" ] && [ -f "$scenario" ] || { echo "report.sh: $elf or $scenario missing (build first)"; exit 1; }

echo "== Cortex-M4F image ($elf), arm-none-eabi-size:"
arm-none-eabi-size "$elf"
arm-none-eabi-size "$elf" | awk 'NR == 2 {
  printf "image: flash %d bytes (text + data), RAM %d bytes (data + bss, with 2 plan buffers and the stack)\n", $1 + $2, $2 + $3 }'
echo "== the core alone ($dir/libexemplar_fw_core_m4.a; its objects' text/data/bss):"
arm-none-eabi-size -t "$dir/libexemplar_fw_core_m4.a" | tail -1 | awk '{
  printf "core: flash %d bytes (code + constant tables), static RAM %d bytes\n", $1 + $2, $2 + $3 }'
arm-none-eabi-nm -S -t d "$elf" | awk '$4 == "g_fw" || $4 == "g_plan_a" || $4 == "g_plan_b" || $4 == "_stack_top" {
  if ($4 == "g_fw") printf "RAM: fw_t (the core'"'"'s whole state) %d bytes\n", $2 + 0
  else if ($4 != "_stack_top") printf "RAM: %s (a plan buffer) %d bytes\n", $4, $2 + 0 }'
echo "RAM: stack 16384 bytes (link.ld)"

echo "== QEMU mps2-an386, -icount shift=0 (1 instruction = 1 ns of virtual time):"
timeout 500 qemu-system-arm -M mps2-an386 -cpu cortex-m4 -display none -monitor none -serial none \
  -icount shift=0 -semihosting-config enable=on,target=native,arg=fw-cortex-m4,arg="$scenario" -kernel "$elf"
