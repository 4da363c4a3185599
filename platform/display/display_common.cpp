#include <GLES3/gl3.h>

#include <cstdlib>

#include "display.h"
#include "display_backends.h"
#include "platform/error.h"

namespace fdvr {

bool display_kind_built(DisplayKind k) {
  switch (k) {
    case DisplayKind::Auto:
    case DisplayKind::Headless: return true;
#if FOCUSDVR_HAVE_WINDOW
    case DisplayKind::Window: return true;
#endif
#if FOCUSDVR_HAVE_KMS
    case DisplayKind::Kms: return true;
#endif
    default: return false;
  }
}

std::vector<std::uint8_t> read_framebuffer_rgba(int w, int h) {
  std::vector<std::uint8_t> px(size_t(w) * size_t(h) * 4), out(px.size());
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, px.data());
  const size_t row = size_t(w) * 4;
  for (int y = 0; y < h; ++y)  // GL's first row is the bottom one
    std::copy(px.begin() + long(size_t(h - 1 - y) * row), px.begin() + long(size_t(h - y) * row), out.begin() + long(size_t(y) * row));
  return out;
}

std::unique_ptr<Display> open_display(DisplayKind kind, const DisplayOptions& o, std::string* why) {
  if (kind == DisplayKind::Auto) {
    const char* x = std::getenv("DISPLAY");
    const char* wl = std::getenv("WAYLAND_DISPLAY");
    const bool desktop = ((x && *x) || (wl && *wl)) && display_kind_built(DisplayKind::Window);
    std::string kms_why;
    const bool kms = !desktop && display_kind_built(DisplayKind::Kms) && kms_usable(o, &kms_why);
    kind = choose_display_kind(desktop, kms);
    if (why)
      *why = desktop ? "a desktop session is announced (DISPLAY/WAYLAND_DISPLAY)"
             : kms   ? "no desktop session; a DRM card has a connected connector"
                     : "no desktop session and no usable KMS output" + (kms_why.empty() ? "" : " (" + kms_why + ")");
  }
  switch (kind) {
    case DisplayKind::Headless: return open_headless_display(o);
#if FOCUSDVR_HAVE_WINDOW
    case DisplayKind::Window: return open_window_display(o);
#endif
#if FOCUSDVR_HAVE_KMS
    case DisplayKind::Kms: return open_kms_display(o);
#endif
    default: throw InputError(std::string("display \"") + to_string(kind) + "\" is not built into this program (see FOCUSDVR_WINDOW/FOCUSDVR_KMS)");
  }
}

#if !FOCUSDVR_HAVE_KMS
bool kms_usable(const DisplayOptions&, std::string* why) {
  if (why) *why = "KMS backend not built";
  return false;
}
#endif

}  // namespace fdvr
