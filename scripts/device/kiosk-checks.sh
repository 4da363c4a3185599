#!/usr/bin/env bash
# One device-machine call for the kiosk (issue "The kiosk", the device points): build focusdvr with CUDA, run
# it headless on the NVIDIA EGL device platform with the CUDA backend, and measure
#   - frame time at 1920x1080 for the full pipeline (DoF + TFBB + FBCC, HUD on), still view, every frame at
#     full resolution (progressive refinement), for zero-copy (CUDA-GL interop) and upload (read_image +
#     glTexSubImage2D) presentation;
#   - control-to-present latency p50/p99 over a scripted knob sweep of focus_distance (125 events/s for 4 s),
#     with adaptive quality at a 60 Hz target (16.7 ms), at the shipped default (33 ms) and at fixed full
#     resolution (no adaptive quality);
# and saves a few frames, screenshots (with HUD) and every --dump-state into $OUT/kiosk-results.tgz.
# A summary table ends the log ($OUT/kiosk-checks.log, also $OUT/summary.txt).
#
# Carry .deps and .gl (scripts/device/gather-kiosk-deps.sh makes both; .device-data too for the CT scan run):
#   bash scripts/device/kiosk-checks.sh
# Environment (defaults for the device): KIOSK_BACKEND=cuda KIOSK_SIZE=1920x1080 KIOSK_CUDA_ARCH=90
# KIOSK_EGL_PLATFORM=device KIOSK_JOBS=$(nproc) KIOSK_BUILD=build-kiosk-dev KIOSK_TESTS=1 (build and run
# test_kiosk's present and script tests when time allows); KIOSK_CMAKE_EXTRA adds configure arguments;
# KIOSK_RUNS=rocking builds and runs only the rocking cache at 1080p on the CT scan (K = 16, GPU memory sampled).
set -uo pipefail
OUT=${OUT:-out-kiosk}
mkdir -p "$OUT"
exec > >(tee "$OUT/kiosk-checks.log") 2>&1
root=$(pwd)
backend=${KIOSK_BACKEND:-cuda}
size=${KIOSK_SIZE:-1920x1080}
arch=${KIOSK_CUDA_ARCH:-90}
jobs=${KIOSK_JOBS:-$(nproc)}
build=${KIOSK_BUILD:-build-kiosk-dev}
work=$(mktemp -d "${TMPDIR:-/tmp}/kiosk-checks.XXXXXX")
t0=$(date +%s)
elapsed() { echo $(($(date +%s) - t0)); }
step() { echo; echo "== [$(elapsed) s] $*"; }

step "machine"
nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv 2>&1 || echo "no nvidia-smi"
echo "cores $(nproc); $(uname -r); $(. /etc/os-release 2>/dev/null && echo "$PRETTY_NAME")"
date -u

source "$(dirname "${BASH_SOURCE[0]}")/egl-env.sh"

step "configure and build ($build, sm_$arch, -j$jobs)"
cfg_args=(-G Ninja -DCMAKE_BUILD_TYPE=Release -DFOCUSDVR_CUDA=ON -DCMAKE_CUDA_ARCHITECTURES="$arch"
  -DFOCUSDVR_WINDOW=OFF -DFOCUSDVR_KMS=OFF -DFOCUSDVR_INPUT=OFF -DFOCUSDVR_STUDY=OFF -DFOCUSDVR_DICOM=OFF
  -DFOCUSDVR_TESTS=OFF -DFOCUSDVR_HEADERS_DIR="$root/.deps/include" -DCMAKE_PREFIX_PATH="$root/.deps"
  -DFOCUSDVR_IMGUI_SOURCE_DIR="$root/.deps/imgui" -DFDVR_EGL_LIBRARY="$egl_lib" -DFDVR_GLES_LIBRARY="$gles_lib")
# shellcheck disable=SC2086
cmake -S . -B "$build" "${cfg_args[@]}" ${KIOSK_CMAKE_EXTRA:-} >"$work/configure.log" 2>&1 \
  || { tail -40 "$work/configure.log"; cp "$work/configure.log" "$OUT/"; exit 1; }
grep -E "EGL/GLES|WARNING|warning" -A2 "$work/configure.log" | head -20
cmake --build "$build" --target focusdvr -j"$jobs" >"$work/build.log" 2>&1 \
  || { grep -E "error|Error" "$work/build.log" | head -40; tail -20 "$work/build.log"; cp "$work/build.log" "$OUT/"; exit 1; }
bin="$root/$build/app/kiosk/focusdvr"
echo "built $bin in $(elapsed) s"
ldd "$bin" | grep -E "EGL|GLES|png|z\.so|systemd|gomp|cudart|not found"

# The full pipeline on the built-in CT-angiography phantom: DoF (aperture 20 mm, 8 mm in-focus band), TFBB
# (the preset's material blurs, vessel wall 5, bone 9), FBCC gradient red-blue.
pipeline=(--set lens.aperture_mm=20 --set lens.half_range_mm=8 --set effects.tfbb=true
  --set effects.fbcc=gradient-red-blue)
