// Contour ShuttleXpress (0b33:0020), ShuttlePRO v2 (0b33:0030) and ShuttlePRO v1 (0b33:0010 or 0011,
// sources disagree) over hidraw: 5-byte reports without report ID
//   byte 0  shuttle ring, int8 -7..+7, 0 = centre (absolute, spring-return) -> Absolute "shuttle"
//   byte 1  jog wheel, uint8 counter +1 per detent clockwise, wraps 255<->0 -> Relative "jog"
//   byte 2  unused
//   3-4     buttons, uint16 LE: Xpress buttons 1-5 = bits 4-8, PRO bits 0..14 -> Button "button.<n>"
// Through hidraw the ring's return to centre and a jog counter at 0 are seen (evdev drops both).
#pragma once

#include <cstdint>

#include "input/hid/hid_decoder.h"

namespace fdvr {

enum class ShuttleModel { Xpress, ProV1, ProV2 };

// Model for a Contour vendor/product ID; returns false when the ID is not a known shuttle.
bool contour_shuttle_model(std::uint16_t vid, std::uint16_t pid, ShuttleModel& model);

class ShuttleDecoder : public HidDecoder {
 public:
  explicit ShuttleDecoder(ShuttleModel model) : model_(model) {}

 protected:
  bool decode_report(const std::uint8_t* data, std::size_t size, std::int64_t time_ns, std::vector<DeviceEvent>& out,
                     std::string& problem) override;

 private:
  ShuttleModel model_;
  bool has_last_ = false;
  int last_ring_ = 0;
  std::uint8_t last_jog_ = 0;
  std::uint16_t last_buttons_ = 0;
};

}  // namespace fdvr
