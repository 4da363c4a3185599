#!/usr/bin/env bash
# Installs the Debian packages (scripts/install-deps.sh) and builds everything into build/.
# CUDA is used when nvcc is found (PATH or /usr/local/cuda); pass extra CMake options as arguments.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
if ! command -v nvcc >/dev/null 2>&1 && [ -x /usr/local/cuda/bin/nvcc ]; then export PATH=/usr/local/cuda/bin:$PATH; fi
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build build -j"$(nproc)"