cat >"$work/timing.toml" <<EOT
[render]
refine_frames = 65536   # never converges: every frame is a full-resolution refinement frame
EOT
cat >"$work/latency-60hz.toml" <<EOT
[render]
target_frame_ms = 16.7  # a 60 Hz kiosk
refine_frames = 8
EOT
cat >"$work/latency-default.toml" <<EOT
[render]
refine_frames = 8       # the shipped target_frame_ms (33) and scales
EOT
cat >"$work/latency-fullres.toml" <<EOT
[render]
min_scale = 1.0         # adaptive quality off: every frame at full resolution and step
max_step_factor = 1.0
refine_frames = 8
EOT
# A knob turned steadily forward then back: one detent (0.8 mm) every 8 ms for 2 s each way.
{
  echo "# focus knob sweep: 125 events/s"
  for _ in $(seq 250); do echo "+8 focus_distance add 0.8"; done
  for _ in $(seq 250); do echo "+8 focus_distance add -0.8"; done
} >"$work/sweep.script"

runs=()
# run NAME PRESENT CONFIG [extra kiosk arguments...]: one headless kiosk run, its log and state dump kept.
run() {
  local name=$1 present=$2 config=$3
  shift 3
  mkdir -p "$work/$name"
  echo "-- $name: --present $present --config $(basename "$config") $*"
  timeout 150 "$bin" --display headless --size "$size" --backend "$backend" --present "$present" --config "$config" \
    --snapshot-dir "$work/$name" --dump-state "$work/$name/state.json" "$@" >"$work/$name/log.txt" 2>&1
  local rc=$?
  grep -E "display:|renderer:|present:|frames;|warn|error" "$work/$name/log.txt" | sed 's/^/   /' | cut -c1-240
  echo "   exit $rc"
  runs+=("$name")
}

# Rocking (motion parallax at full quality): K = 16 poses, each converged over 16 frames, then played back. The
# state dump's "rocking" object has the cache's bytes and the playback's present_ms; nvidia-smi samples the GPU's
# memory in use every 250 ms meanwhile (the maximum is reported, beside the same run without rocking).
rock_runs() {
  local scene_args=("$@") name
  cat >"$work/rocking.toml" <<EOT
[render]
refine_frames = 16
[rocking]
poses = 16
period_s = 2.0
EOT
  echo "0 camera.rock trigger" >"$work/rock.script"
  for name in still rock; do
    local args=(--max-frames 640)
    [ "$name" = rock ] && args+=(--script "$work/rock.script")
    mkdir -p "$work/$name-$size"
    nvidia-smi --query-gpu=memory.used --format=csv,noheader,nounits -lms 250 >"$work/$name-$size/gpu-memory-mib.txt" 2>/dev/null &
    local smi=$!
    run "$name-$size" upload "$work/rocking.toml" "${scene_args[@]}" "${args[@]}"
    kill "$smi" 2>/dev/null
    echo "   GPU memory in use, max over the run: $(sort -n "$work/$name-$size/gpu-memory-mib.txt" | tail -1) MiB"
  done
  python3 -c 'import json,sys; r=json.load(open(sys.argv[1]))["rocking"]; print("   rocking:", json.dumps(r))' \
    "$work/rock-$size/state.json" 2>/dev/null || echo "   (no rocking state)"
}
if [ "${KIOSK_RUNS:-all}" = rocking ]; then
  avm="$root/.device-data/nifti/ct-angio-avm.nii.gz"
  step "rocking, $size, the CT angiography scan, full pipeline"
  rock_runs --scene config/scenes/ct-angio-avm.toml --set volume.source="$avm" --set lens.aperture_mm=20 \
    --set lens.half_range_mm=8 --set effects.tfbb=true --set effects.fbcc=gradient-red-blue
  tar -C "$work" -czf "$OUT/kiosk-results.tgz" .
  echo "done in $(elapsed) s"
  exit 0
fi

step "frame time, $size, full pipeline, still view (200 frames each)"
run time-zero-copy zero-copy "$work/timing.toml" "${pipeline[@]}" --max-frames 200
run time-upload upload "$work/timing.toml" "${pipeline[@]}" --max-frames 200

step "control-to-present latency: focus knob sweep"
run sweep60-zero-copy zero-copy "$work/latency-60hz.toml" "${pipeline[@]}" --script "$work/sweep.script"
run sweep60-upload upload "$work/latency-60hz.toml" "${pipeline[@]}" --script "$work/sweep.script"
run sweep33-zero-copy zero-copy "$work/latency-default.toml" "${pipeline[@]}" --script "$work/sweep.script"
run sweepfull-zero-copy zero-copy "$work/latency-fullres.toml" "${pipeline[@]}" --script "$work/sweep.script"
run sweepfull-upload upload "$work/latency-fullres.toml" "${pipeline[@]}" --script "$work/sweep.script"

