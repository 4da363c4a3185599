// CLOCK_MONOTONIC in nanoseconds: the clock of every live event and of InputHub::poll.
#pragma once

#include <cstdint>

namespace fdvr {

std::int64_t monotonic_now_ns();

}  // namespace fdvr
