#include "input/hid/usage_names.h"

#include <cstdio>

#include "input/hid/report_descriptor.h"

namespace fdvr {
namespace {

std::string hex(unsigned v, int digits) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%0*x", digits, v);
  return buf;
}

const char* desktop_name(std::uint16_t id) {
  switch (id) {
    case 0x30: return "x";
    case 0x31: return "y";
    case 0x32: return "z";
    case 0x33: return "rx";
    case 0x34: return "ry";
    case 0x35: return "rz";
    case 0x36: return "slider";
    case 0x37: return "dial";
    case 0x38: return "wheel";
    default: return nullptr;
  }
}

std::string keyboard_name(std::uint16_t id) {
  if (id >= 0x04 && id <= 0x1d) return std::string(1, char('a' + id - 0x04));
  if (id >= 0x1e && id <= 0x26) return std::string(1, char('1' + id - 0x1e));
  if (id == 0x27) return "0";
  if (id >= 0x3a && id <= 0x45) return "f" + std::to_string(id - 0x3a + 1);
  switch (id) {
    case 0x28: return "enter";
    case 0x29: return "escape";
    case 0x2a: return "backspace";
    case 0x2b: return "tab";
    case 0x2c: return "space";
    case 0x4b: return "pageup";
    case 0x4e: return "pagedown";
    case 0x4f: return "right";
    case 0x50: return "left";
    case 0x51: return "down";
    case 0x52: return "up";
    case 0xe0: return "leftctrl";
    case 0xe1: return "leftshift";
    case 0xe2: return "leftalt";
    case 0xe3: return "leftmeta";
    case 0xe4: return "rightctrl";
    case 0xe5: return "rightshift";
    case 0xe6: return "rightalt";
    case 0xe7: return "rightmeta";
    default: return "0x" + hex(id, 2);
  }
}

const char* consumer_name(std::uint16_t id) {
  switch (id) {
    case 0xb5: return "next_track";
    case 0xb6: return "previous_track";
    case 0xb7: return "stop";
    case 0xcd: return "play_pause";
    case 0xe2: return "mute";
    case 0xe9: return "volume_up";
    case 0xea: return "volume_down";
    case 0x238: return "ac_pan";
    default: return nullptr;
  }
}

}  // namespace

std::string hid_input_name(std::uint32_t usage) {
  std::uint16_t page = hid_usage_page(usage), id = hid_usage_id(usage);
  switch (page) {
    case 0x01:
      if (const char* n = desktop_name(id)) return n;
      break;
    case 0x07: return "key." + keyboard_name(id);
    case 0x09: return "button." + std::to_string(id);
    case 0x0c:
      if (const char* n = consumer_name(id)) return std::string("consumer.") + n;
      return "consumer.0x" + hex(id, 3);
    default: break;
  }
  return "usage." + hex(page, 4) + "." + hex(id, 4);
}

}  // namespace fdvr
