#!/bin/sh
# PID 1 of the lab's guest (busybox, in the initramfs built by setup.sh). Loads the few modules the lab needs,
# mounts the host's root read-only over virtio-9p, gives it fresh proc/sys/dev and writable tmpfs folders, mounts
# the run's output folder writable at its own host path, and runs the guest script named on the kernel command
# line (vmlab.script=) inside that root. The checkout is mounted again at its own path (vmlab.src=). Then it
# powers the machine off: QEMU exits when the script is done.
/bin/busybox mkdir -p /proc /sys /dev /newroot
/bin/busybox mount -t proc proc /proc
/bin/busybox mount -t sysfs sys /sys
/bin/busybox mount -t devtmpfs dev /dev
exec </dev/console >/dev/console 2>&1
arg() { for w in $(cat /proc/cmdline); do case "$w" in "$1="*) echo "${w#*=}";; esac; done; }
# Modules in dependency order (listed by setup.sh with modprobe --show-depends).
while read -r m args; do
  # shellcheck disable=SC2086
  insmod "/modules/$m" $args 2>/dev/null || echo "vmlab-init: insmod $m failed"
done < /modules/order
if [ -n "$(arg vmlab.probe)" ]; then echo "VMLAB-PROBE-OK"; poweroff -f; fi
mount -t 9p -o trans=virtio,version=9p2000.L,ro,msize=262144,cache=loose hostroot /newroot || {
  echo "vmlab-init: cannot mount the host root"; poweroff -f; }
mount -t proc proc /newroot/proc
mount -t sysfs sys /newroot/sys
mount -t devtmpfs dev /newroot/dev
mkdir -p /newroot/dev/pts /newroot/dev/shm
mount -t devpts devpts /newroot/dev/pts
mount -t tmpfs -o mode=1777 tmp /newroot/tmp
mount -t tmpfs -o mode=0755 run /newroot/run
mount -t tmpfs -o mode=1777 vartmp /newroot/var/tmp
mount -t tmpfs -o mode=1777 shm /newroot/dev/shm
src="$(arg vmlab.src)"  # the checkout, at its host path (it may lie under a folder the tmpfs mounts hide)
[ -n "$src" ] && mkdir -p "/newroot$src" 2>/dev/null
[ -n "$src" ] && mount -t 9p -o trans=virtio,version=9p2000.L,ro,msize=262144,cache=loose vmlabsrc "/newroot$src"
out="$(arg vmlab.out)"
[ -n "$out" ] && mkdir -p "/newroot$out" 2>/dev/null; [ -n "$out" ] && mount -t 9p -o trans=virtio,version=9p2000.L,msize=262144,cache=none vmlabout "/newroot$out"
script="$(arg vmlab.script)"
echo "VMLAB-BOOTED $(cut -d' ' -f1 /proc/uptime)"
if [ -n "$script" ]; then
  chroot /newroot /bin/sh -c "cd / && exec /bin/bash '$script' '$out'"
  echo "VMLAB-SCRIPT-EXIT $?"
fi
sync
poweroff -f
