// The notifier of a build without libsystemd (a bare GPU machine): nothing to tell, no watchdog.
#include "platform/os/service.h"

namespace fdvr {

void service_notify(const char*) {}
std::uint64_t service_watchdog_period_usec() { return 0; }

}  // namespace fdvr
