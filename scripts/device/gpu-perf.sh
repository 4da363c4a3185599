#!/usr/bin/env bash
# One device-machine call for the GPU performance report: build the bench and the GPU tests with CUDA (sm_90),
# check CPU against CUDA, then run every bench the report needs in one sitting on one GPU:
#   skip-on/     scenes x {full focus, stochastic, full kernel, full pipeline} x {512^2, 1080p}, empty-space
#                skipping on, with the texture microbench (u8, u16, f32 at 256^3 and 512^3) first
#   skip-off/    the same with skipping off in every method (the thesis's comparison)
#   n30/         n = 30 over the whole depth range (aperture 300 mm): stochastic against the full kernel
#   sm16/        the renderer on 16 SMs through a CUDA green context (the embedded proxy), 1080p
#   baseline/    with BASE_SRC set (a source tree of an earlier commit): that code's bench on the same cells
# Usage (source tree in SRC, default .; scans in DATA, default .device-data; header-only deps in .deps):
#   SRC=.gpu-tree bash .gpu-tree/scripts/device/gpu-perf.sh [full|quick|mini]
# (quick: 3 repeats, no CPU suite; mini: the smallest report naming every target, for a short device call;
#  micro: the CPU-vs-CUDA tests, the two 1080p frame-time targets, the ceiling, the proxy and the K = 16 rocking
#  cache)
# Everything lands in $OUT (8 files at most): perf.log, build.log, registers.txt and one tarball per report.
set -uo pipefail
OUT=${OUT:-out-perf}
mkdir -p "$OUT"
exec > >(tee "$OUT/perf.log") 2>&1
root=$(pwd)
src=${SRC:-.}
data=${DATA:-$root/.device-data}
build=${BUILD:-build-gpu}
mode=${1:-full}
t0=$(date +%s)
step() { echo; echo "== [$(($(date +%s) - t0)) s] $*"; }
step machine
date -u
nvidia-smi --query-gpu=name,driver_version,memory.total,clocks.max.sm,clocks.sm --format=csv
nproc
step build
cmake -S "$src" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DFOCUSDVR_CUDA=ON -DCMAKE_CUDA_ARCHITECTURES=90 \
  -DFOCUSDVR_DICOM=OFF -DFOCUSDVR_KIOSK=OFF -DFOCUSDVR_INPUT=OFF -DFOCUSDVR_STUDY=OFF -DFOCUSDVR_TESTS=ON \
  -DCMAKE_CUDA_FLAGS="-Xptxas=-v" \
  -DFOCUSDVR_HEADERS_DIR="$root/.deps/include" -DCMAKE_PREFIX_PATH="$root/.deps" \
  -DFOCUSDVR_GTEST_SOURCE_DIR="$root/.deps/googletest" -DFOCUSDVR_SHARED_DATA="$data" >/tmp/gpu-perf-configure.log 2>&1 \
  || { tail -40 /tmp/gpu-perf-configure.log; exit 1; }
targets="focusdvr-bench test_gpu_agreement"
[ "$mode" = full ] && targets="$targets test_renderer"
# shellcheck disable=SC2086
# The baseline (the code before these changes, BASE_SRC) builds beside it, for a same-run before/after.
base_src=${BASE_SRC:-}
if [ -n "$base_src" ] && [ -d "$base_src" ]; then
  (cmake -S "$base_src" -B build-base -G Ninja -DCMAKE_BUILD_TYPE=Release -DFOCUSDVR_CUDA=ON -DCMAKE_CUDA_ARCHITECTURES=90 \
     -DFOCUSDVR_DICOM=OFF -DFOCUSDVR_KIOSK=OFF -DFOCUSDVR_INPUT=OFF -DFOCUSDVR_STUDY=OFF -DFOCUSDVR_TESTS=OFF \
     -DFOCUSDVR_HEADERS_DIR="$root/.deps/include" -DCMAKE_PREFIX_PATH="$root/.deps" >/dev/null 2>&1 &&
   cmake --build build-base --target focusdvr-bench -j4 >/tmp/gpu-perf-build-base.log 2>&1) &
  base_pid=$!
