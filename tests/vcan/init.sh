#!/bin/busybox sh
# /init of the CAN test VM's initramfs (tests/vcan/vm_build.py packs it with a
# static busybox and the modules in /lib/modules/load-order).
# The kernel hands it run.sh's settings as environment (unknown key=value boot
# parameters): vcan_res = the host directory shared read-write as "vcanres",
# holding guest.sh (what to run) and receiving rc (its exit status);
# vcan_rw = colon-separated host directories shared read-write as rw1, rw2, ...
# The host's / is mounted read-only over 9p and the command runs chrooted in it,
# so it sees the same programs, venv and repository at the same paths.
/bin/busybox --install -s /bin
export PATH=/bin
mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev

fail() {
  echo "vcan-vm: FAILED: $*"
  [ -n "$resmounted" ] && echo "$*" > "/newroot$vcan_res/vm-error"
  reboot -f
}

while read -r m; do
  insmod "/lib/modules/$m" || fail "insmod $m"
done < /lib/modules/load-order

opts=trans=virtio,version=9p2000.L,msize=512000
mount -t 9p -o "$opts,ro,cache=loose" hostroot /newroot || fail "mount host / over 9p"
mount -t proc proc /newroot/proc
mount -t sysfs sysfs /newroot/sys
mount -t devtmpfs devtmpfs /newroot/dev
mkdir -p /newroot/dev/pts /newroot/dev/shm
mount -t devpts devpts /newroot/dev/pts
mount -t tmpfs tmpfs /newroot/dev/shm
mount -t tmpfs tmpfs /newroot/tmp
mount -t tmpfs tmpfs /newroot/run
# The shares after the tmpfs mounts: a share under /tmp gets its mount point made there.
mkdir -p "/newroot$vcan_res" 2>/dev/null
mount -t 9p -o "$opts,rw,cache=none" vcanres "/newroot$vcan_res" || fail "mount $vcan_res over 9p"
resmounted=1
i=1
for d in $(echo "$vcan_rw" | tr ':' ' '); do
  mkdir -p "/newroot$d" 2>/dev/null
  mount -t 9p -o "$opts,rw,cache=none" "rw$i" "/newroot$d" || fail "mount $d over 9p"
  i=$((i + 1))
done

echo "vcan-vm: command starts at $(cut -d' ' -f1 /proc/uptime) s"
chroot /newroot /bin/bash "$vcan_res/guest.sh" \
  > "/newroot$vcan_res/stdout" 2> "/newroot$vcan_res/stderr" < /dev/null
echo $? > "/newroot$vcan_res/rc"
echo "vcan-vm: command done at $(cut -d' ' -f1 /proc/uptime) s"
sync
reboot -f
