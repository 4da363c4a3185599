// A place to show frames: a full-screen KMS output, a desktop window, or an off-screen EGL surface. Every
// backend gives the caller a current GLES 3 context whose default framebuffer (or FBO) is what present() shows,
// plus the user's keyboard and pointer input as backend-neutral UiEvents. The kiosk never knows which it has.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace fdvr {

enum class DisplayKind { Auto, Kms, Window, Headless };
DisplayKind parse_display_kind(const std::string& name);  // throws InputError listing the choices
const char* to_string(DisplayKind kind);

// Keys the kiosk binds. Values are GLFW's key codes (printable keys are their upper-case ASCII), so the
// window backend passes them through; other backends translate into the same codes.
namespace keys {
constexpr int Space = 32, Minus = 45, Slash = 47, Equal = 61, LeftBracket = 91, RightBracket = 93, Backspace = 259,
              Escape = 256, Enter = 257, Tab = 258, Right = 262, Left = 263, Down = 264, Up = 265, PageUp = 266,
              PageDown = 267, Home = 268, End = 269, Delete = 261, F1 = 290, F12 = 301, KpAdd = 334,
              KpSubtract = 333, KpEnter = 335;
constexpr int ModShift = 1, ModControl = 2, ModAlt = 4;
}  // namespace keys

struct UiEvent {
  enum Type { KeyDown, KeyRepeat, KeyUp, ButtonDown, ButtonUp, PointerMove, Scroll, CloseRequest, Text } type;
  int key = 0;          // keys:: code (KeyDown/Repeat/Up) or button 0 left, 1 right, 2 middle
  int mods = 0;         // keys::Mod* bits
  double x = 0, y = 0;  // pointer position in framebuffer pixels (all pointer events), or scroll offsets
  std::int64_t time_ns = 0;  // CLOCK_MONOTONIC
  // Text: the character typed, after the keyboard layout, dead keys and compose (the window system's text
  // input; it comes besides the key's KeyDown). Only the window backend has it.
  char32_t text = 0;
};

struct DisplayOptions {
  int width = 1280, height = 800;  // window and headless size; KMS uses the mode's size
  bool fullscreen = false;         // window backend: full screen on the primary monitor
  std::string title = "focusdvr";
  std::string kms_card;            // e.g. /dev/dri/card0; empty: the first card with a connected connector
  std::string kms_connector;       // e.g. HDMI-A-1; empty: the first connected connector
  std::string kms_mode = "preferred";  // preferred | WIDTHxHEIGHT | WIDTHxHEIGHT@HZ
};

// What a backend counts while it runs (the state dump reports it): on KMS, modesets and page flips, so a flip
// that never completes (a hung vblank) shows as a gap between flips queued and completed.
struct DisplayStats {
  std::uint64_t presents = 0;
  std::uint64_t modesets = 0;         // KMS: drmModeSetCrtc (the first frame)
  std::uint64_t flips_queued = 0;     // KMS: drmModePageFlip accepted
  std::uint64_t flips_completed = 0;  // KMS: flip events received (vblank reached)
};

class Display {
 public:
  virtual ~Display() = default;
  virtual DisplayKind kind() const = 0;
  virtual int width() const = 0;   // framebuffer size in pixels
  virtual int height() const = 0;
  // The GL framebuffer object to draw into: 0 (the window/scan-out surface) except for headless's FBO.
  virtual unsigned framebuffer() const { return 0; }
  // Shows what was drawn into the framebuffer: swap with interval 1 (window), a page flip that waits for
  // vblank (KMS), or glFinish (headless, where nobody watches).
  virtual void present() = 0;
  // Input since the last call; never blocks.
  virtual std::vector<UiEvent> poll_events() = 0;
  // Blocks until input arrives or `timeout_s` passes: how the kiosk idles without rendering.
  virtual void wait_events(double timeout_s) = 0;
  // EGL/GL vendor, renderer and version, and the mode: for the start-up log and the HUD.
  virtual std::string describe() const = 0;
  virtual DisplayStats stats() const { return {}; }
};

// Opens the backend; `kind` Auto picks (see choose_display_kind). Throws std::runtime_error naming what failed
// (no EGL, no connected connector, no DISPLAY...). `why` receives the reason an Auto choice was made.
std::unique_ptr<Display> open_display(DisplayKind kind, const DisplayOptions& options, std::string* why = nullptr);

// The Auto rule as a pure function: a window where a desktop session is announced, else KMS where a card
// has a connected connector, else headless.
DisplayKind choose_display_kind(bool has_desktop_session, bool kms_usable);

// Backends that exist in this build (KMS and window are optional at build time).
bool display_kind_built(DisplayKind kind);

// Reads the current framebuffer (what the next present() would show) as top-row-first RGBA8.
std::vector<std::uint8_t> read_framebuffer_rgba(int width, int height);

}  // namespace fdvr
