// A kiosk mode: something that takes over part of the kiosk on top of the usual view (the reader study, the
// study browser). The loop asks the active mode, at fixed points of the data flow, whether it takes an input,
// which scene to show, and what to draw over the image. Without a mode the kiosk is the plain viewer.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>

#include "app/scene/scene.h"
#include "controls.h"
#include "input/control_event.h"
#include "kernels/volume.h"
#include "platform/display/display.h"

namespace fdvr {

class KioskMode {
 public:
  virtual ~KioskMode() = default;

  // Names the mode adds to the script vocabulary (besides config/controls.md).
  virtual bool is_mode_control(const std::string& name) const = 0;
  // Before the control registry sees an event: true when the mode took it (its own controls) or refused it
  // (a locked view), so the kiosk must not apply it.
  virtual bool intercept(const ControlEvent& e) = 0;
  // After control changes (each event, and once a loop): the mode sees the controls as they are now.
  virtual void observe(const ControlRegistry& controls, std::int64_t now_ns) = 0;
  // Keyboard, mouse and touch go here first; true when consumed.
  virtual bool on_ui_event(const UiEvent& u, int fb_w, int fb_h) = 0;
  // Every loop, after the controls.
  virtual void tick(std::int64_t now_ns, bool view_converged) = 0;

  // The scene to show (the mode decides the volume and start view); take_scene_change() is true once after
  // it changed, and the kiosk then loads it.
  virtual bool has_scene() const = 0;
  virtual Scene scene() const = 0;
  virtual bool take_scene_change() = 0;
  // A mode that brings its own volume (the browser's store series): loads it now (the kiosk holds the watchdog
  // grace meanwhile) and hands it over; false: the kiosk loads the scene's volume itself.
  virtual bool take_volume(Volume& out) {
    (void)out;
    return false;
  }
  // After the kiosk loaded the mode's scene: the controls start from it; a mode may restore saved values.
  virtual void scene_loaded(ControlRegistry& controls) { (void)controls; }

  // Drawing over the presented image, and redraws the mode needs over a frozen image.
  virtual void draw(int w, int h, std::int64_t now_ns) = 0;
  virtual bool needs_redraw(std::int64_t now_ns) const = 0;
  virtual double seconds_until_due(std::int64_t now_ns) const = 0;
  // Whether the lens/view HUD may be shown, and whether the image is rendered at all (a full-screen list is
  // drawn without the volume behind it).
  virtual bool hud_allowed() const = 0;
  virtual bool shows_image() const { return true; }
  // Where the rendered image goes in a w x h framebuffer (top-left origin): the whole of it, or a region the
  // mode's screens surround but never cover (the reader study's image at its image_aspect).
  struct ImageRegion {
    int x = 0, y = 0, w = 1, h = 1;
  };
  virtual ImageRegion image_region(int w, int h) const { return {0, 0, w, h}; }
  // True when what the mode shows has changed since it last drew: the kiosk presents it at once (before a
  // slow load or frame), e.g. the study's "answer recorded".
  virtual bool screen_changed() const { return false; }
  // Whether a script's `converged` may act now: the mode's screen is on display and steady (a scripted
  // reader answers what it sees, as a person would).
  virtual bool settled(std::int64_t now_ns) const {
    (void)now_ns;
    return true;
  }
  // Where "focus along" picks when the mode has its own pointer (the study author's crosshair, 0..1 of the
  // image); false: the kiosk's pointer or the screen centre.
  virtual bool crosshair(double* u, double* v) const {
    (void)u, (void)v;
    return false;
  }
  // The current scene asks for rocking once its image is shown (an interactive study case with rocking = true).
  virtual bool wants_rocking() const { return false; }
  // Whether the idle rock may start by itself (a study case rocks only when its file says so).
  virtual bool allows_idle_rocking() const { return true; }

  // Lines for the state dump (--dump-state): the mode's own state.
  virtual void describe(std::function<void(const std::string& key, const std::string& value)> add) const {
    (void)add;
  }
};

}  // namespace fdvr
