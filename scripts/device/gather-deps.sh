#!/usr/bin/env bash
# Collects what the headless tools need on a bare GPU machine that has only CUDA, CMake and a C++ compiler:
# header-only libraries (toml++, CLI11, nlohmann-json, spdlog + fmt in header-only mode), niftilib and zlib as
# static libraries, GoogleTest's sources, and the shared scans the GPU checks read. Everything goes to git-ignored
# folders (.deps/, .device-data/) that a device run carries.
set -euo pipefail
root=$(git rev-parse --show-toplevel)
cd "$root"
rm -rf .deps .device-data
mkdir -p .deps/include .deps/lib .device-data/nifti
for d in toml++ CLI nlohmann spdlog fmt nifti; do cp -r "/usr/include/$d" .deps/include/; done
cp /usr/include/zlib.h /usr/include/zconf.h .deps/include/ 2>/dev/null || cp /usr/include/x86_64-linux-gnu/zconf.h .deps/include/
for l in libniftiio.a libznz.a libz.a; do cp "/usr/lib/x86_64-linux-gnu/$l" .deps/lib/; done
cp -r /usr/src/googletest .deps/googletest
for f in ct-angio-avm engine bonsai; do cp "../shared/data/nifti/$f.nii.gz" .device-data/nifti/; done
du -sh .deps .device-data
