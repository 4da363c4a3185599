// The clock of every live event and of InputHub::poll: the kiosk's monotonic clock (platform/os).
#pragma once

#include "platform/os/monotonic_clock.h"
