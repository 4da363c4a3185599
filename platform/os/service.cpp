#include "platform/os/service.h"

#include <atomic>
#include <csignal>
#include <string>

namespace fdvr {

namespace {
std::atomic<bool> g_quit{false}, g_reload{false}, g_dump{false};
}  // namespace

void ServiceSignals::install() {
  std::signal(SIGHUP, [](int) { g_reload = true; });
  std::signal(SIGUSR1, [](int) { g_dump = true; });
  std::signal(SIGTERM, [](int) { g_quit = true; });
  std::signal(SIGINT, [](int) { g_quit = true; });
}
bool ServiceSignals::quit() { return g_quit; }
bool ServiceSignals::take_reload() { return g_reload.exchange(false); }
bool ServiceSignals::take_dump() { return g_dump.exchange(false); }

WatchdogGrace::WatchdogGrace() : period_(service_watchdog_period_usec()) {
  if (period_) service_notify(("WATCHDOG=1\nWATCHDOG_USEC=" + std::to_string(kLongStepUsec)).c_str());
}
WatchdogGrace::~WatchdogGrace() {
  if (period_) service_notify(("WATCHDOG_USEC=" + std::to_string(period_) + "\nWATCHDOG=1").c_str());
}

}  // namespace fdvr
