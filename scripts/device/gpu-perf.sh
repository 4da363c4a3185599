#!/usr/bin/env bash
# One device-machine call for the GPU performance report: build the bench and the GPU tests with CUDA (sm_90),
# check CPU against CUDA, then run the benches the report needs in one sitting on one GPU, most important first,
# each stopped at a deadline so a short lease still brings back whatever finished:
#   micro/      the two 1080p frame-time targets on the whole GPU and on 16 SMs (a CUDA green context, the
#               embedded proxy), with the texture microbench (u8, u16, f32 at 256^3 and 512^3) in the same process
#   rocking/    the kiosk's rocking cache, K = 16 converged poses at 1080p: time per pose, GPU memory measured
#   skip-off/   scenes x {full focus, stochastic, stochastic-coherent, prefiltered, full kernel}, skipping off (the thesis's
#               comparison), 512^2 and 1080p
#   skip-on/    the same with empty-space skipping on, plus the full pipeline and the 512^3 phantom
#   n30/        n = 30 everywhere (focus before the volume, aperture 300 mm): stochastic against the full kernel,
#               skipping off (n30-skip/: on); and n-thesis-A/: the thesis scene at apertures A = 40 (its own)
#               to 300 mm, skipping off, each with the full kernel's mean n^2 (thesis scene: about 535)
#   tilt/       error against time for a tilted plane of focus: the oblique-vessel scene (its plane from "focus
#               along"), and tilt-avm/: ct-angio-avm with the plane tilted 20 / -15 degrees
#   progressive/ error against time of every method, k = 1..16 frames (the curves side by side)
#   baseline-*/ with BASE_SRC set (a source tree of an earlier commit): that code's bench on the micro (whole GPU
#               and 16 SMs), skip-off and skip-on cells, last, on the same GPU
# Usage (source tree in SRC, default .; scans in DATA, default .device-data; header-only deps in .deps):
#   SRC=. bash scripts/device/gpu-perf.sh [lease|full]
# lease (default): the list above within DEADLINE_S seconds (default 560) of the start, build included;
# ratios: only the n = 30 and thesis-blur steps, the prefiltered strides against one read a step
#   (prefilter-stride16/, prefilter-stride1/), and the baseline's n = 30 with BASE_SRC;
# full: the same with 5 repeats and no deadline (for a call that has the whole 10 minutes to spare after a build).
# Everything lands in $OUT (8 files at most): perf.log, build.log, registers.txt and reports.tgz, which is
# re-packed after every step (the plots and report.md/json of each).
set -uo pipefail
. "$(dirname "$0")/common.sh"
device_begin perf
src=${SRC:-.}
build=${BUILD:-build-gpu}
mode=${1:-lease}
deadline=$((t0 + ${DEADLINE_S:-560}))
[ "$mode" = full ] && deadline=$((t0 + 100000))
reps=3
[ "$mode" = full ] && reps=5
left() { echo $((deadline - $(date +%s))); }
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
cmake --build "$build" --target focusdvr-bench test_gpu_agreement -j"$(nproc)" >"$OUT/build.log" 2>&1 \
  || { grep -E "error" "$OUT/build.log" | head -40; exit 1; }
# Registers per ray-cast variant (ptxas -v): occupancy is what hides the texture latency.
grep -E "Compiling entry|Used [0-9]+ registers" "$OUT/build.log" \
  | sed -E 's/.*Compiling entry function .([A-Za-z0-9_]+).*/\1/; s/.*Used ([0-9]+) registers.*/\1 registers/' \
  | paste - - | sort -u > "$OUT/registers.txt"

# The baseline (BASE_SRC: a source tree of an earlier commit) builds beside it, for a same-run before/after.
base_src=${BASE_SRC:-}
base_build=build-base-$(basename "${base_src:-none}")  # one build folder per baseline tree
if [ -n "$base_src" ] && [ -d "$base_src" ]; then
  (cmake -S "$base_src" -B "$base_build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DFOCUSDVR_CUDA=ON -DCMAKE_CUDA_ARCHITECTURES=90 \
     -DFOCUSDVR_DICOM=OFF -DFOCUSDVR_KIOSK=OFF -DFOCUSDVR_INPUT=OFF -DFOCUSDVR_STUDY=OFF -DFOCUSDVR_TESTS=OFF \
     -DFOCUSDVR_HEADERS_DIR="$root/.deps/include" -DCMAKE_PREFIX_PATH="$root/.deps" >/tmp/gpu-perf-base-configure.log 2>&1 &&
   cmake --build "$base_build" --target focusdvr-bench -j"$(nproc)" >/tmp/gpu-perf-build-base.log 2>&1) &
  base_pid=$!
fi

step "CPU vs CUDA"
timeout 180 "$build/tests/kernels/test_gpu_agreement" 2>&1 | grep -vE '^\[ *(RUN|OK) '

