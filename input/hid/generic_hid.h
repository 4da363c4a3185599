// The descriptor-driven decoder for devices focusdvr has no dedicated code for: knob boxes, foot pedals,
// volume knobs, radial controllers. It reads the fields from the report descriptor and exposes
//   relative fields (dials, wheels)             -> Relative events, only when non-zero
//   absolute variable fields (axes, sliders)    -> Absolute events with the logical (or physical) range
//   0..1 variable fields (buttons, consumer bits, modifier keys) and array fields (keyboard keys,
//   consumer-key arrays)                        -> Button press/release events on change
// Inputs are named by usage (input/hid/usage_names.h); a bindings file can rename them and override the
// descriptor where it lies (3Dconnexion declares absolute deflection as Relative; a jog wheel may be an
// absolute wrap-around counter).
#pragma once

#include <map>
#include <set>
#include <string>
#include <vector>

#include "input/hid/hid_decoder.h"
#include "input/hid/report_descriptor.h"

namespace fdvr {

struct GenericHidOptions {
  std::map<std::string, std::string> rename;  // descriptor name -> bindings name ("dial" -> "knob")
  std::set<std::string> force_relative;       // treat these absolute fields as deltas
  std::set<std::string> force_absolute;       // treat these "relative" fields as positions
  std::set<std::string> counters;             // absolute wrap-around counters: emit the wrapped difference
  bool physical_units = false;                // scale values by the physical range and unit exponent
};

struct HidInputInfo {
  std::string name;
  InputKind kind;
  double min = 0, max = 0;
  std::uint8_t report_id = 0;
};

class GenericHidDecoder : public HidDecoder {
 public:
  explicit GenericHidDecoder(ReportDescriptor descriptor, GenericHidOptions options = {});

  // What this decoder will report, for the monitor and for checking a bindings file against a device.
  std::vector<HidInputInfo> inputs() const;
  const ReportDescriptor& descriptor() const { return descriptor_; }
  std::vector<std::uint8_t> led_report(bool on) const override;

 protected:
  bool decode_report(const std::uint8_t* data, std::size_t size, std::int64_t time_ns, std::vector<DeviceEvent>& out,
                     std::string& problem) override;

 private:
  enum class Mode { Relative, Absolute, Counter, Button };
  struct Channel {  // one element of a Variable field
    std::size_t field;
    std::uint32_t element;
    std::string name;
    Mode mode;
    double scale = 1.0, offset = 0.0;  // value = raw * scale + offset
    double min = 0, max = 0;
    bool has_last = false;
    std::int64_t last = 0;
  };
  struct ArrayChannel {  // an Array field: the set of usages currently pressed
    std::size_t field;
    std::set<std::uint32_t> pressed;
  };
  std::string name_for(std::uint32_t usage) const;

  ReportDescriptor descriptor_;
  GenericHidOptions options_;
  std::vector<Channel> channels_;
  std::vector<ArrayChannel> arrays_;
};

// A HID radial controller (Surface Dial kind, usage page 0x01 usage 0x0E): the generic decoder with the
// dial in physical units (degrees, positive clockwise). Throws InputError when the descriptor has no Dial.
GenericHidDecoder make_radial_decoder(ReportDescriptor descriptor, GenericHidOptions options = {});

}  // namespace fdvr
