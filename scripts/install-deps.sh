#!/usr/bin/env bash
# Installs every Debian 12 package focusdvr needs to build, test and run.
# The CUDA toolkit is not a Debian package: it is used when nvcc is found.
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; fi
export DEBIAN_FRONTEND=noninteractive
packages=(
  # build
  build-essential cmake ninja-build pkg-config git
  # renderer, loaders, tools
  libnifti-dev zlib1g-dev libgdcm-dev libgdcm-tools libtomlplusplus-dev libcli11-dev libspdlog-dev libfmt-dev
  libpng-dev nlohmann-json3-dev libtbb-dev libhwy-dev
  # tests and peers
  libgtest-dev libgmock-dev dcm2niix xdotool
  libgtest-dev libgmock-dev dcm2niix
  # benchmark peer (scripts/bench/vtk-compare.py): VTK's CPU ray caster
  python3-vtk9 python3-numpy
  # kiosk display and HUD
  libegl-dev libgles-dev libglfw3-dev libdrm-dev libgbm-dev libimgui-dev libsystemd-dev
  libegl-mesa0 libgl1-mesa-dri libgles2 xvfb xauth
  # hardware input
  libhidapi-dev libevdev-dev libusb-1.0-0-dev libgpiod-dev
  # study mode
  libsqlite3-dev libboost-math-dev gnuplot-nox
  # DICOM networking and the study store (DCMTK dcmnet); peers in its tests: the Orthanc PACS, DCMTK's tools
  # (storescu, findscu, echoscu, dcmmkdir), pydicom to generate multi-frame and mosaic objects
  libdcmtk-dev dcmtk orthanc python3-pydicom
  # virtual hardware lab (scripts/vmlab: the kiosk and the input stack on a real kernel in a QEMU guest; the kernel
  # package itself is downloaded there with apt-get download, not installed)
  qemu-system-x86 busybox-static cpio kmod udev
  # hardening: libFuzzer harnesses (clang's -fsanitize=fuzzer runtime, OpenMP for clang)
  clang libclang-rt-14-dev libomp-dev
)
# Nothing to do when every package is already there (keeps repeated runs and offline machines quiet).
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then exit 0; fi
echo "installing: ${missing[*]}"
if [ -z "${FOCUSDVR_SKIP_APT_UPDATE:-}" ]; then $SUDO apt-get update -qq; fi
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
