#!/usr/bin/env bash
# One device call: does fitting the ray-cast kernels to more resident blocks per SM (fewer registers, more warps to
# hide the texture latency) make the frames faster, and how does this tree compare with an earlier one? Builds the
# bench once per entry of CAPS (FOCUSDVR_CUDA_MIN_BLOCKS: "default" = no cap, else 8, 10, ... blocks of 128 threads;
# nvcc ignores -maxrregcount for kernels with launch bounds, so this is the cap), plus BASE_SRC's bench when set,
# checks CPU against CUDA for each cap, then runs the same cells with each build, interleaved over ROUNDS rounds.
# Carry .deps and .device-data (and BASE_SRC's folder). Results: $OUT/regcap.log and $OUT/regcap.tgz.
# CAPS (default "default 8 10"), ROUNDS (default 2), SIZES (default 1920x1080,512x512).
set -uo pipefail
. "$(dirname "$0")/common.sh"
device_begin regcap
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader
caps=${CAPS:-"default 8 10"}
sizes=${SIZES:-1920x1080,512x512}
base_src=${BASE_SRC:-}
configure() {  # configure SRC BUILD TESTS MIN_BLOCKS
  cmake -S "$1" -B "$2" -G Ninja -DCMAKE_BUILD_TYPE=Release -DFOCUSDVR_CUDA=ON -DCMAKE_CUDA_ARCHITECTURES=90 \
    -DFOCUSDVR_DICOM=OFF -DFOCUSDVR_KIOSK=OFF -DFOCUSDVR_INPUT=OFF -DFOCUSDVR_STUDY=OFF -DFOCUSDVR_TESTS="$3" \
    -DFOCUSDVR_CUDA_MIN_BLOCKS="$4" -DCMAKE_CUDA_FLAGS="-Xptxas=-v" -DFOCUSDVR_HEADERS_DIR="$root/.deps/include" \
    -DCMAKE_PREFIX_PATH="$root/.deps" -DFOCUSDVR_GTEST_SOURCE_DIR="$root/.deps/googletest" \
    -DFOCUSDVR_SHARED_DATA="$data" >/dev/null 2>&1
}
pids=()
builds=""
for cap in $caps; do
  mb=$cap
  [ "$cap" = default ] && mb=""
  (configure . "build-cap-$cap" ON "$mb" &&
   cmake --build "build-cap-$cap" --target focusdvr-bench test_gpu_agreement -j16 >"/tmp/build-cap-$cap.log" 2>&1 ||
   echo "build $cap failed") &
  pids+=($!)
  builds="$builds cap-$cap"
done
if [ -n "$base_src" ] && [ -d "$base_src" ]; then
  (configure "$base_src" build-cap-base OFF "" &&
   cmake --build build-cap-base --target focusdvr-bench -j16 >/tmp/build-cap-base.log 2>&1 || echo "build base failed") &
  pids+=($!)
  builds="$builds cap-base"
fi
# Only the builds: a bare `wait` would also wait for the tee of the log's process substitution, i.e. forever.
wait "${pids[@]}"
echo "built in $(($(date +%s) - t0)) s"
for cap in $caps; do
  echo "== cap $cap: registers / spill stores of the ray-cast variants"
  grep -E "Compiling entry|Used [0-9]+ registers|spill stores" "/tmp/build-cap-$cap.log" \
    | grep -A2 "raycast_kernel" | grep -oE "KernelSamplingE[0-9]E(Lb[01]E)+|[0-9]+ bytes spill stores|Used [0-9]+ registers" \
    | paste - - - | sort -u | head -40
  timeout 240 "build-cap-$cap/tests/kernels/test_gpu_agreement" 2>&1 | grep -E "PASSED|FAILED" | head -8
done
for round in $(seq 1 "${ROUNDS:-2}"); do
  for b in $builds; do
    echo "== round $round, $b"
    timeout 200 "build-$b/app/bench/focusdvr-bench" --data "$data" --backends cuda --scenes phantom-thesis,ct-angio-avm,phantom-large \
      --sizes "$sizes" --methods full-focus,stochastic,full-pipeline --texture-ceiling none --repeats 5 --quiet \
      --set quality.empty_space_skipping=false --out "$OUT/r$round-$b-skipoff" >/dev/null 2>&1
    timeout 200 "build-$b/app/bench/focusdvr-bench" --data "$data" --backends cuda --scenes phantom-thesis,ct-angio-avm,phantom-large \
      --sizes "$sizes" --methods full-focus,stochastic,full-pipeline --texture-ceiling none --repeats 5 --quiet \
      --out "$OUT/r$round-$b-skipon" >/dev/null 2>&1
    for sk in skipoff skipon; do
      echo "-- $sk"
      grep -E "^\| [a-z]" "$OUT/r$round-$b-$sk/report.md" | grep -E "full-focus|stochastic|full-pipeline" | cut -d'|' -f2,4,6,9 | head -24
    done
  done
done
tar -C "$OUT" -czf "$OUT/regcap.tgz" $(cd "$OUT" && ls -d r*-*) && rm -rf "$OUT"/r*-*
echo "done in $(($(date +%s) - t0)) s"
