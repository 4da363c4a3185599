// The pure parts of display selection (no EGL): names and the Auto rule.
#include "display.h"
#include "platform/error.h"

namespace fdvr {

DisplayKind parse_display_kind(const std::string& name) {
  if (name == "auto") return DisplayKind::Auto;
  if (name == "kms") return DisplayKind::Kms;
  if (name == "window") return DisplayKind::Window;
  if (name == "headless") return DisplayKind::Headless;
  throw InputError("display \"" + name + "\": expected auto, kms, window or headless");
}

const char* to_string(DisplayKind k) {
  switch (k) {
    case DisplayKind::Auto: return "auto";
    case DisplayKind::Kms: return "kms";
    case DisplayKind::Window: return "window";
    case DisplayKind::Headless: return "headless";
  }
  return "?";
}

DisplayKind choose_display_kind(bool has_desktop_session, bool kms_usable) {
  if (has_desktop_session) return DisplayKind::Window;
  if (kms_usable) return DisplayKind::Kms;
  return DisplayKind::Headless;
}

}  // namespace fdvr
