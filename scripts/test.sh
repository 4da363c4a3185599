#!/usr/bin/env bash
# Builds everything (the CUDA code too, when nvcc is there) and runs every test suite through CTest. GPU tests skip
# with their reason where no CUDA device is present.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh "$@"
ctest --test-dir build --output-on-failure -j"$(nproc)"
