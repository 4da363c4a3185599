#!/usr/bin/env bash
# One device-machine call: build focusdvr-bench with the CUDA backend only (no display, input, DICOM, study or
# tests), run the GPU matrix and put the report under $OUT as one tarball (the device returns at most 8 files).
#
# The device machine is bare: run scripts/device/gather-deps.sh here first and carry .deps (header-only
# libraries, niftilib) and .device-data (the shared scans). Example:
#   run: bash scripts/bench/device-bench.sh            carry: [".deps", ".device-data"]
# Extra arguments go to focusdvr-bench (e.g. --scenes engine,bonsai --sizes 512x512 to cut the matrix).
# BENCH_TIME_LIMIT (seconds, default 480) stops the bench before the device call's 600 s limit; whatever was
# measured until then is lost, so cut the matrix rather than rely on it.
set -uo pipefail
OUT=${OUT:-out-device}
root=$(pwd)
stamp=$(date -u +%Y-%m-%d)
report="$OUT/gpu-$stamp"
mkdir -p "$report"
log="$report/device-bench.log"
exec > >(tee "$log") 2>&1

echo "== machine"
date -u
nvidia-smi --query-gpu=name,driver_version,memory.total,clocks.max.sm --format=csv
grep -m1 "model name" /proc/cpuinfo
nproc
git rev-parse HEAD 2>/dev/null && git status --short | head -20

deps=()
if [ -d "$root/.deps/include" ]; then
  deps=(-DFOCUSDVR_HEADERS_DIR="$root/.deps/include" -DCMAKE_PREFIX_PATH="$root/.deps")
fi
data="$root/.device-data"
[ -d "$data" ] || data="$root/../shared/data"

echo "== build"
cmake -S . -B build-device-bench -G Ninja -DCMAKE_BUILD_TYPE=Release -DFOCUSDVR_CUDA=ON \
  -DCMAKE_CUDA_ARCHITECTURES=90 -DFOCUSDVR_DICOM=OFF -DFOCUSDVR_KIOSK=OFF -DFOCUSDVR_INPUT=OFF \
  -DFOCUSDVR_STUDY=OFF -DFOCUSDVR_TESTS=OFF "${deps[@]}" > "$report/configure.log" 2>&1 \
  || { tail -40 "$report/configure.log"; tar -C "$OUT" -czf "$OUT/gpu-bench.tgz" "gpu-$stamp"; exit 1; }
cmake --build build-device-bench --target focusdvr-bench -j"$(nproc)" > "$report/build.log" 2>&1 \
  || { grep -E "error|Error" "$report/build.log" | head -40; tar -C "$OUT" -czf "$OUT/gpu-bench.tgz" "gpu-$stamp"; exit 1; }

echo "== bench (GPU matrix: every scene, method and size; full images, no window)"
timeout "${BENCH_TIME_LIMIT:-480}" ./build-device-bench/app/bench/focusdvr-bench --data "$data" --backends cuda \
  --sizes 512x512,1920x1080 --repeats 5 --progressive 1,2,4,8,16 --variant-overhead "$@" --out "$report"
echo "focusdvr-bench exit code $?"
[ -f "$report/report.md" ] && cat "$report/report.md"

# One file back: the whole report folder.
tar -C "$OUT" -czf "$OUT/gpu-bench.tgz" "gpu-$stamp" && rm -rf "$report"
ls -la "$OUT"
