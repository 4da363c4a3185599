// Helpers shared by the input tests.
#pragma once

#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "input/device_event.h"

namespace fdvr::test {

inline std::vector<std::uint8_t> hex_bytes(const std::string& text) {
  std::vector<std::uint8_t> out;
  std::istringstream in(text);
  std::string w;
  while (in >> w) out.push_back(std::uint8_t(std::stoul(w, nullptr, 16)));
  return out;
}

inline std::string fixture(const std::string& name) { return std::string(FOCUSDVR_INPUT_FIXTURES) + "/" + name; }
inline std::string shipped_bindings(const std::string& name) {
  return std::string(FOCUSDVR_INPUT_CONFIG) + "/bindings/" + name;
}

inline const DeviceEvent* find_event(const std::vector<DeviceEvent>& events, const std::string& input) {
  for (const DeviceEvent& e : events)
    if (e.input == input) return &e;
  return nullptr;
}

// The SpaceNavigator descriptor's first 112 bytes (controls reference 1.2) plus the closing c0.
inline std::vector<std::uint8_t> spacenavigator_descriptor() {
  return hex_bytes(
      "05 01 09 08 a1 01 a1 00 85 01 16 a2 fe 26 5e 01 36 88 fa 46 78 05 55 0c 65 11 09 30 09 31 09 32 "
      "75 10 95 03 81 06 c0 a1 00 85 02 09 33 09 34 09 35 75 10 95 03 81 06 c0 a1 02 85 03 05 01 05 09 "
      "19 01 29 02 15 00 25 01 35 00 45 01 75 01 95 02 81 02 95 0e 81 03 c0 a1 02 85 04 05 08 09 4b 15 "
      "00 25 01 95 01 75 01 91 02 95 01 75 07 91 03 c0 c0");
}

// The boot keyboard descriptor of HID 1.11 Appendix B.1 (what keyboard-style foot pedals such as the
// PCsensor units present): modifier bits, a reserved byte, LED output bits, six key-code array slots.
inline std::vector<std::uint8_t> boot_keyboard_descriptor() {
  return hex_bytes(
      "05 01 09 06 a1 01 05 07 19 e0 29 e7 15 00 25 01 75 01 95 08 81 02 95 01 75 08 81 01 95 05 75 01 "
      "05 08 19 01 29 05 91 02 95 01 75 03 91 01 95 06 75 08 15 00 25 65 05 07 19 00 29 65 81 00 c0");
}

// A knob box no one wrote code for: report 1 = a relative Dial (int8) and two buttons, report 2 = a
// 10-bit absolute slider and a consumer-key array (16-bit usage codes).
inline std::vector<std::uint8_t> synthetic_knob_box_descriptor() {
  return hex_bytes(
      "05 0c 09 01 a1 01 "              // Consumer Control application
      "85 01 05 01 09 37 15 81 25 7f 75 08 95 01 81 06 "  // Dial, -127..127, Data,Var,Rel
      "05 09 19 01 29 02 15 00 25 01 75 01 95 02 81 02 75 06 95 01 81 03 "  // 2 buttons + pad
      "85 02 05 01 09 36 15 00 26 ff 03 75 0a 95 01 81 02 75 06 95 01 81 03 "  // Slider 0..1023
      "05 0c 19 00 2a ff 03 15 00 26 ff 03 75 10 95 01 81 00 "  // consumer usage array
      "c0");
}

}  // namespace fdvr::test