step "frames and screenshots (HUD only in the screenshots)"
run frames-zero-copy zero-copy "$work/timing.toml" "${pipeline[@]}" --max-frames 3 --frames-out "$work/frames-zero-copy" \
  --screenshot "$work/frames-zero-copy/screenshot-hud.png"
run frames-upload upload "$work/timing.toml" "${pipeline[@]}" --max-frames 3 \
  --screenshot "$work/frames-upload/screenshot-hud.png"

avm="$root/.device-data/nifti/ct-angio-avm.nii.gz"
if [ -f "$avm" ]; then
  step "the CT angiography scan (config/scenes/ct-angio-avm.toml), same pipeline"
  run avm-time-zero-copy zero-copy "$work/timing.toml" --scene config/scenes/ct-angio-avm.toml \
    --set volume.source="$avm" "${pipeline[@]}" --max-frames 100 --screenshot "$work/avm-time-zero-copy/screenshot-hud.png"
  run avm-sweep60-zero-copy zero-copy "$work/latency-60hz.toml" --scene config/scenes/ct-angio-avm.toml \
    --set volume.source="$avm" "${pipeline[@]}" --script "$work/sweep.script"
fi

if [ "${KIOSK_TESTS:-1}" = 1 ] && [ -d "$root/.deps/googletest" ] && [ "$(elapsed)" -lt 330 ]; then
  step "test_kiosk: present paths and scripts (the zero-copy test needs this machine's GPU)"
  # shellcheck disable=SC2086
  if cmake -S . -B "$build" "${cfg_args[@]}" ${KIOSK_CMAKE_EXTRA:-} -DFOCUSDVR_TESTS=ON \
       -DFOCUSDVR_GTEST_SOURCE_DIR="$root/.deps/googletest" >"$work/configure-tests.log" 2>&1 &&
     cmake --build "$build" --target test_kiosk -j"$jobs" >"$work/build-tests.log" 2>&1; then
    timeout 240 "$build/tests/kiosk/test_kiosk" --gtest_filter='KioskPresent.*:Script*' 2>&1 | tee "$work/test_kiosk.txt" \
      | grep -E "^\[ *(OK|FAILED|SKIPPED|PASSED) |Skipped|Failure|zero-copy on" | head -20
  else
    echo "test build failed:"; tail -15 "$work/build-tests.log" "$work/configure-tests.log" 2>/dev/null
  fi
fi

step "summary"
summarize() {
  python3 - "$work" "${runs[@]}" <<'EOPY'
import json, sys, os
work, names = sys.argv[1], sys.argv[2:]
rows = [("run", "present", "image", "frames", "frame ms mean/p50/p99", "render ms", "transfer ms", "latency p50/p99 (n)")]
for n in names:
    p = os.path.join(work, n, "state.json")
    if not os.path.exists(p):
        rows.append((n, "FAILED (see its log)", "", "", "", "", "", ""))
        continue
    j = json.load(open(p))
    t, l = j.get("timing_ms", {}), j.get("latency_ms", {})
    f, r, x = t.get("frame", {}), t.get("render", {}), t.get("transfer", {})
    rows.append((n, j.get("present", "?").split(" (")[0], "%dx%d" % tuple(j.get("image", [0, 0])), str(j.get("frames")),
                 "%.2f / %.2f / %.2f" % (f.get("mean", 0), f.get("p50", 0), f.get("p99", 0)),
                 "%.2f" % r.get("mean", 0), "%.2f" % x.get("mean", 0),
                 "%.1f / %.1f (%d)" % (l.get("p50", 0), l.get("p99", 0), l.get("count", 0)) if l.get("count") else "-"))
w = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
for r in rows:
    print("  ".join(c.ljust(w[i]) for i, c in enumerate(r)))
EOPY
}
if command -v python3 >/dev/null; then
  summarize | tee "$OUT/summary.txt"
else
  for n in "${runs[@]}"; do echo "$n: $(tr -d ' \n' <"$work/$n/state.json" 2>/dev/null | grep -o '"latency_ms":{[^}]*}\|"present":"[^"]*"\|"frame":{[^}]*}' | tr '\n' ' ')"; done | tee "$OUT/summary.txt"
fi
# frame: present to present; render: the backend's own (CUDA events); transfer: zero-copy map/convert/unmap or
# readback + host conversion + glTexSubImage2D. Latency: event due time to the end of present (glFinish).
echo "(frame = present to present; latency = control event due -> present done; target p99 <= 25 ms at 1920x1080)"

tar -C "$work" -czf "$OUT/kiosk-results.tgz" .
# At most 16 MiB a file comes back: drop all but the last saved frame if the PNGs made it larger.
if [ "$(stat -c %s "$OUT/kiosk-results.tgz")" -gt 15000000 ]; then
  find "$work" -name 'frame_0000[01].png' -delete
  tar -C "$work" -czf "$OUT/kiosk-results.tgz" .
fi
du -h "$OUT/kiosk-results.tgz"
echo "done in $(elapsed) s"
