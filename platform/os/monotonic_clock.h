// CLOCK_MONOTONIC in nanoseconds: the one clock of the kiosk's loop, its input events (evdev, window system,
// scripts, the input hub) and its modes, so a stamp from any of them compares with any other.
#pragma once

#include <time.h>

#include <cstdint>

namespace fdvr {

inline std::int64_t monotonic_now_ns() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::int64_t(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

}  // namespace fdvr