fi
cmake --build "$build" --target $targets -j"$(nproc)" >"$OUT/build.log" 2>&1 \
  || { grep -E "error" "$OUT/build.log" | head -40; exit 1; }
# Registers per ray-cast variant (ptxas -v): occupancy is what hides the texture latency.
grep -E "Compiling entry|Used [0-9]+ registers" "$OUT/build.log" \
  | sed -E 's/.*Compiling entry function .([A-Za-z0-9_]+).*/\1/; s/.*Used ([0-9]+) registers.*/\1 registers/' \
  | paste - - | sort -u > "$OUT/registers.txt"
step "CPU vs CUDA"
"$build/tests/kernels/test_gpu_agreement" 2>&1 | grep -vE '^\[ *(RUN|OK) '
bench="$build/app/bench/focusdvr-bench"
rep=$OUT/reports
mkdir -p "$rep"
scenes=phantom-thesis,ct-angio-avm,phantom-large
methods=full-focus,stochastic,stochastic-coherent,full-kernel,full-pipeline
reps=5
if [ "$mode" != full ]; then reps=3; fi
if [ "$mode" = micro ]; then
  # Minutes of device time only: the two frame-time targets, the ceiling and the proxy, nothing else.
  "$bench" --data "$data" --backends cuda,cuda-sm16 --scenes ct-angio-avm,phantom-large --sizes 1920x1080 \
    --methods full-focus,stochastic,full-pipeline --repeats 3 --texture-ceiling 256,512 --out "$rep/micro" 2>&1 \
    | grep -vE "^scene "
  step "micro: rocking cache, K = 16 at 1080p"
  "$bench" --data "$data" --backends cuda --scenes ct-angio-avm --sizes 1920x1080 --rocking 16 --out "$rep/micro/rocking" \
    2>&1 | grep -vE "^rocking .*pose"
  tar -C "$rep" -czf "$OUT/report-micro.tgz" micro
  grep -E "^\| [a-z]" "$rep/micro/report.md" | cut -c1-200
  cat "$rep/micro/rocking/rocking.json" | grep -vE '^ +[0-9.]+,?$'
  echo "done in $(($(date +%s) - t0)) s"
  exit 0
fi
if [ "$mode" = mini ]; then
  # The smallest report that still names every target: for a call with only a few minutes of device time.
  step "mini: skipping on, 1080p (+ texture ceiling)"
  "$bench" --data "$data" --backends cuda --scenes "$scenes" --sizes 1920x1080 --methods "$methods" --repeats 3 \
    --out "$rep/skip-on" 2>&1 | grep -vE "^scene "
  pack() { tar -C "$rep" -czf "$OUT/report-$1.tgz" "$1" && rm -rf "${rep:?}/$1/"*.png; }
  pack skip-on
  step "mini: 16 SMs"
  "$bench" --data "$data" --backends cuda-sm16 --scenes ct-angio-avm --sizes 1920x1080 \
    --methods full-focus,stochastic,full-pipeline --repeats 3 --texture-ceiling none --out "$rep/sm16" 2>&1 | grep -vE "^scene "
  pack sm16
  step "mini: skipping off, 512x512"
  "$bench" --data "$data" --backends cuda --scenes phantom-thesis,ct-angio-avm --sizes 512x512 \
    --methods full-focus,stochastic,stochastic-coherent,full-kernel --repeats 3 --texture-ceiling none \
    --set quality.empty_space_skipping=false --out "$rep/skip-off" 2>&1 | grep -vE "^scene "
  pack skip-off
  step "mini: n = 30 everywhere"
  "$bench" --data "$data" --backends cuda --scenes phantom-thesis --sizes 512x512 --methods stochastic,full-kernel \
    --repeats 3 --texture-ceiling none --set lens.aperture_mm=300 --out "$rep/n30" 2>&1 | grep -vE "^scene "
  pack n30
  for d in skip-on sm16 skip-off n30; do
    echo "--- $d"
    [ -f "$rep/$d/report.md" ] && sed -n '/## The thesis/,$p' "$rep/$d/report.md" | grep -E "^\| [a-z]" | cut -c1-220
  done
  echo "done in $(($(date +%s) - t0)) s"
  exit 0
