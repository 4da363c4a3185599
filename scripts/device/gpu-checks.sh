#!/usr/bin/env bash
# One device-machine call: build the headless tools with CUDA (sm_90), check CPU against CUDA, time both.
# Carry .deps and .device-data (scripts/device/gather-deps.sh makes them). Results go to $OUT.
set -uo pipefail
OUT=${OUT:-out-device}
mkdir -p "$OUT"
log="$OUT/gpu-checks.log"
exec > >(tee "$log") 2>&1
root=$(pwd)
nvidia-smi --query-gpu=name,driver_version,memory.total,clocks.max.sm --format=csv
nproc; date -u
cmake -S . -B build-dev -G Ninja -DCMAKE_BUILD_TYPE=Release -DFOCUSDVR_CUDA=ON -DCMAKE_CUDA_ARCHITECTURES=90 \
  -DFOCUSDVR_DICOM=OFF -DFOCUSDVR_KIOSK=OFF -DFOCUSDVR_INPUT=OFF -DFOCUSDVR_STUDY=OFF -DFOCUSDVR_TESTS=ON \
  -DFOCUSDVR_HEADERS_DIR="$root/.deps/include" -DCMAKE_PREFIX_PATH="$root/.deps" \
  -DFOCUSDVR_GTEST_SOURCE_DIR="$root/.deps/googletest" -DFOCUSDVR_SHARED_DATA="$root/.device-data" > "$OUT/configure.log" 2>&1 \
  || { tail -40 "$OUT/configure.log"; exit 1; }
time cmake --build build-dev --target test_gpu_agreement test_renderer focusdvr-render focusdvr-bench -j16 > "$OUT/build.log" 2>&1 \
  || { grep -E "error|Error" "$OUT/build.log" | head -40; tail -20 "$OUT/build.log"; exit 1; }
echo "== CPU vs CUDA"
./build-dev/tests/kernels/test_gpu_agreement 2>&1 | grep -vE '^\[ *(RUN|OK) '
echo "== renderer suite on this machine's CPU"
./build-dev/tests/kernels/test_renderer 2>&1 | tail -3
echo "== bench"
for extra in "$@"; do echo "extra: $extra"; done
./build-dev/app/bench/focusdvr-bench --data "$root/.device-data" "$@" --out "$OUT/bench" 2>&1 | tail -60
tar -C "$OUT" -czf "$OUT/bench.tgz" bench 2>/dev/null && rm -rf "$OUT/bench"