bench_bin="$build/app/bench/focusdvr-bench"
rep=$OUT/reports
mkdir -p "$rep"
# bench NAME ARGS...: one bench run into reports/NAME, stopped 10 s before the deadline, then everything re-packed.
bench() {
  local name=$1 l
  shift
  l=$(left)
  if [ "$l" -lt 30 ]; then echo "== skipped $name: $l s left"; return; fi
  step "$name ($l s left)"
  timeout $((l - 10)) "$bench_bin" --data "$data" --repeats "$reps" --out "$rep/$name" "$@" 2>&1 \
    | grep -vE "^(scene|rocking) "
  tar -C "$rep" -czf "$OUT/reports.tgz" .
  [ -f "$rep/$name/report.md" ] && sed -n '/## The thesis/,$p' "$rep/$name/report.md" | grep -E "^\| [a-z]" | cut -c1-220
  [ -f "$rep/$name/rocking.json" ] && grep -vE '^ +[0-9.]+,?$' "$rep/$name/rocking.json"
  return 0
}
dof=full-focus,stochastic,stochastic-coherent,prefiltered,full-kernel
if [ "$mode" != ratios ]; then
bench micro --backends cuda,cuda-sm16 --scenes ct-angio-avm,phantom-large --sizes 1920x1080 \
  --methods full-focus,stochastic,full-pipeline --texture-ceiling 256,512
bench rocking --backends cuda,cuda-sm16 --scenes ct-angio-avm --sizes 1920x1080 --rocking 16
bench skip-off --backends cuda --scenes phantom-thesis,ct-angio-avm --sizes 512x512,1920x1080 --methods "$dof" \
  --texture-ceiling none --set quality.empty_space_skipping=false
bench skip-on --backends cuda --scenes phantom-thesis,ct-angio-avm,phantom-large --sizes 512x512,1920x1080 \
  --methods "$dof,full-pipeline" --texture-ceiling none
fi
# n = 30 everywhere: the focus 50 mm in front of the camera, far before the volume, and a 300 mm aperture put every
# sample at n_max (the report's n at the near and far corners says so); skipping off as in the thesis, then on.
n30=(--sizes 512x512 --methods stochastic,full-kernel --set lens.aperture_mm=300 --set lens.focus_mm=50)
bench n30 --backends cuda --scenes phantom-thesis,ct-angio-avm "${n30[@]}" --texture-ceiling none \
  --set quality.empty_space_skipping=false
bench n30-skip --backends cuda --scenes phantom-thesis,ct-angio-avm "${n30[@]}" --texture-ceiling none
# The thesis scene at growing apertures, skipping off: full-kernel points per step (the mean n^2 of its work)
# against the thesis's about 535, with the DoF share and the speed-up at each.
for a in 40 120 200 300; do
  bench "n-thesis-$a" --backends cuda --scenes phantom-thesis --sizes 512x512 --methods full-focus,stochastic,full-kernel \
    --texture-ceiling none --set quality.empty_space_skipping=false --set lens.aperture_mm=$a
done
# The prefiltered estimator's strides against one read a step (quality.prefilter_stride = 1), skipping off, in
# the ratios call (the first call's list fills its lease).
if [ "$mode" = ratios ]; then
  for st in 16 1; do
    bench "prefilter-stride$st" --backends cuda --scenes phantom-thesis,ct-angio-avm --sizes 512x512 \
      --methods full-focus,stochastic,prefiltered,full-kernel --texture-ceiling none \
      --set quality.empty_space_skipping=false --set quality.prefilter_stride=$st
  done
fi
if [ "$mode" != ratios ]; then
tilted=full-focus,stochastic,progressive-stochastic,full-kernel
bench tilt --backends cuda --scenes oblique-vessel-tilted --sizes 512x512 --methods "$tilted" --progressive 2,4,8,16 \
  --texture-ceiling none
bench tilt-avm --backends cuda --scenes ct-angio-avm --sizes 512x512 --methods "$tilted" --progressive 2,4,8,16 \
  --texture-ceiling none --set lens.tilt_x_deg=20 --set lens.tilt_y_deg=-15
bench progressive --backends cuda --scenes phantom-thesis,ct-angio-avm --sizes 512x512 \
  --methods "full-focus,stochastic,random,stochastic-no-reflection,stochastic-coherent,prefiltered,progressive-stochastic,progressive-stochastic-coherent,full-kernel" \
  --progressive 1,2,4,8,16 --texture-ceiling none
fi
if [ -n "${base_pid:-}" ]; then
  # The same bench cells with the baseline's bench, after this code's, on the same GPU in the same sitting.
  if wait "$base_pid" && [ -x "$base_build"/app/bench/focusdvr-bench ]; then
    bench_bin="$base_build"/app/bench/focusdvr-bench
    [ "$mode" = ratios ] && bench baseline-n30 --backends cuda --scenes phantom-thesis,ct-angio-avm "${n30[@]}" \
      --set quality.empty_space_skipping=false
    [ "$mode" != ratios ] && bench baseline-micro --backends cuda,cuda-sm16 --scenes ct-angio-avm,phantom-large \
      --sizes 1920x1080 --methods full-focus,stochastic,full-pipeline --texture-ceiling none
    [ "$mode" != ratios ] && bench baseline-skip-off --backends cuda --scenes phantom-thesis,ct-angio-avm --sizes 512x512,1920x1080 \
      --methods full-focus,stochastic,full-kernel --set quality.empty_space_skipping=false
    [ "$mode" != ratios ] && bench baseline-skip-on --backends cuda --scenes phantom-thesis,ct-angio-avm,phantom-large --sizes 512x512,1920x1080 \
      --methods full-focus,stochastic,full-pipeline
  else
    echo "baseline build failed:"; grep -E "error" /tmp/gpu-perf-base-configure.log /tmp/gpu-perf-build-base.log | head
  fi
fi
rm -rf "$rep"
echo "done in $(($(date +%s) - t0)) s"
