#!/usr/bin/env bash
# Prepares the virtual hardware lab in CACHE_DIR (default build/vmlab): Debian 12's own kernel package (downloaded
# with apt-get, unpacked, not installed), its modules.dep, a busybox-static initramfs with the modules the lab
# needs, and which accelerator works here (KVM when a short boot probe gets through, else TCG).
# Exit 0: ready (CACHE_DIR/ready lists kernel, initramfs, accel). Exit 77: cannot run here, reason on stderr and in
# CACHE_DIR/skip-reason (the lab's tests then skip with it).
set -euo pipefail
cache="$(realpath -m "${1:-build/vmlab}")"
here="$(cd "$(dirname "$0")" && pwd)"
mkdir -p "$cache"
rm -f "$cache/ready" "$cache/skip-reason"
skip() { echo "vmlab: $*" | tee "$cache/skip-reason" >&2; exit 77; }

qemu="$(command -v qemu-system-x86_64 || true)"
[ -n "$qemu" ] || skip "qemu-system-x86_64 is not installed (scripts/install-deps.sh installs qemu-system-x86)"
busybox="$(command -v busybox || true)"
[ -x /bin/busybox ] && busybox=/bin/busybox
if [ -z "$busybox" ] || ldd "$busybox" >/dev/null 2>&1; then  # ldd fails on a static binary
  skip "a static busybox is needed for the initramfs (package busybox-static)"
fi
command -v cpio >/dev/null || skip "cpio is not installed"
command -v depmod >/dev/null || skip "depmod is not installed (package kmod)"

# The kernel: the newest Debian 12 6.1 image the archive offers (the one linux-image-amd64 depends on).
pkg="${FOCUSDVR_VMLAB_KERNEL_PKG:-}"
if [ -z "$pkg" ]; then
  pkg="$(apt-cache depends linux-image-amd64 2>/dev/null | sed -n 's/^ *Depends: \(linux-image-6\.1\.[0-9.]*-[0-9]*-amd64\)$/\1/p' | head -1)"
fi
[ -n "$pkg" ] || pkg="$(ls "$cache"/linux-image-6.1.*-amd64_*.deb 2>/dev/null | sed 's#.*/\(linux-image-[^_]*\)_.*#\1#' | tail -1)"
[ -n "$pkg" ] || skip "no linux-image-6.1 package known to apt (run apt-get update) and none cached in $cache"
deb="$(ls "$cache/${pkg}"_*.deb 2>/dev/null | tail -1 || true)"
if [ -z "$deb" ]; then
  echo "vmlab: downloading $pkg" >&2
  (cd "$cache" && apt-get download -q "$pkg" >/dev/null 2>&1) || skip "apt-get download $pkg failed (no network to the archive?)"
  deb="$(ls "$cache/${pkg}"_*.deb | tail -1)"
fi
kver="${pkg#linux-image-}"
root="$cache/kernel-$kver"
if [ ! -f "$root/lib/modules/$kver/modules.dep" ]; then
  rm -rf "$root.tmp" && mkdir -p "$root.tmp"
  dpkg-deb -x "$deb" "$root.tmp"
  depmod -b "$root.tmp" "$kver"
  rm -rf "$root" && mv "$root.tmp" "$root"
fi

# The initramfs: busybox, the init script and the modules in load order.
modules=(virtio_pci virtio_gpu 9pnet_virtio 9p evdev hid_generic uhid uinput)
# Module parameters. hid: the kernel leaves 046d:c626 (SpaceNavigator) and its kin to hid-lg, whose probe takes only
# real USB devices (not uhid), so without this a virtual SpaceNavigator gets no driver and no hidraw node.
declare -A params=([hid.ko]="ignore_special_drivers=1")
initrd="$cache/initramfs-$kver.cpio.gz"
stamp="$(cat "$here/guest-init.sh" "$here/setup.sh" "$busybox" | sha256sum | cut -c1-16)"
if [ ! -f "$initrd" ] || [ "$(cat "$initrd.stamp" 2>/dev/null)" != "$stamp" ]; then
  tree="$cache/initramfs.tmp"
  rm -rf "$tree" && mkdir -p "$tree/bin" "$tree/modules"
  cp "$busybox" "$tree/bin/busybox"
  for a in sh mount mkdir cat cut insmod poweroff chroot sync echo sleep ls; do ln -s busybox "$tree/bin/$a"; done
  install -m 0755 "$here/guest-init.sh" "$tree/init"
  : > "$tree/modules/order"
  for m in "${modules[@]}"; do
    modprobe -d "$root" -S "$kver" --show-depends "$m" | awk '$1 == "insmod" {print $2}'
  done | awk '!seen[$0]++' | while read -r ko; do
    name="$(basename "$ko")"
    case "$ko" in
      *.ko.xz) xz -dc "$ko" > "$tree/modules/${name%.xz}"; name="${name%.xz}";;
      *) cp "$ko" "$tree/modules/$name";;
    esac
    echo "$name ${params[$name]:-}" >> "$tree/modules/order"
  done
  (cd "$tree" && find . | cpio -o -H newc --quiet | gzip -1) > "$initrd.tmp"
  mv "$initrd.tmp" "$initrd"
  echo "$stamp" > "$initrd.stamp"
  rm -rf "$tree"
fi
kernel="$root/boot/vmlinuz-$kver"

# KVM or TCG: /dev/kvm may exist while a KVM guest makes no progress (nested or restricted hosts). A probe boot
# that must print its marker within a few seconds decides.
accel=tcg
if [ -z "${FOCUSDVR_VMLAB_ACCEL:-}" ] && [ -w /dev/kvm ]; then
  probe="$(timeout 20 "$qemu" -accel kvm -cpu host -m 256 -nodefaults -nographic -no-reboot -serial stdio \
    -kernel "$kernel" -initrd "$initrd" -append "console=ttyS0 quiet panic=-1 vmlab.probe=1" 2>&1 || true)"
  if grep -q VMLAB-PROBE-OK <<<"$probe"; then accel=kvm; else echo "vmlab: KVM probe made no progress: using TCG" >&2; fi
elif [ -n "${FOCUSDVR_VMLAB_ACCEL:-}" ]; then
  accel="$FOCUSDVR_VMLAB_ACCEL"
fi
printf 'kernel=%s\ninitrd=%s\naccel=%s\nqemu=%s\n' "$kernel" "$initrd" "$accel" "$qemu" > "$cache/ready"
echo "vmlab: ready ($kver, $accel)" >&2
