// InputHub: the one object the kiosk talks to for physical controls.
//
//   fdvr::InputHub hub;                                  // options: queue capacity, rescan interval
//   hub.load_bindings("config/bindings/default.toml");   // throws fdvr::InputError naming file and key
//   hub.start_live();                                    // hidraw, evdev, GPIO devices; hotplug thread
//   hub.add_replay("capture.hid");                       // and/or captures (repeatable, one per device)
//   while (running) {
//     for (const fdvr::ControlEvent& e : hub.poll(now_monotonic_ns())) apply(e);   // never blocks
//     hud.show(hub.device_status());
//   }
//
// Threads: start_live() runs one reader thread per open device (they block in read/poll) and one
// hotplug thread (libusb hotplug callbacks when the platform supports them, else a periodic rescan of
// hidraw, evdev and GPIO). Readers decode in their thread and push normalized events into one bounded
// queue (input/hub/event_queue.h: merging, never growing, drops counted). poll() is meant for the render
// thread: it drains the queue, advances replays, applies the bindings, integrates held 3D-mouse
// deflections up to `now_ns`, and returns the control events coalesced to at most one per control and
// kind (input/hub/coalesce.h). Work per poll is bounded by the queue capacity, not by the report rate.
// `now_ns` must be CLOCK_MONOTONIC (the clock live events are stamped with).
//
// Devices may be present at start, appear later, vanish mid-stream and come back; device_status() tells
// the HUD which is which. A vanished device's held deflections and holds are released at once.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "input/bindings/device_config.h"
#include "input/control_event.h"
#include "input/device_event.h"
#include "input/hub/device_status.h"
#include "input/hub/event_queue.h"
#include "input/replay/replay_source.h"

namespace fdvr {

class HubCore;
class LiveDevices;

struct InputHubOptions {
  std::size_t queue_capacity = 4096;       // device events between two polls before merging starts
  std::int64_t rescan_interval_ns = 1'000'000'000;  // hotplug fallback rescan, and retry of failed opens
  std::string record_dir;                  // start_live(): if set, capture every live hidraw device here
};

struct InputHubCounters {
  QueueCounters queue;
  std::uint64_t dropped_triggers = 0;   // triggers beyond kMaxTriggersPerControl in one poll
  std::uint64_t unbound_events = 0;     // device events no binding uses
  std::uint64_t mismatched_events = 0;  // events whose kind does not fit the binding's mode
};

class InputHub {
 public:
  explicit InputHub(InputHubOptions options = {});
  ~InputHub();
  InputHub(const InputHub&) = delete;
  InputHub& operator=(const InputHub&) = delete;

  // Adds the devices of a bindings file (may be called for several files before start_live/add_replay).
  void load_bindings(const std::string& path);
  void load_bindings_text(const std::string& toml_text, const std::string& origin);
  const BindingsConfig& bindings() const { return config_; }

  // Opens matching live devices now and whenever they appear. Defined in the live back-end part of
  // the library (input/live/); needs the hidapi, libevdev, libgpiod and libusb libraries.
  void start_live();
  void stop_live();
  bool live() const { return live_ != nullptr; }

  // Replays a capture (hid-recorder, evemu or GPIO edge log) through the decoders of the matching device
  // entry. Throws InputError for an unreadable or malformed file, or when no entry matches (with
  // `list_unbound`, such a device is listed in device_status() as "no bindings" instead).
  void add_replay(const std::string& path, ReplayOptions options = {}, bool list_unbound = false);
  bool replays_finished() const;

  // A device whose events come from code (tests, a virtual knob on the touch screen): returns the source
  // id to push() with, from any thread. `device_name` selects the bindings entry by name.
  std::uint32_t add_virtual_device(const std::string& device_name);
  void push(std::uint32_t source, std::vector<DeviceEvent> events);

  std::vector<ControlEvent> poll(std::int64_t now_ns);

  std::vector<DeviceStatus> device_status() const;
  InputHubCounters counters() const;

  // Called from poll() for every normalized event (the monitor prints them).
  void set_event_tap(std::function<void(const DeviceStatus&, const DeviceEvent&)> tap) { tap_ = std::move(tap); }

 private:
  InputHubOptions options_;
  BindingsConfig config_;
  const BindingsConfig& snapshot();
  std::vector<std::unique_ptr<BindingsConfig>> snapshots_;  // what device instances point into
  std::unique_ptr<HubCore> core_;
  std::vector<std::unique_ptr<ReplaySource>> replays_;
  std::vector<bool> replay_done_;
  std::deque<DeviceConfig> unbound_;  // placeholder entries of replayed devices nobody bound
  std::unique_ptr<LiveDevices> live_;
  std::function<void(const DeviceStatus&, const DeviceEvent&)> tap_;
  std::uint64_t dropped_triggers_ = 0;
};

}  // namespace fdvr
