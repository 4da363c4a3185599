#!/usr/bin/env bash
# Builds the libFuzzer harnesses (tests/fuzz) with clang, ASan and UBSan into build-fuzz, builds their seed
# corpora from the repo's configs and fixtures and from the shared scans (../shared/data, when present; only
# small pieces of them, and only inside build-fuzz), then runs every harness for SECONDS, one after the other.
# Prints a summary table and writes it to results/fuzz-<date>.md.
#   scripts/hardening/fuzz.sh [SECONDS_PER_HARNESS] [HARNESS...]     (default 60 s, every harness)
# Environment: FUZZ_BUILD_DIR (default build-fuzz), JOBS (build parallelism, default nproc),
#   FUZZ_REPORT (report path; default results/fuzz-<date>.md; "-" for none).
# Crash inputs land in build-fuzz/artifacts/<harness>/; a minimized copy belongs in
# tests/fuzz/regressions/<harness>/ with the fix (see tests/fuzz/README.md).
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds=${1:-60}
shift || true
dir=${FUZZ_BUILD_DIR:-build-fuzz}
jobs=${JOBS:-$(nproc)}
shared=../shared/data
date_tag=$(date +%Y-%m-%d)
report=${FUZZ_REPORT:-results/fuzz-$date_tag.md}

# -fsanitize=fuzzer-no-link gives every library coverage feedback; FOCUSDVR_SANITIZE adds ASan + UBSan.
# CUDA and the kiosk's window/KMS displays are off: the harnesses need none of them.
CC=clang CXX=clang++ cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_C_FLAGS="-fsanitize=fuzzer-no-link" -DCMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link" \
  -DCMAKE_CXX_FLAGS_RELEASE="-O1 -g1 -DNDEBUG" -DCMAKE_C_FLAGS_RELEASE="-O1 -g1 -DNDEBUG" \
  -DFOCUSDVR_FUZZ=ON -DFOCUSDVR_SANITIZE=ON -DFOCUSDVR_CUDA=OFF -DFOCUSDVR_WINDOW=OFF -DFOCUSDVR_KMS=OFF \
  -DFOCUSDVR_TESTS=ON >/dev/null
targets=(fuzzers)
if grep -qx dicom_series "$dir/tests/fuzz/fuzzers.txt"; then targets+=(make_dicom_seed); fi
cmake --build "$dir" -j"$jobs" --target "${targets[@]}"

mapfile -t all < "$dir/tests/fuzz/fuzzers.txt"
if [ $# -gt 0 ]; then names=("$@"); else names=("${all[@]}"); fi

# --- seed corpora -----------------------------------------------------------------------------------------
corpus=$dir/corpus
add() {  # add HARNESS FILE...: copies files that exist into the harness's corpus
  local h=$1; shift
  mkdir -p "$corpus/$h"
  for f in "$@"; do [ -f "$f" ] && cp "$f" "$corpus/$h/"; done
  return 0
}
hex_to_file() {  # hex_to_file "05 01 ..." FILE
  local hex bytes=""
  for hex in $1; do bytes+="\\x$hex"; done
  printf "%b" "$bytes" >"$2"
}
for h in "${all[@]}"; do
  mkdir -p "$corpus/$h"
  add "$h" tests/fuzz/seeds/"$h"/* tests/fuzz/regressions/"$h"/*
done
add scene config/scenes/*.toml app/bench/scenes/*.toml config/presets/*.toml
for s in config/scenes/*.toml; do
  { cat "$s"; printf '%%%%\ncamera.distance=450\neffects.dof=stochastic\ntf.blur.lumen=8\nvolume.source="x.nii"\n'; } \
    >"$corpus/scene_overrides/$(basename "$s").txt"
done
printf '[camera]\nyaw = 10.0\n%%%%\nlens.aperture_mm=30\ncamera.yaw=-5\n' >"$corpus/scene_overrides/small.txt"
add kiosk_config config/kiosk/*.toml
add study_file config/studies/*.toml
add bindings config/bindings/*.toml
add hid_recording tests/input/fixtures/*.hid
add evemu_recording tests/input/fixtures/*.evemu
add gpio_recording tests/input/fixtures/*.edges
n=0
for f in tests/input/fixtures/*.hid; do  # the recorded descriptors: "R: <length> <hex bytes>"
  while read -r line; do
    hex_to_file "$(echo "$line" | cut -d' ' -f3-)" "$corpus/report_descriptor/fixture$n.bin"; n=$((n + 1))
  done < <(grep '^R: ' "$f")
done
# Shared scans: the NIfTI header plus the first KB of voxels (the loader then reports truncation, and the
# fuzzer finds the dimensions that make the rest fit), and one DICOM slice cropped small.
for f in "$shared"/nifti/*.nii.gz; do
  [ -f "$f" ] || continue
  b=$(basename "$f" .nii.gz)
  gzip -dc "$f" 2>/dev/null | head -c 1376 >"$corpus/nifti/$b.nii" || true
  { printf '\0'; cat "$corpus/nifti/$b.nii"; } >"$corpus/nifti_gz/$b.bin"
done
first_slice=$(ls "$shared"/dicom/*/*.dcm 2>/dev/null | head -1 || true)
if [ -n "$first_slice" ] && [ -x "$dir/tests/fuzz/make_dicom_seed" ]; then
  "$dir/tests/fuzz/make_dicom_seed" "$first_slice" "$corpus/dicom_series" 24 >/dev/null
