#include "input/hid/shuttle.h"

namespace fdvr {

bool contour_shuttle_model(std::uint16_t vid, std::uint16_t pid, ShuttleModel& model) {
  if (vid != 0x0b33) return false;
  switch (pid) {
    case 0x0020: model = ShuttleModel::Xpress; return true;
    case 0x0030: model = ShuttleModel::ProV2; return true;
    case 0x0010: case 0x0011: model = ShuttleModel::ProV1; return true;
    default: return false;
  }
}

bool ShuttleDecoder::decode_report(const std::uint8_t* data, std::size_t size, std::int64_t t,
                                   std::vector<DeviceEvent>& out, std::string& problem) {
  if (size != 5) {
    problem = "report of " + std::to_string(size) + " bytes (expected 5)";
    return false;
  }
  int ring = std::int8_t(data[0]);
  if (ring < -7 || ring > 7) {
    problem = "shuttle position " + std::to_string(ring) + " outside -7..7";
    return false;
  }
  std::uint8_t jog = data[1];
  std::uint16_t buttons = std::uint16_t(data[3] | data[4] << 8);

  if (!has_last_ || ring != last_ring_) out.push_back({0, "shuttle", InputKind::Absolute, double(ring), -7, 7, t});
  if (has_last_) {
    int delta = std::int8_t(std::uint8_t(jog - last_jog_));  // wrap-around: 255 -> 0 is +1
    if (delta != 0) out.push_back({0, "jog", InputKind::Relative, double(delta), 0, 0, t});
  }
  int first_bit = model_ == ShuttleModel::Xpress ? 4 : 0;
  int count = model_ == ShuttleModel::Xpress ? 5 : model_ == ShuttleModel::ProV2 ? 15 : 13;
  for (int i = 0; i < count; ++i) {
    bool was = last_buttons_ >> (first_bit + i) & 1, is = buttons >> (first_bit + i) & 1;
    if (was != is) out.push_back({0, "button." + std::to_string(i + 1), InputKind::Button, is ? 1.0 : 0.0, 0, 1, t});
  }
  has_last_ = true;
  last_ring_ = ring;
  last_jog_ = jog;
  last_buttons_ = buttons;
  return true;
}

}  // namespace fdvr
