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
  # dicom_series is left out of the bounded CI run: Debian's GDCM still asserts (aborts) on some hostile files it
  # finds (tests/fuzz/README.md); the loader's own checks are covered by its regression inputs.
  FUZZ_REPORT=- bash scripts/hardening/fuzz.sh 10 nifti nifti_gz scene scene_overrides kiosk_config study_file \
    bindings report_descriptor generic_hid spacemouse shuttle evdev gpio hid_recording evemu_recording gpio_recording
fi
