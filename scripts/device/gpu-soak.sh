#!/usr/bin/env bash
# One device-machine call: the kiosk soak (scripts/soak/soak.py) on the GPU, to show that GPU memory, resident
# memory and descriptors stay flat and frame time stable with the CUDA backend while volumes are swapped (a
# 256^3 CT-angiography phantom and a sphere, every 60 s), with random control events and progressive refinement.
# Unplug/replug cycles need the input hub, which a bare GPU machine lacks; the CPU soak covers them.
#   bash scripts/device/gpu-soak.sh          (carry .deps and .gl; SOAK_S=420 seconds by default)
# Writes $OUT/gpu-soak.md (the report) and $OUT/gpu-soak.log.
set -uo pipefail
OUT=${OUT:-out-soak}
mkdir -p "$OUT"
exec > >(tee "$OUT/gpu-soak.log") 2>&1
root=$(pwd)
build=${SOAK_BUILD:-build-soak-dev}
t0=$(date +%s)
nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv 2>&1 || echo "no nvidia-smi"
source "$(dirname "${BASH_SOURCE[0]}")/egl-env.sh"
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DFOCUSDVR_CUDA=ON -DCMAKE_CUDA_ARCHITECTURES="${SOAK_CUDA_ARCH:-90}" \
  -DFOCUSDVR_WINDOW=OFF -DFOCUSDVR_KMS=OFF -DFOCUSDVR_INPUT=OFF -DFOCUSDVR_STUDY=OFF -DFOCUSDVR_DICOM=OFF \
  -DFOCUSDVR_TESTS=OFF -DFOCUSDVR_HEADERS_DIR="$root/.deps/include" -DCMAKE_PREFIX_PATH="$root/.deps" \
  -DFOCUSDVR_IMGUI_SOURCE_DIR="$root/.deps/imgui" -DFDVR_EGL_LIBRARY="$egl_lib" -DFDVR_GLES_LIBRARY="$gles_lib" \
  >"$OUT/configure.log" 2>&1 || { tail -30 "$OUT/configure.log"; exit 1; }
cmake --build "$build" --target focusdvr -j"$(nproc)" >"$OUT/build.log" 2>&1 || { grep -E "error" "$OUT/build.log" | head -30; exit 1; }
echo "built in $(($(date +%s) - t0)) s"
PYTHONUNBUFFERED=1 python3 scripts/soak/soak.py --backend cuda --size 1280x720 --threads 4 --cycles 0 \
  --duration "${SOAK_S:-420}" --warmup 60 --reload-every 60 --phantom-size 256 \
  --kiosk "$root/$build/app/kiosk/focusdvr" --out "$OUT/gpu-soak.md"
echo "soak exit $?; done in $(($(date +%s) - t0)) s"
