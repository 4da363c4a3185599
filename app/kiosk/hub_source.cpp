// The input hub as a control source (built with the input library).
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <algorithm>

#include "binding_help.h"
#include "control_source.h"
#include "default_bindings.h"
#include "input/hub/input_hub.h"

namespace fdvr {

namespace {

class HubSource : public ControlSource {
 public:
  explicit HubSource(const HubSourceOptions& o) : notice_(o.notice) {
    std::string files;
    for (const BindingsSource& b : kiosk_bindings(o.bindings_paths)) {
      if (b.text.empty()) hub_.load_bindings(b.origin);
      else hub_.load_bindings_text(b.text, b.origin);
      files += (files.empty() ? "" : ", ") + b.origin;
    }
    spdlog::info("bindings: {}", files);
    for (const std::string& r : o.replay_paths) hub_.add_replay(r, {}, true);  // unbound: listed, not refused
    if (o.live) hub_.start_live();
  }

  void poll(std::int64_t now_ns, bool, std::vector<SourcedEvent>& out) override {
    for (const ControlEvent& e : hub_.poll(now_ns)) out.push_back({e, e.source.find("replay") == std::string::npos});
    log_device_changes(now_ns);
  }

  void dump_devices(nlohmann::json& out) const override {
    for (const DeviceStatus& d : hub_.device_status())
      out.push_back({{"name", d.name}, {"driver", d.driver}, {"path", d.path}, {"state", to_string(d.state)},
                     {"bindings", d.bindings}, {"message", d.message}, {"replay", d.replay}, {"connects", d.connects},
                     {"reports", d.reports}, {"ignored_reports", d.ignored_reports}, {"events", d.events}});
  }

  void help_devices(const ControlRegistry& controls, std::vector<HudDeviceHelp>& connected,
                    std::vector<std::string>& absent) const override {
    const std::vector<DeviceStatus> status = hub_.device_status();
    for (const DeviceConfig& d : hub_.bindings().devices) {
      const DeviceStatus* st = nullptr;
      for (const DeviceStatus& s : status)
        if (s.name == d.name && (s.state == DeviceState::Connected || s.state == DeviceState::Ended)) st = &s;
      if (!st) {
        if (std::find(absent.begin(), absent.end(), d.name) == absent.end()) absent.push_back(d.name);
        continue;
      }
      HudDeviceHelp h{d.name, st->state == DeviceState::Ended ? "replay ended" : st->replay ? "replay" : "connected", {}};
      if (!st->layer.empty()) h.state += ", " + st->layer + " mode";
      for (const BindingHelpRow& r : describe_bindings(d, controls, st->layer))
        h.rows.push_back({r.input, r.what, r.active});
      connected.push_back(std::move(h));
    }
  }

  void hud_devices(std::vector<HudDevice>& out) const override {
    for (const DeviceStatus& d : hub_.device_status())
      out.push_back({d.name, std::string(to_string(d.state)) + " - " + d.bindings +
                                 (d.layer.empty() ? "" : ", " + d.layer + " mode")});
  }

 private:
  // Each device's arrival and departure, named with its bindings file (or "no bindings"), in the log and for
  // a few seconds on the HUD.
  void log_device_changes(std::int64_t now) {
    const std::vector<DeviceStatus> st = hub_.device_status();
    states_.resize(st.size(), {DeviceState::Waiting, 0});
    for (size_t i = 0; i < st.size(); ++i) {
      const DeviceStatus& d = st[i];
      if (d.state == states_[i].first && d.connects == states_[i].second) continue;
      states_[i] = {d.state, d.connects};
      if (d.state != DeviceState::Connected && d.state != DeviceState::Disconnected && d.state != DeviceState::Failed)
        continue;
      const std::string what = d.name + " " + to_string(d.state) + " (" + d.bindings + ")";
      if (d.state == DeviceState::Failed) spdlog::warn("device {} at {} [{}]: {}", what, d.path, d.driver, d.message);
      else if (d.state == DeviceState::Connected)
        spdlog::info("device {} at {} [{}] (connection {})", what, d.path, d.driver, d.connects);
      else spdlog::info("device {} at {} [{}]", what, d.path, d.driver);
      if (notice_) notice_(what, now);
    }
  }

  InputHub hub_;
  std::function<void(const std::string&, std::int64_t)> notice_;
  std::vector<std::pair<DeviceState, long>> states_;  // state and connection count as last logged, per entry
};

}  // namespace

std::unique_ptr<ControlSource> make_hub_source(const HubSourceOptions& options) {
  if (!options.live && options.replay_paths.empty()) return nullptr;
  return std::make_unique<HubSource>(options);
}

}  // namespace fdvr
