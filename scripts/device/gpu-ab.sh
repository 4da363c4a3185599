#!/usr/bin/env bash
# One device call: the same bench cells with the benches of several source trees, built side by side and run in
# interleaved rounds on one GPU, for an A/B that no single tree's bench can make (two settings of a compile-time
# constant, a tree against an earlier one). TREES names the source folders (each a `git archive` of the source
# folders, or . for the working tree); BENCH_ARGS the bench's arguments after --data/--out (scenes, sizes,
# methods, backends); ROUNDS (default 2) how many times each tree's bench runs them, A B A B.
# Carry .deps, .device-data and the trees. Results: $OUT/ab.log (the bench's lines, tree by tree and round by round)
# and $OUT/ab.tgz (every report).
#   TREES=".shape-16x8 .shape-8x16" BENCH_ARGS="--backends cuda --scenes ct-angio-avm --sizes 1280x720" \
#     bash scripts/device/gpu-ab.sh
set -uo pipefail
. "$(dirname "$0")/common.sh"
device_begin ab
mkdir -p "$OUT/r"
nvidia-smi --query-gpu=name,driver_version,clocks.max.sm --format=csv,noheader
read -r -a trees <<< "${TREES:?TREES: the source folders to compare}"
read -r -a args <<< "${BENCH_ARGS:?BENCH_ARGS: the bench cells}"
build_of() { echo "build-ab-$(basename "$(cd "$1" && pwd)")"; }  # one build folder per tree
pids=()
for t in "${trees[@]}"; do
  b=$(build_of "$t")
  (cmake -S "$t" -B "$b" -G Ninja -DCMAKE_BUILD_TYPE=Release -DFOCUSDVR_CUDA=ON -DCMAKE_CUDA_ARCHITECTURES=90 \
     -DFOCUSDVR_DICOM=OFF -DFOCUSDVR_KIOSK=OFF -DFOCUSDVR_INPUT=OFF -DFOCUSDVR_STUDY=OFF -DFOCUSDVR_TESTS=OFF \
     -DFOCUSDVR_HEADERS_DIR="$root/.deps/include" -DCMAKE_PREFIX_PATH="$root/.deps" >"/tmp/$b-configure.log" 2>&1 &&
   cmake --build "$b" --target focusdvr-bench -j16 >"/tmp/$b.log" 2>&1 || echo "build of $t failed") &
  pids+=($!)
done
# Only the builds: a bare `wait` would also wait for the tee of the log's process substitution, i.e. forever.
wait "${pids[@]}"
echo "built in $(($(date +%s) - t0)) s"
for round in $(seq 1 "${ROUNDS:-2}"); do
  for t in "${trees[@]}"; do
    b=$(build_of "$t")
    echo "== round $round, $t"
    timeout 240 "$b/app/bench/focusdvr-bench" --data "$data" --out "$OUT/r/$round-${b#build-ab-}" "${args[@]}" 2>&1 \
      | grep -E " ms$"
  done
done
tar -C "$OUT/r" -czf "$OUT/ab.tgz" . && rm -rf "$OUT/r"
echo "done in $(($(date +%s) - t0)) s"
