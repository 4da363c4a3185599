// focusdvr-input-monitor: shows the input pipeline without the kiosk. Prints every normalized device
// event and every control event the bindings make of it, from live devices and/or captures.
//   focusdvr-input-monitor -b config/bindings/spacemouse.toml              live devices
//   focusdvr-input-monitor -b config/bindings/shuttle.toml --replay a.hid  a capture (repeatable)
//   focusdvr-input-monitor -b ... --record captures/                       also capture live hidraw devices
//   focusdvr-input-monitor --list                                          what is plugged in
#include <CLI/CLI.hpp>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <thread>

#include "input/hid/generic_hid.h"
#include "input/hub/input_hub.h"
#include "input/live/clock.h"
#include "input/live/live_backends.h"
#include "platform/error.h"

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

const char* change_name(fdvr::ControlChange c) {
  switch (c) {
    case fdvr::ControlChange::Relative: return "relative";
    case fdvr::ControlChange::Absolute: return "absolute";
    case fdvr::ControlChange::Trigger: return "trigger";
    case fdvr::ControlChange::Hold: return "hold";
  }
  return "?";
}

void list_devices() {
  std::printf("hidraw devices:\n");
  for (const fdvr::FoundDevice& f : fdvr::enumerate_hidraw())
    std::printf("  %-16s %04x:%04x  %s\n", f.identity.path.c_str(), f.identity.vid, f.identity.pid, f.identity.name.c_str());
  std::printf("evdev devices (readable by this user):\n");
  for (const fdvr::FoundDevice& f : fdvr::enumerate_evdev())
    std::printf("  %-18s %04x:%04x  %s\n", f.identity.path.c_str(), f.identity.vid, f.identity.pid, f.identity.name.c_str());
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Prints normalized device events and control events from live devices or captures"};
  std::vector<std::string> bindings, replays;
  std::string record_dir;
  bool list = false, live = false, quiet_devices = false;
  double seconds = 0, speed = 1.0;
  app.add_option("-b,--bindings", bindings, "bindings TOML file (repeatable)")->check(CLI::ExistingFile);
  app.add_option("--replay", replays, "capture to replay: hid-recorder, evemu or GPIO edge log (repeatable)");
  app.add_option("--record", record_dir, "capture every live hidraw device into this folder (hid-recorder format)")
      ->check(CLI::ExistingDirectory);
  app.add_option("--speed", speed, "replay speed factor")->check(CLI::PositiveNumber);
  app.add_option("--seconds", seconds, "stop after this long (0 = until Ctrl-C, or the replays' end)");
  app.add_flag("--live", live, "read live devices (the default when no --replay is given)");
  app.add_flag("--list", list, "list hidraw and evdev devices and exit");
  app.add_flag("--controls-only", quiet_devices, "print only control events");
  CLI11_PARSE(app, argc, argv);

  if (list) {
    list_devices();
    return 0;
  }
  if (bindings.empty()) {
    std::fprintf(stderr, "give at least one --bindings file (see config/bindings/)\n");
    return 2;
  }
  try {
    fdvr::InputHubOptions options;
    options.record_dir = record_dir;
    fdvr::InputHub hub(options);
    for (const std::string& b : bindings) hub.load_bindings(b);
    if (!quiet_devices)
      hub.set_event_tap([](const fdvr::DeviceStatus& dev, const fdvr::DeviceEvent& e) {
        std::printf("%14.6f  device   %-20s %-22s %-6s %g", e.time_ns * 1e-9, dev.name.c_str(), e.input.c_str(),
                    fdvr::to_string(e.kind), e.value);
        if (e.kind == fdvr::InputKind::Absolute) std::printf("  [%g, %g]", e.min, e.max);
        std::printf("\n");
      });
    for (const std::string& r : replays) hub.add_replay(r, fdvr::ReplayOptions{speed});
    if (live || replays.empty() || !record_dir.empty()) hub.start_live();
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    std::int64_t start = fdvr::monotonic_now_ns();
    std::vector<fdvr::DeviceStatus> last_status;
    while (!g_stop) {
      std::int64_t now = fdvr::monotonic_now_ns();
      for (const fdvr::ControlEvent& e : hub.poll(now))
        std::printf("%14.6f  control  %-20s %-22s %-8s %g\n", now * 1e-9, e.source.c_str(), e.control.c_str(),
                    change_name(e.change), e.value);
      auto status = hub.device_status();
      for (std::size_t i = 0; i < status.size(); ++i)
        if (i >= last_status.size() || status[i].state != last_status[i].state || status[i].message != last_status[i].message)
          std::printf("%14.6f  status   %-20s %-12s %s %s\n", now * 1e-9, status[i].name.c_str(), fdvr::to_string(status[i].state),
                      status[i].path.c_str(), status[i].message.c_str());
      last_status = status;
      std::fflush(stdout);
      if (seconds > 0 && now - start > std::int64_t(seconds * 1e9)) break;
      if (!hub.live() && hub.replays_finished()) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(16));  // a 60 Hz "frame"
    }
    fdvr::InputHubCounters c = hub.counters();
    std::printf("queue: pushed %llu merged %llu dropped %llu high-water %zu/%zu; unbound %llu, mismatched %llu\n",
                (unsigned long long)c.queue.pushed, (unsigned long long)c.queue.merged, (unsigned long long)c.queue.dropped,
                c.queue.high_water, c.queue.capacity, (unsigned long long)c.unbound_events,
                (unsigned long long)c.mismatched_events);
  } catch (const fdvr::InputError& e) {
    std::fprintf(stderr, "focusdvr-input-monitor: %s\n", e.what());
    return 1;
  }
  return 0;
}
