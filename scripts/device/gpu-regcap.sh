#!/usr/bin/env bash
# One device call: does capping the registers of the ray-cast kernels (more warps per SM to hide the texture
# latency) make the DoF frames faster? Builds the bench three times (nvcc default, -maxrregcount=64, =48), checks
# CPU against CUDA for each cap, then runs the same 1080p cells on the whole GPU and on 16 SMs with each build,
# interleaved over two rounds. Carry .deps and .device-data. Results: $OUT/regcap.log and $OUT/regcap.tgz.
# CAPS sets the builds (default: "default 64 48").
set -uo pipefail
OUT=${OUT:-out-regcap}
mkdir -p "$OUT"
exec > >(tee "$OUT/regcap.log") 2>&1
root=$(pwd)
data=$root/.device-data
t0=$(date +%s)
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader
caps=${CAPS:-"default 64 48"}
pids=()
for cap in $caps; do
  flags="-Xptxas=-v"
  [ "$cap" != default ] && flags="$flags -maxrregcount=$cap"
  (cmake -S . -B "build-cap-$cap" -G Ninja -DCMAKE_BUILD_TYPE=Release -DFOCUSDVR_CUDA=ON -DCMAKE_CUDA_ARCHITECTURES=90 \
     -DFOCUSDVR_DICOM=OFF -DFOCUSDVR_KIOSK=OFF -DFOCUSDVR_INPUT=OFF -DFOCUSDVR_STUDY=OFF -DFOCUSDVR_TESTS=ON \
     -DCMAKE_CUDA_FLAGS="$flags" -DFOCUSDVR_HEADERS_DIR="$root/.deps/include" -DCMAKE_PREFIX_PATH="$root/.deps" \
     -DFOCUSDVR_GTEST_SOURCE_DIR="$root/.deps/googletest" -DFOCUSDVR_SHARED_DATA="$data" >/dev/null 2>&1 &&
   cmake --build "build-cap-$cap" --target focusdvr-bench test_gpu_agreement -j16 >"/tmp/build-cap-$cap.log" 2>&1 ||
   echo "build $cap failed") &
  pids+=($!)
done
# Only the builds: a bare `wait` would also wait for the tee of the log's process substitution, i.e. forever.
wait "${pids[@]}"
echo "built in $(($(date +%s) - t0)) s"
for cap in $caps; do
  echo "== cap $cap: registers / spills of the DoF variants"
  grep -E "Used [0-9]+ registers" "/tmp/build-cap-$cap.log" | grep -oE "Used [0-9]+ registers" | sort | uniq -c | tr '\n' ';'
  echo; grep -oE "[0-9]+ bytes spill stores" "/tmp/build-cap-$cap.log" | sort -n | uniq -c | tail -3 | tr '\n' ';'; echo
  [ "$cap" != default ] && "build-cap-$cap/tests/kernels/test_gpu_agreement" 2>&1 | grep -E "PASSED|FAILED" | head -3
done
for round in 1 2; do
  for cap in $caps; do
    echo "== round $round, cap $cap"
    "build-cap-$cap/app/bench/focusdvr-bench" --data "$data" --backends cuda,cuda-sm16 --scenes ct-angio-avm,phantom-large \
      --sizes 1920x1080 --methods full-focus,stochastic,full-pipeline --texture-ceiling none --repeats 5 --quiet \
      --out "$OUT/r$round-$cap" >/dev/null 2>&1
    grep -E "^\| [a-z]" "$OUT/r$round-$cap/report.md" | grep -E "full-focus|stochastic|full-pipeline" | cut -d'|' -f2,3,6,9 | head -12
  done
done
tar -C "$OUT" -czf "$OUT/regcap.tgz" $(cd "$OUT" && ls -d r*-*) && rm -rf "$OUT"/r*-*
echo "done in $(($(date +%s) - t0)) s"
