#!/usr/bin/env bash
# Builds everything (the CUDA code too, when nvcc is there) and runs every test suite through CTest. GPU tests skip
# with their reason where no CUDA device is present.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh "$@"
ctest --test-dir build --output-on-failure -j"$(nproc)"
# In CI (and with FOCUSDVR_HARDENING=1) also: every CPU suite again under ASan + UBSan, and each fuzz harness for
# a short bounded time (10 s; longer runs: scripts/hardening/fuzz.sh SECONDS).
if [ -n "${CI:-}" ] || [ -n "${FOCUSDVR_HARDENING:-}" ]; then
  bash scripts/hardening/sanitize.sh
  FUZZ_REPORT=- bash scripts/hardening/fuzz.sh 10
fi