fi

# --- runs -------------------------------------------------------------------------------------------------
rows=()
total_crashes=0
for h in "${names[@]}"; do
  bin=$dir/tests/fuzz/fuzz_$h
  [ -x "$bin" ] || { echo "no harness $h (built: ${all[*]})" >&2; exit 2; }
  art=$dir/artifacts/$h
  mkdir -p "$art"
  log=$dir/logs/$h.log
  mkdir -p "$(dirname "$log")"
  before=$(find "$art" -type f | wc -l)
  echo "== $h: $seconds s"
  # Fork mode with -ignore_*: a crash is saved and the run goes on, so one bug does not end the budget.
  start=$(date +%s)
  touch "$dir/logs/$h.start"
  # The harnesses' scratch files go to a private TMPDIR, removed afterwards (a crashed job leaves its own).
  scratch=$dir/tmp/$h
  mkdir -p "$scratch"
  # dicom_series: GDCM runs in a child with its own time limit per file (4 s in the harness), up to 4 files.
  timeout=10
  [ "$h" = dicom_series ] && timeout=30
  TMPDIR=$scratch /usr/bin/time -f "%U %S" -o "$dir/logs/$h.time" \
    "$bin" -fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1 \
    -print_funcs=0 -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=$timeout -artifact_prefix="$art/" \
    "$corpus/$h" >"$log" 2>&1 || true
  wall=$(( $(date +%s) - start ))
  rm -rf "$scratch"
  cpu=$(awk '{printf "%.0f", $1 + $2}' "$dir/logs/$h.time" 2>/dev/null || echo "$wall")
  execs=$(grep -oE '^#[0-9]+' "$log" | tail -1 | tr -d '#' || true)
  cov=$(grep -oE 'cov: [0-9]+' "$log" | tail -1 | cut -d' ' -f2 || true)
  crashes=$(( $(find "$art" -type f | wc -l) - before ))
  total_crashes=$((total_crashes + crashes))
  found=$(find "$art" -type f -newer "$dir/logs/$h.start" -printf '%f ' | head -c 300)
  rows+=("| $h | $wall | $cpu | ${execs:-0} | ${cov:-?} | $(ls "$corpus/$h" | wc -l) | $crashes | ${found:-} |")
  echo "   $wall s, ${execs:-0} executions, coverage ${cov:-?}, $crashes new crash input(s)"
done

table=$(
  echo "| harness | wall s | CPU s | executions | coverage (edges) | corpus files | new crash inputs | artifacts |"
  echo "|---|---|---|---|---|---|---|---|"
  printf '%s\n' "${rows[@]}"
)
echo
echo "$table"
if [ "$report" != "-" ]; then
  mkdir -p "$(dirname "$report")"
  {
    echo "# Fuzzing run, $date_tag"
    echo
    echo "\`scripts/hardening/fuzz.sh $seconds\` on $(nproc) cores ($(clang --version | head -1)), ASan + UBSan,"
    echo "libFuzzer fork mode (1 job), \`-rss_limit_mb=2048 -timeout=10\` (30 for dicom_series). Harnesses ran one after the other."
    echo "Commit: $(git rev-parse --short HEAD 2>/dev/null || echo unknown)."
    echo
    echo "$table"
    echo
    echo "Crash inputs are in \`$dir/artifacts/<harness>/\`; fixed ones are kept as tests/fuzz/regressions/."
  } >"$report"
  echo "report: $report"
fi
[ "$total_crashes" -eq 0 ]
