// 3Dconnexion 3D mice over hidraw. Two report layouts exist and are told apart per report by ID and
// length (as Blender does), so one decoder serves every model:
//   split:    ID 1, 7 bytes = X Y Z;  ID 2, 7 bytes = Rx Ry Rz   (SpaceNavigator, SpaceExplorer, Pro wired...)
//   combined: ID 1, 13 bytes = X Y Z Rx Ry Rz                    (SpaceMouse Wireless, Enterprise...)
// values little-endian int16, declared range -350..350 (units can exceed it: bindings clamp);
// ID 3 = button bitfield (bit n -> "button.<n+1>", matching HID Button usage n+1);
// ID 0x17 = battery percent (wireless); output ID 4 = LED.
// The axes are cap *deflection* (rate control), not motion deltas, so the decoder emits Absolute events
// named tx ty tz rx ry rz in the raw HID frame (+X right, +Y toward the user, +Z down; +Rz clockwise
// seen from above); the binding layer holds the last value and integrates it over frame time.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "input/hid/hid_decoder.h"

namespace fdvr {

// True for the vendor/product IDs of 6-DOF 3Dconnexion devices (controls.md table; CadMouse and
// keyboards excluded). 256f:c641 and 256f:c658 are of unconfirmed identity and are accepted as 3D mice.
bool is_3dconnexion_6dof(std::uint16_t vid, std::uint16_t pid);

class SpaceMouseDecoder : public HidDecoder {
 public:
  static constexpr double kAxisRange = 350.0;
  std::vector<std::uint8_t> led_report(bool on) const override { return {0x04, std::uint8_t(on ? 1 : 0)}; }

 protected:
  bool decode_report(const std::uint8_t* data, std::size_t size, std::int64_t time_ns, std::vector<DeviceEvent>& out,
                     std::string& problem) override;

 private:
  void axes(const std::uint8_t* bytes, int first_axis, int count, std::int64_t t, std::vector<DeviceEvent>& out);
  std::vector<std::uint8_t> buttons_;  // last button bitfield
  std::array<int, 6> last_axis_{};
  std::array<bool, 6> has_axis_{};
  int battery_ = -1;
};

}  // namespace fdvr
