#!/bin/busybox sh
# init of the user-mode Linux (UML) guest of tests/vcan/run.sh (EXEMPLAR_VCAN_MODE=uml).
# The root is the host's / over hostfs, read-only; this script is its /sbin/init.
# The kernel hands it run.sh's settings as environment (unknown key=value boot
# parameters): vcan_res = the host directory receiving stdout, stderr and rc and
# holding guest.sh; vcan_rw = colon-separated host directories to mount
# read-write at their own paths; vcan_mod = the UML kernel's module directory
# (Debian's user-mode-linux ships can, can-raw, can-dev, vcan as modules).
export PATH=/usr/sbin:/usr/bin:/sbin:/bin
bb=/bin/busybox
$bb mount -t proc proc /proc
$bb mount -t sysfs sysfs /sys
$bb mount -t devtmpfs devtmpfs /dev 2>/dev/null  # DEVTMPFS_MOUNT may have done it
$bb mkdir -p /dev/pts /dev/shm
$bb mount -t devpts devpts /dev/pts
$bb mount -t tmpfs tmpfs /dev/shm
$bb mount -t tmpfs tmpfs /tmp
$bb mount -t tmpfs tmpfs /run

fail() {
  echo "vcan-uml: FAILED: $*"
  [ -n "$resmounted" ] && echo "$*" > "$vcan_res/vm-error"
  $bb poweroff -f
}

# The shares after the tmpfs mounts: a share under /tmp gets its mount point there.
$bb mkdir -p "$vcan_res" 2>/dev/null
$bb mount -t hostfs -o "$vcan_res" none "$vcan_res" || fail "mount $vcan_res over hostfs"
resmounted=1
for d in $(echo "$vcan_rw" | $bb tr ':' ' '); do
  $bb mkdir -p "$d" 2>/dev/null
  $bb mount -t hostfs -o "$d" none "$d" || fail "mount $d over hostfs"
done
for m in net/can/can.ko net/can/can-raw.ko drivers/net/can/dev/can-dev.ko drivers/net/can/vcan.ko; do
  $bb insmod "$vcan_mod/kernel/$m" || fail "insmod $vcan_mod/kernel/$m"
done

echo "vcan-uml: command starts at $($bb cut -d' ' -f1 /proc/uptime) s" > "$vcan_res/console.log"
/bin/bash "$vcan_res/guest.sh" > "$vcan_res/stdout" 2> "$vcan_res/stderr" < /dev/null
echo $? > "$vcan_res/rc"
echo "vcan-uml: command done at $($bb cut -d' ' -f1 /proc/uptime) s" >> "$vcan_res/console.log"
$bb sync
$bb poweroff -f
