// The live side of InputHub: a monitor thread that finds configured devices (at start, on libusb hotplug
// notifications, and on a rescan timer as the fallback and for GPIO), and one reader thread per open
// device. A reader that ends (device unplugged) is joined and its device reopened when it reappears, as
// the same HUD entry when it comes back at the same node.
#include <algorithm>
#include <condition_variable>
#include <cstdio>
#include <list>
#include <map>
#include <thread>

#include "input/hid/shuttle.h"
#include "input/hid/spacemouse.h"
#include "input/hub/decoder_factory.h"
#include "input/hub/hub_core.h"
#include "input/hub/input_hub.h"
#include "input/hub/live_interface.h"
#include "input/live/clock.h"
#include "input/live/live_backends.h"

namespace fdvr {
namespace {

class LiveDevicesImpl : public LiveDevices {
 public:
  LiveDevicesImpl(const BindingsConfig& config, HubCore& hub, const InputHubOptions& options)
      : config_(config), hub_(hub), options_(options) {
    for (const DeviceConfig& d : config_.devices)  // every configured device shows on the HUD at once
      if (is_gpio(d.driver)) gpio_sources_[&d] = hub_.add_source(d, gpio_path(d), false);
    std::string why_not;
    hotplug_ = start_usb_hotplug([this] { wake(); }, why_not);
    hotplug_note_ = hotplug_ ? "libusb hotplug" : why_not + "; rescanning every interval";
    monitor_ = std::thread([this] { monitor(); });
  }
  ~LiveDevicesImpl() override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopping_ = true;
    }
    wake_cv_.notify_all();
    if (monitor_.joinable()) monitor_.join();
    hotplug_.reset();
    for (Reader& r : readers_) {
      r.stop = true;
      if (r.thread.joinable()) r.thread.join();
    }
  }

 private:
  struct Reader {
    std::string key;
    std::atomic<bool> stop{false}, done{false};
    std::thread thread;
  };

  static std::string gpio_path(const DeviceConfig& d) {
    std::string p;
    for (const GpioLineRef& l : d.gpio.lines) p += (p.empty() ? "" : ",") + l.describe();
    return p;
  }

