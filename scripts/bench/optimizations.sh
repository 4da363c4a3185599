#!/usr/bin/env bash
# The gain of each "leave out what the scene doesn't need" measure, per scene: empty-space skipping (with the
# crop to the TF-visible box, which rides on it), early ray termination, and the gradient work that only shading
# needs. Each row is focusdvr-bench's median for one setting, all in one run on one machine.
#   scripts/bench/optimizations.sh BENCH_BINARY BACKEND SIZE [extra bench args...]
#   e.g. scripts/bench/optimizations.sh build/app/bench/focusdvr-bench cpu 512x512 --cpu-window 128x128
set -uo pipefail
bench=$1 backend=$2 size=$3
shift 3
scenes=${SCENES:-phantom-thesis,ct-angio-avm,engine,bonsai}
run() {  # label method sets...
  local label=$1 method=$2
  shift 2
  local sets=()
  for s in "$@"; do sets+=(--set "$s"); done
  "$bench" --backends "$backend" --methods "$method" --scenes "$scenes" --sizes "$size" --repeats 5 "${sets[@]}" \
    --out "$(mktemp -d)" "${EXTRA[@]}" 2>&1 | grep -E ": $method [0-9.]+ ms$" | sed "s/^/$label | /"
}
EXTRA=("$@")
echo "| setting | scene backend size: method ms |"
run "full focus, all on" full-focus
run "full focus, no empty-space skipping" full-focus quality.empty_space_skipping=false
run "full focus, no early termination" full-focus quality.early_termination=1.0
run "full focus, shading on (gradients)" full-focus effects.shading=true
run "DoF, all on" stochastic
run "DoF, no empty-space skipping" stochastic quality.empty_space_skipping=false
