#!/usr/bin/env bash
# Boots the lab's guest once and runs one guest script in it (the host's own root, read-only; see guest-init.sh).
#   boot.sh CACHE_DIR OUT_DIR GUEST_SCRIPT [WIDTHxHEIGHT]
# OUT_DIR is the run's folder: writable in the guest at the same path, and where the serial log (console.log) and
# QEMU's monitor socket (monitor.sock: screendump, sendkey) live. Returns when the guest has powered off.
set -euo pipefail
cache="$(realpath "$1")" out="$(realpath "$2")" script="$(realpath "$3")" size="${4:-640x400}"
# The checkout (sources, build, the lab's cache) is shared at its own path too: the guest puts fresh tmpfs folders
# over /tmp, /run and /var/tmp, which would hide a checkout that lives under one of them.
tree="$(realpath "$(dirname "$0")/../..")"
# shellcheck disable=SC1091
. "$cache/ready"
accel_opts=(-accel tcg,thread=single -cpu max)
[ "$accel" = kvm ] && accel_opts=(-accel kvm -cpu host)
mkdir -p "$out"
rm -f "$out/monitor.sock"
exec "$qemu" "${accel_opts[@]}" -m "${FOCUSDVR_VMLAB_MEM:-1024}" -smp 1 -nodefaults -no-reboot \
  -display none -vga none -device "virtio-gpu-pci,xres=${size%x*},yres=${size#*x}" \
  -chardev "file,id=con,path=$out/console.log" -serial chardev:con \
  -monitor "unix:$out/monitor.sock,server=on,wait=off" \
  -fsdev local,id=hostroot,path=/,security_model=none,readonly=on,multidevs=remap \
  -device virtio-9p-pci,fsdev=hostroot,mount_tag=hostroot \
  -fsdev "local,id=vmlabout,path=$out,security_model=none" \
  -fsdev "local,id=vmlabsrc,path=$tree,security_model=none,readonly=on" \
  -device virtio-9p-pci,fsdev=vmlabsrc,mount_tag=vmlabsrc \
  -device virtio-9p-pci,fsdev=vmlabout,mount_tag=vmlabout \
  -kernel "$kernel" -initrd "$initrd" \
  -append "console=ttyS0 quiet loglevel=4 panic=-1 vmlab.src=$tree vmlab.out=$out vmlab.script=$script"