  void wake() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      woken_ = true;
    }
    wake_cv_.notify_all();
  }

  bool running(const std::string& key) const {
    for (const Reader& r : readers_)
      if (r.key == key) return true;
    return false;
  }

  template <typename Fn>
  void start_reader(const std::string& key, Fn fn) {
    readers_.emplace_back();
    Reader& r = readers_.back();
    r.key = key;
    r.thread = std::thread([&r, fn] {
      fn(r.stop);
      r.done = true;
    });
  }

  // A control device focusdvr knows (3D mouse, shuttle) that no bindings entry claims: listed on the HUD and
  // in the log as "no bindings" (so the user sees it was found), never opened, never an error. Other HID
  // devices (keyboards, mice) are not listed.
  static bool is_control_device(const DeviceIdentity& id) {
    ShuttleModel m;
    return is_3dconnexion_6dof(id.vid, id.pid) || contour_shuttle_model(id.vid, id.pid, m) ||
           (id.vid == 0x045e && id.pid == 0x091b);
  }
  std::string list_unbound(const DeviceIdentity& id) {
    auto it = unbound_.find(id.path);
    if (it == unbound_.end()) {
      DeviceConfig& d = unbound_configs_.emplace_back();
      d.name = id.name.empty() ? "HID device" : id.name;
      d.driver = DriverKind::Hid;
      it = unbound_.emplace(id.path, hub_.add_source(d, id.path, false)).first;
    }
    hub_.set_state(it->second, DeviceState::Connected, "no bindings", monotonic_now_ns());
    return id.path;
  }

  std::uint32_t source_for(const DeviceConfig& d, const std::string& path) {
    std::int64_t id = hub_.find_source(d, path);
    return id >= 0 ? std::uint32_t(id) : hub_.add_source(d, path, false);
  }

  void scan() {
    // Reap readers whose device went away, so it can be reopened.
    for (auto it = readers_.begin(); it != readers_.end();) {
      if (it->done) {
        it->thread.join();
        it = readers_.erase(it);
      } else {
        ++it;
      }
    }
    std::vector<std::string> unbound_seen;
    for (const FoundDevice& f : enumerate_hidraw()) {
      const DeviceConfig* d = find_device_config(config_, f.identity, DeviceFamily::Hidraw);
      if (!d && is_control_device(f.identity)) unbound_seen.push_back(list_unbound(f.identity));
      if (!d || running(f.identity.path)) continue;
      std::uint32_t id = source_for(*d, f.identity.path);
      std::string record;
      if (!options_.record_dir.empty()) {
        char name[64];
        std::snprintf(name, sizeof name, "/%04x-%04x-%lld.hid", f.identity.vid, f.identity.pid,
                      static_cast<long long>(monotonic_now_ns() / 1'000'000));
        record = options_.record_dir + name;
      }
      DeviceIdentity ident = f.identity;
      start_reader(f.identity.path, [this, d, ident, id, record](const std::atomic<bool>& stop) {
        run_hidraw_reader(*d, ident, id, hub_, stop, record);
      });
    }
    bool any_evdev = false;
    for (const DeviceConfig& d : config_.devices) any_evdev |= d.driver == DriverKind::Evdev;
    if (any_evdev)
      for (const FoundDevice& f : enumerate_evdev()) {
        const DeviceConfig* d = find_device_config(config_, f.identity, DeviceFamily::Evdev);
        if (!d || running(f.identity.path)) continue;
        std::uint32_t id = source_for(*d, f.identity.path);
        DeviceIdentity ident = f.identity;
        start_reader(f.identity.path, [this, d, ident, id](const std::atomic<bool>& stop) {
          run_evdev_reader(*d, ident, id, hub_, stop);
        });
      }
    for (auto& [path, id] : unbound_)  // an unbound device that went away is listed as disconnected
      if (std::find(unbound_seen.begin(), unbound_seen.end(), path) == unbound_seen.end())
        hub_.set_state(id, DeviceState::Disconnected, "no bindings", monotonic_now_ns());
    for (auto& [d, id] : gpio_sources_) {
      std::string key = "gpio:" + gpio_path(*d);
      if (running(key)) continue;
      const DeviceConfig* cfg = d;
      std::uint32_t sid = id;
      start_reader(key, [this, cfg, sid](const std::atomic<bool>& stop) { run_gpio_reader(*cfg, sid, hub_, stop); });
    }
  }

  void monitor() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (!stopping_) {
      lock.unlock();
      scan();
      lock.lock();
      // A hotplug notice comes before udev made the node: scan again soon after it, then on the timer.
      auto wait = woken_ ? std::chrono::milliseconds(300) : std::chrono::nanoseconds(options_.rescan_interval_ns);
      woken_ = false;
      wake_cv_.wait_for(lock, wait, [this] { return stopping_ || woken_; });
    }
  }

  const BindingsConfig& config_;
  HubCore& hub_;
  InputHubOptions options_;
  std::map<const DeviceConfig*, std::uint32_t> gpio_sources_;
  std::map<std::string, std::uint32_t> unbound_;  // node -> source of a known device nobody bound
  std::list<DeviceConfig> unbound_configs_;        // their placeholder entries (stable addresses)
  std::list<Reader> readers_;  // list: stable addresses for the threads' references
  std::unique_ptr<UsbHotplug> hotplug_;
  std::string hotplug_note_;
  std::mutex mutex_;
  std::condition_variable wake_cv_;
  bool stopping_ = false, woken_ = false;
  std::thread monitor_;
};

}  // namespace

void InputHub::start_live() {
  if (live_) return;
  live_ = std::make_unique<LiveDevicesImpl>(snapshot(), *core_, options_);
}

}  // namespace fdvr