fi
step "skipping on"
"$bench" --data "$data" --backends cuda --scenes "$scenes" --sizes 512x512,1920x1080 \
  --methods "$methods,progressive-stochastic,progressive-stochastic-coherent" --progressive 1,2,4,8 \
  --repeats $reps --out "$rep/skip-on" 2>&1 | grep -vE "^scene "
pack() { tar -C "$rep" -czf "$OUT/report-$1.tgz" "$1" && rm -rf "${rep:?}/$1/"*.png; }
pack skip-on
step "16 SMs (green context)"
"$bench" --data "$data" --backends cuda-sm16 --scenes ct-angio-avm,phantom-large --sizes 1920x1080 \
  --methods full-focus,stochastic,full-pipeline --repeats $reps --texture-ceiling none --out "$rep/sm16" 2>&1 | grep -vE "^scene "
pack sm16
if [ -n "${base_pid:-}" ]; then
  step "baseline (BASE_SRC) on the same GPU, same sitting"
  wait "$base_pid" && [ -x build-base/app/bench/focusdvr-bench ] && {
    build-base/app/bench/focusdvr-bench --data "$data" --backends cuda --scenes "$scenes" --sizes 512x512,1920x1080 \
      --methods full-focus,stochastic,full-pipeline --repeats $reps --out "$rep/baseline" 2>&1 | grep -vE "^scene "
    build-base/app/bench/focusdvr-bench --data "$data" --backends cuda --scenes phantom-thesis,ct-angio-avm \
      --sizes 512x512,1920x1080 --methods full-focus,stochastic --repeats $reps \
      --set quality.empty_space_skipping=false --out "$rep/baseline/skip-off" 2>&1 | grep -vE "^scene "
    pack baseline
  } || { echo "baseline build failed:"; grep -E "error" /tmp/gpu-perf-build-base.log | head; }
fi
step "n = 30 everywhere"
"$bench" --data "$data" --backends cuda --scenes phantom-thesis,ct-angio-avm --sizes 512x512 \
  --methods stochastic,full-kernel --repeats 3 --texture-ceiling none --set lens.aperture_mm=300 --out "$rep/n30" 2>&1 | grep -vE "^scene "
"$bench" --data "$data" --backends cuda --scenes phantom-thesis --sizes 512x512 --methods stochastic,full-kernel \
  --repeats 3 --texture-ceiling none --set lens.aperture_mm=120 --out "$rep/n30/aperture-120" 2>&1 | grep -vE "^scene "
pack n30
step "skipping off (every method)"
"$bench" --data "$data" --backends cuda --scenes "$scenes" --sizes 512x512,1920x1080 \
  --methods "$methods,random,stochastic-no-reflection" \
  --repeats 3 --texture-ceiling none --set quality.empty_space_skipping=false --out "$rep/skip-off" 2>&1 | grep -vE "^scene "
pack skip-off
if [ "$mode" = full ]; then
  step "renderer suite (CPU) on this machine"
  "$build/tests/kernels/test_renderer" 2>&1 | tail -3
fi
step "summary"
for d in skip-on sm16 baseline baseline/skip-off n30 n30/aperture-120 skip-off; do
  echo "--- $d"
  [ -f "$rep/$d/report.md" ] && sed -n '/## The thesis/,$p' "$rep/$d/report.md" | grep -E "^\| [a-z]" | cut -c1-220
done
rm -rf "$rep"
echo "done in $(($(date +%s) - t0)) s"
