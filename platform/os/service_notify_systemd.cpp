// The systemd notifier (built when libsystemd is found; platform/os/CMakeLists.txt chooses).
#include <systemd/sd-daemon.h>

#include "platform/os/service.h"

namespace fdvr {

void service_notify(const char* what) { sd_notify(0, what); }

std::uint64_t service_watchdog_period_usec() {
  std::uint64_t usec = 0;
  if (sd_watchdog_enabled(0, &usec) <= 0) usec = 0;
  return usec;
}

}  // namespace fdvr
