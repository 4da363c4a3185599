// Decoder for kernel input events (struct input_event as libevdev delivers them, or as an evemu capture
// replays them). Events are gathered until SYN_REPORT and then emitted as one frame, like the kernel means
// them. Inputs are named after the kernel codes, lower case without prefix: REL_DIAL -> "rel.dial",
// BTN_0 -> "btn.0", KEY_B -> "key.b", ABS_X -> "abs.x"; codes missing from the table are numeric
// ("key.183"). Keep in mind what evdev loses (controls.md): EV_REL events of value 0 and repeated EV_ABS
// values never arrive, so absolute inputs here hold their last value and relative inputs only move.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "input/device_event.h"
#include "input/hid/hid_decoder.h"

namespace fdvr {

// Linux event types and codes used here (linux/input-event-codes.h), so this file needs no kernel header.
namespace ev {
constexpr std::uint16_t kSyn = 0x00, kKey = 0x01, kRel = 0x02, kAbs = 0x03, kMsc = 0x04, kLed = 0x11;
constexpr std::uint16_t kSynReport = 0, kSynDropped = 3;
constexpr std::uint16_t kRelDial = 0x07, kRelWheel = 0x08;
constexpr std::uint16_t kMscPulseLed = 0x01;
constexpr std::uint16_t kBtn0 = 0x100;
}  // namespace ev

struct EvdevEvent {
  std::uint16_t type = 0, code = 0;
  std::int32_t value = 0;
  std::int64_t time_ns = 0;
};

struct EvdevAbsRange {
  std::int32_t min = 0, max = 0;
};

std::string evdev_input_name(std::uint16_t type, std::uint16_t code);

class EvdevDecoder {
 public:
  explicit EvdevDecoder(std::map<std::uint16_t, EvdevAbsRange> abs_ranges = {}) : abs_(std::move(abs_ranges)) {}

  // Feeds one kernel event; appends the frame's DeviceEvents to `out` at SYN_REPORT.
  void feed(const EvdevEvent& event, std::vector<DeviceEvent>& out);
  const DecodeCounters& counters() const { return counters_; }

 private:
  std::map<std::uint16_t, EvdevAbsRange> abs_;
  std::vector<DeviceEvent> pending_;
  DecodeCounters counters_;  // reports = frames, ignored = frames lost to SYN_DROPPED or odd events
};

// The EV_MSC/MSC_PULSELED value for the Griffin PowerMate LED (drivers/input/misc/powermate.c): static
// brightness 0..255, pulse speed 0..510 (255 normal), pulse table 0..2, pulse while asleep / awake.
std::int32_t powermate_led_value(int brightness, int pulse_speed = 255, int pulse_table = 0, bool pulse_asleep = false,
                                 bool pulse_awake = false);

}  // namespace fdvr
