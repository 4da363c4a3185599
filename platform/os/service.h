// Service plumbing for a long-running program under systemd (or none): POSIX signals turned into flags the
// main loop polls, and the notifications systemd expects (READY=1, WATCHDOG=1, STOPPING=1). Which notifier
// is compiled in is chosen once, by the build: service_notify_systemd.cpp with libsystemd, else
// service_notify_none.cpp (every notification a no-op, watchdog period 0).
//
//   ServiceSignals::install();                 // SIGHUP -> reload, SIGUSR1 -> dump, SIGTERM/SIGINT -> quit
//   ServiceWatchdog dog;                       // WATCHDOG_USEC from the environment
//   while (!ServiceSignals::quit()) { ...; if (ServiceSignals::take_reload()) ...; dog.feed(now_ns); }
#pragma once

#include <cstdint>

namespace fdvr {

class ServiceSignals {
 public:
  static void install();
  static bool quit();
  static bool take_reload();  // true once per SIGHUP
  static bool take_dump();    // true once per SIGUSR1
};

// sd_notify(0, what) where systemd is built in; nothing otherwise.
void service_notify(const char* what);
// The watchdog period systemd gave the process (WATCHDOG_USEC), 0: none.
std::uint64_t service_watchdog_period_usec();

// Feeds the watchdog every quarter period from the main loop.
class ServiceWatchdog {
 public:
  ServiceWatchdog() : period_usec_(service_watchdog_period_usec()) {}
  std::uint64_t period_usec() const { return period_usec_; }
  // The longest the loop may block between feeds (seconds), or a negative number when there is no watchdog.
  double max_wait_s() const { return period_usec_ ? double(period_usec_) * 0.5e-6 : -1; }
  void feed(std::int64_t now_ns) {
    if (period_usec_ && now_ns - last_ns_ > std::int64_t(period_usec_) * 250) {
      service_notify("WATCHDOG=1");
      last_ns_ = now_ns;
    }
  }

 private:
  std::uint64_t period_usec_;
  std::int64_t last_ns_ = 0;
};

// A step that blocks the main loop for seconds (a large volume load) is longer than the watchdog period:
// while one runs, the watchdog is widened to kLongStepUsec, and set back and fed when it ends, so a slow load
// is not mistaken for a hung program but a hung one still is.
class WatchdogGrace {
 public:
  static constexpr std::uint64_t kLongStepUsec = 300000000;  // 5 min
  WatchdogGrace();
  ~WatchdogGrace();
  WatchdogGrace(const WatchdogGrace&) = delete;
  WatchdogGrace& operator=(const WatchdogGrace&) = delete;

 private:
  std::uint64_t period_;
};

}  // namespace fdvr
