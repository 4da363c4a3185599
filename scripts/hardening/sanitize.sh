#!/usr/bin/env bash
# Builds every CPU part into build-asan with AddressSanitizer + UndefinedBehaviorSanitizer
# (FOCUSDVR_SANITIZE=ON) and runs the whole CPU test suite through CTest under them.
# CUDA is off: nvcc and ASan do not mix. Any leak, out-of-bounds access or undefined behaviour aborts the
# test that hit it, so a clean run means none of the suites touched one.
#   scripts/hardening/sanitize.sh [extra CMake options]
# Environment: JOBS (default: nproc), SANITIZE_BUILD_DIR (default build-asan), CTEST_ARGS (e.g. "-R test_io").
set -euo pipefail
cd "$(dirname "$0")/../.."
dir=${SANITIZE_BUILD_DIR:-build-asan}
jobs=${JOBS:-$(nproc)}
start=$(date +%s)

# -O1 keeps the stack traces readable and the instrumented renderer fast enough for CI; -g1 gives line numbers.
cmake -S . -B "$dir" -G Ninja -DFOCUSDVR_SANITIZE=ON -DFOCUSDVR_CUDA=OFF -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_FLAGS_RELEASE="-O1 -g1 -DNDEBUG" -DCMAKE_C_FLAGS_RELEASE="-O1 -g1 -DNDEBUG" "$@" >/dev/null
cmake --build "$dir" -j"$jobs"
built=$(date +%s)

# detect_leaks: a leak fails the test; abort_on_error: a core-style abort CTest reports as a failure.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
# OpenMP's runtime keeps its thread pool until exit, which LeakSanitizer may report: suppress only that.
supp=$(mktemp)
trap 'rm -f "$supp"' EXIT
printf 'leak:libgomp.so\nleak:libomp.so\n' >"$supp"
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$supp:print_suppressions=0}

status=0
# Tests that run the kiosk program load Mesa's EGL/llvmpipe driver, which leaves two 56-byte blocks at exit that
# LeakSanitizer reports from an already unloaded library (no usable stack, so no suppression can name it without
# hiding real leaks). Those tests run with leak detection off; ASan's memory errors and UBSan stay on for them.
kiosk_runs='Kiosk(Headless|Window|Present|Replay|Watchdog|DefaultDevices|StillView|Browser|Messages)|StudyKiosk|StudyTrust|'\
'RockingHeadless|FocusAlongHeadless|RealCtStudy\.Kiosk'
# The vmlab label (a QEMU guest) is left out: the guest does not inherit these options, the emulated CPU makes
# an instrumented kiosk far too slow, and the same code runs under ASan in the suites above.
# shellcheck disable=SC2086
ctest --test-dir "$dir" --output-on-failure -j"$jobs" -E "$kiosk_runs" -LE vmlab ${CTEST_ARGS:-} || status=$?
# shellcheck disable=SC2086
ASAN_OPTIONS="detect_leaks=0:abort_on_error=1" ctest --test-dir "$dir" --output-on-failure -j"$jobs" -R "$kiosk_runs" \
  -LE vmlab ${CTEST_ARGS:-} || status=$?
end=$(date +%s)
echo "sanitize.sh: build $((built - start)) s, tests $((end - built)) s, total $((end - start)) s (exit $status)"
exit $status
