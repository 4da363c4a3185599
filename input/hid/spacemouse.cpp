#include "input/hid/spacemouse.h"

#include <algorithm>

namespace fdvr {

bool is_3dconnexion_6dof(std::uint16_t vid, std::uint16_t pid) {
  static const std::uint16_t logitech_era[] = {0xc603, 0xc605, 0xc606, 0xc621, 0xc623, 0xc625, 0xc626,
                                               0xc627, 0xc628, 0xc629, 0xc62b, 0xc640};
  static const std::uint16_t modern[] = {0xc62e, 0xc62f, 0xc631, 0xc632, 0xc633, 0xc635, 0xc636,
                                         0xc638, 0xc63a, 0xc652, 0xc641, 0xc658};
  if (vid == 0x046d) return std::find(std::begin(logitech_era), std::end(logitech_era), pid) != std::end(logitech_era);
  if (vid == 0x256f) return std::find(std::begin(modern), std::end(modern), pid) != std::end(modern);
  return false;
}

namespace {
const char* const kAxisNames[6] = {"tx", "ty", "tz", "rx", "ry", "rz"};
int le16(const std::uint8_t* p) { return std::int16_t(std::uint16_t(p[0]) | std::uint16_t(p[1]) << 8); }
}  // namespace

void SpaceMouseDecoder::axes(const std::uint8_t* bytes, int first_axis, int count, std::int64_t t,
                             std::vector<DeviceEvent>& out) {
  for (int i = 0; i < count; ++i) {
    int axis = first_axis + i;
    int v = le16(bytes + 2 * i);
    // Emit every axis of every report, even unchanged: the device's reports are the heartbeat that says
    // the cap is still held, and a stuck value must be refreshed after e.g. a dropped release report.
    last_axis_[axis] = v;
    has_axis_[axis] = true;
    out.push_back({0, kAxisNames[axis], InputKind::Absolute, double(v), -kAxisRange, kAxisRange, t});
  }
}

bool SpaceMouseDecoder::decode_report(const std::uint8_t* data, std::size_t size, std::int64_t t,
                                      std::vector<DeviceEvent>& out, std::string& problem) {
  if (size == 0) {
    problem = "empty report";
    return false;
  }
  switch (data[0]) {
    case 0x01:
      if (size == 13) { axes(data + 1, 0, 6, t, out); return true; }
      if (size == 7) { axes(data + 1, 0, 3, t, out); return true; }
      problem = "motion report 1 of " + std::to_string(size) + " bytes (expected 7 or 13)";
      return false;
    case 0x02:
      if (size == 7) { axes(data + 1, 3, 3, t, out); return true; }
      problem = "rotation report 2 of " + std::to_string(size) + " bytes (expected 7)";
      return false;
    case 0x03: {
      // Bitfield length is model dependent (2 bytes SpaceNavigator .. 22+ Enterprise); 64 is a sanity cap.
      if (size < 2 || size > 65) {
        problem = "button report of " + std::to_string(size) + " bytes";
        return false;
      }
      std::vector<std::uint8_t> now(data + 1, data + size);
      std::size_t n = std::max(now.size(), buttons_.size());
      for (std::size_t bit = 0; bit < n * 8; ++bit) {
        auto get = [bit](const std::vector<std::uint8_t>& v) {
          return bit / 8 < v.size() && (v[bit / 8] >> (bit % 8) & 1);
        };
        bool was = get(buttons_), is = get(now);
        if (was != is)
          out.push_back({0, "button." + std::to_string(bit + 1), InputKind::Button, is ? 1.0 : 0.0, 0, 1, t});
      }
      buttons_ = std::move(now);
      return true;
    }
    case 0x17:
      if (size == 3 && data[1] <= 100) {
        if (battery_ != data[1]) out.push_back({0, "battery", InputKind::Absolute, double(data[1]), 0, 100, t});
        battery_ = data[1];
        return true;
      }
      problem = "battery report of " + std::to_string(size) + " bytes or level out of range";
      return false;
    default:
      // Includes 0x1c/0x1d (button-number arrays on some newer firmware, unconfirmed which): not decoded.
      problem = "unknown report ID " + std::to_string(data[0]);
      return false;
  }
}

}  // namespace fdvr
