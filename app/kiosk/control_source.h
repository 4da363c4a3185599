// Where control events come from. Every source (keyboard/mouse, the input hub's hardware, the --script, the
// idle demo) sits behind this one interface; the loop polls them in a fixed order into one stream, and the
// view model applies that stream. A source says whether its events are the user's (which ends the demo and
// counts as activity), how soon it has something due (the idle wait), and what the HUD lists for it.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "controls.h"
#include "hud.h"
#include "input_pump.h"
#include "input/control_event.h"
#include "keyboard_mouse.h"
#include "platform/display/display.h"
#include "script.h"

namespace fdvr {

struct SourcedEvent {
  ControlEvent event;
  bool from_user = false;  // a person did it (not a script, replay or demo)
};

class ControlSource {
 public:
  virtual ~ControlSource() = default;
  // Appends the events due at `now_ns`; `converged`: the view has finished refining (scripts wait on it).
  virtual void poll(std::int64_t now_ns, bool converged, std::vector<SourcedEvent>& out) = 0;
  // Seconds until this source has something due (for the idle wait); negative: nothing scheduled.
  virtual double seconds_until_due(std::int64_t now_ns) const {
    (void)now_ns;
    return -1;
  }
  // Whether it has played everything it will (scripts); live sources are always finished.
  virtual bool finished() const { return true; }
  virtual void hud_devices(std::vector<HudDevice>& out) const { (void)out; }
  // The help overlay: what each connected device's bound inputs do (controls: for the units), and the names
  // of bound devices that are not connected.
  virtual void help_devices(const ControlRegistry& controls, std::vector<HudDeviceHelp>& connected,
                            std::vector<std::string>& absent) const {
    (void)controls, (void)connected, (void)absent;
  }
  // Appends one object per device (name, driver, path, state, counters) to the state dump's "devices" array.
  virtual void dump_devices(nlohmann::json& out) const { (void)out; }
};

// Keyboard and mouse of the display. UiEvents go to `intercept` first (the active kiosk mode's screens);
// those it consumes count as user activity through `on_consumed` and produce no control event.
class KeyboardMouseSource : public ControlSource {
 public:
  KeyboardMouseSource(Display& display, std::function<bool(const UiEvent&)> intercept,
                      std::function<void(std::int64_t)> on_consumed)
      : display_(display), intercept_(std::move(intercept)), on_consumed_(std::move(on_consumed)) {}
  void poll(std::int64_t now_ns, bool converged, std::vector<SourcedEvent>& out) override;
  void hud_devices(std::vector<HudDevice>& out) const override;
  KeyboardMouse& keys() { return keyboard_; }
  // Events come from `pump` (stamped while frames render: input_pump.h) rather than straight from the display.
  void set_pump(InputPump* pump) { pump_ = pump; }

 private:
  Display& display_;
  InputPump* pump_ = nullptr;
  std::function<bool(const UiEvent&)> intercept_;
  std::function<void(std::int64_t)> on_consumed_;
  KeyboardMouse keyboard_;
};

// The --script file, played once against the kiosk's clock.
class ScriptSource : public ControlSource {
 public:
  ScriptSource(Script script, std::int64_t start_ns) : player_(std::move(script), start_ns) {}
  void poll(std::int64_t now_ns, bool converged, std::vector<SourcedEvent>& out) override;
  double seconds_until_due(std::int64_t now_ns) const override;
  bool finished() const override { return player_.finished(); }
  void hud_devices(std::vector<HudDevice>& out) const override;

 private:
  ScriptPlayer player_;
};

// The idle demo: after `after_min` minutes without user input, `script` plays in a loop until any user input.
class DemoSource : public ControlSource {
 public:
  DemoSource(Script script, double after_min, std::int64_t start_ns)
      : script_(std::move(script)), after_min_(after_min), last_user_ns_(start_ns) {}
  void poll(std::int64_t now_ns, bool converged, std::vector<SourcedEvent>& out) override;
  void hud_devices(std::vector<HudDevice>& out) const override;
  // Any user input returns control at once.
  void user_input(const ControlEvent& e);
  void user_activity(std::int64_t t_ns) { last_user_ns_ = t_ns; }

 private:
  Script script_;
  double after_min_;
  std::int64_t last_user_ns_;
  ScriptPlayer player_;
  bool active_ = false;
};

// The input hub (hardware controls and --replay captures) through the bindings files. Built only with the
// input library: the build picks hub_source.cpp or hub_source_none.cpp once.
struct HubSourceOptions {
  std::vector<std::string> bindings_paths;  // scene.bindings (default_bindings.h)
  std::vector<std::string> replay_paths;
  bool live = false;                        // open the hardware (window and KMS displays)
  // A device arrived or left: the line the HUD shows for a few seconds.
  std::function<void(const std::string& what, std::int64_t now_ns)> notice;
};
// Null when there is nothing to read (no live devices wanted, no replays). InputError for a bad bindings file
// or capture, or for --replay in a build without the input hub.
std::unique_ptr<ControlSource> make_hub_source(const HubSourceOptions& options);

}  // namespace fdvr
