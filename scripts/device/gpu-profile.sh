#!/usr/bin/env bash
# One device call: where does a DoF frame's time go? Builds the bench (sm_90, line info), then profiles one timed
# launch of the full-focus and of the stochastic DoF kernel (ct-angio-avm and phantom-thesis, 1080p and 512^2,
# skipping off: the thesis's comparison) with Nsight Compute: occupancy, warp stall reasons, issue slots and the
# per-instruction stall samples of the SASS (with the source line each comes from). The SASS of both kernels comes
# back too, so the loop can be read where there is no cuobjdump.
# With `fetch`: the fetch-only kernel (512^3 phantom, ct-angio-avm, 1080p) and the texture microbench's u16 march
# at 512^3 instead, for where the renderer's fetches fall short of the ceiling.
# Usage: SRC=. bash scripts/device/gpu-profile.sh [dof|fetch]   (carry .deps and .device-data).
# Results: $OUT/profile.log and $OUT/profile.tgz (ncu-*.txt details, ncu-*-source.csv, sass-*.txt, registers.txt).
set -uo pipefail
. "$(dirname "$0")/common.sh"
device_begin profile
mkdir -p "$OUT/p"
src=${SRC:-.}
build=${BUILD:-build-profile}
step() { echo; echo "== [$(($(date +%s) - t0)) s] $*"; }

step machine
nvidia-smi --query-gpu=name,driver_version,clocks.max.sm --format=csv,noheader
ncu --version | tail -1
step build
cmake -S "$src" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DFOCUSDVR_CUDA=ON -DCMAKE_CUDA_ARCHITECTURES=90 \
  -DFOCUSDVR_DICOM=OFF -DFOCUSDVR_KIOSK=OFF -DFOCUSDVR_INPUT=OFF -DFOCUSDVR_STUDY=OFF -DFOCUSDVR_TESTS=OFF \
  -DCMAKE_CUDA_FLAGS="-Xptxas=-v" -DFOCUSDVR_HEADERS_DIR="$root/.deps/include" -DCMAKE_PREFIX_PATH="$root/.deps" \
  >/tmp/profile-configure.log 2>&1 || { tail -30 /tmp/profile-configure.log; exit 1; }
cmake --build "$build" --target focusdvr-bench -j"$(nproc)" >/tmp/profile-build.log 2>&1 \
  || { grep -E "error" /tmp/profile-build.log | head -30; exit 1; }
grep -E "Compiling entry|Used [0-9]+ registers" /tmp/profile-build.log \
  | sed -E 's/.*Compiling entry function .([A-Za-z0-9_]+).*/\1/; s/.*Used ([0-9]+) registers.*/\1 registers/' \
  | paste - - | sort -u > "$OUT/p/registers.txt"
echo "built in $(($(date +%s) - t0)) s"

# The timed (non-counting) variants, by their mangled template arguments <K, Dof, Tfbb, Shade, CountStats>.
ff='KernelSamplingE0ELb0ELb0ELb0ELb0E'
st='KernelSamplingE1ELb1ELb0ELb0ELb0E'
lib=$(find "$build" -name 'libfocusdvr_cuda.a' | head -1)
step "SASS"
timeout 120 cuobjdump -sass "$lib" > /tmp/all.sass 2>/dev/null
for k in "$ff" "$st"; do
  awk -v k="$k" '/Function : /{p = index($0, k) > 0} p' /tmp/all.sass > "$OUT/p/sass-$k.txt"
  echo "$k: $(grep -c 'TEX' "$OUT/p/sass-$k.txt") TEX, $(wc -l < "$OUT/p/sass-$k.txt") lines"
done

bench="$build/app/bench/focusdvr-bench"
prof() {  # prof NAME KERNEL-REGEX SCENE SIZE METHOD
  local name=$1 k=$2 scene=$3 size=$4 method=$5
  step "ncu $name"
  timeout 150 ncu --clock-control none --kernel-name-base mangled --kernel-name "regex:$k" --launch-skip "${SKIP:-1}" --launch-count 1 \
    --section SpeedOfLight --section Occupancy --section LaunchStats --section WarpStateStats --section SchedulerStats \
    --section InstructionStats --section SourceCounters --section MemoryWorkloadAnalysis \
    --import-source no -o "/tmp/$name" -f \
    "$bench" --data "$data" --backends cuda --scenes "$scene" --sizes "$size" --methods "$method" --warmup 2 --repeats 1 \
    --texture-ceiling "${CEILING:-none}" --set quality.empty_space_skipping=false --quiet --out "/tmp/b-$name" >/dev/null 2>"/tmp/$name.err"
  echo "ncu exit $?"; tail -3 "/tmp/$name.err"
  ncu --import "/tmp/$name.ncu-rep" --page details > "$OUT/p/ncu-$name.txt" 2>&1
  ncu --import "/tmp/$name.ncu-rep" --page source --csv --print-source sass > "$OUT/p/ncu-$name-source.csv" 2>&1
  grep -E "Duration|Registers Per|Achieved Occupancy|Theoretical Occupancy|Warp Cycles Per Issued|Issued Ipc|No Eligible|Block Limit Reg" \
    "$OUT/p/ncu-$name.txt" | sed 's/  */ /g' | head -12
  # The warp-state breakdown (cycles per issued instruction by stall reason).
  ncu --import "/tmp/$name.ncu-rep" --page raw --csv 2>/dev/null | python3 -c '
import csv, sys
rows = list(csv.reader(sys.stdin))
if len(rows) >= 3:
    h, v = rows[0], rows[2]
    st = [(float(v[i].replace(",", "")), h[i]) for i in range(len(h))
          if "issue_stalled" in h[i] and h[i].endswith(".ratio") and "not_issued" not in h[i]
          and v[i].replace(",", "").replace(".", "", 1).isdigit()]
    for x, n in sorted(st, reverse=True)[:8]:
        print("  %-80s %.2f" % (n, x))
' || true
}
if [ "${1:-dof}" = fetch ]; then
  # The fetch-only path against the texture microbench: where the 512^3 phantom's fetches fall short of the ceiling
  # (memory: L1 and L2 hit rates, DRAM traffic; tail: occupancy over the launch).
  prof fetch-large-1080 fetch_only_kernel phantom-large 1920x1080 full-focus
  prof fetch-avm-1080 fetch_only_kernel ct-angio-avm 1920x1080 full-focus
  # The microbench runs u8, u16 and f32, two warm-ups and one timed launch each: the fifth launch is u16's timed one.
  CEILING=512 SKIP=4 prof march-512 march_kernel phantom-thesis 512x512 full-focus
else
  prof ff-avm-1080 "$ff" ct-angio-avm 1920x1080 full-focus
  prof st-avm-1080 "$st" ct-angio-avm 1920x1080 stochastic
  prof ff-thesis-512 "$ff" phantom-thesis 512x512 full-focus
  prof st-thesis-512 "$st" phantom-thesis 512x512 stochastic
fi
tar -C "$OUT/p" -czf "$OUT/profile.tgz" . && rm -rf "$OUT/p"
echo "done in $(($(date +%s) - t0)) s"
