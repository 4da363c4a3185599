// The present stage: the rendered texture on the display (GlPresenter, fitted and upscaled), the HUD and the
// active mode's screens over it, the framebuffer screenshot when one was asked for, and the swap.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "hud.h"
#include "kernels/image.h"
#include "platform/display/display.h"
#include "platform/display/gl_presenter.h"

namespace fdvr {

class PresentStage {
 public:
  // `display` is open; the presenter and the HUD are created on its GL context.
  PresentStage(std::unique_ptr<Display> display, double hud_font_px, const std::string& hud_font, bool keep_screenshot);

  Display& display() { return *display_; }
  const Display& display() const { return *display_; }
  GlPresenter& presenter() { return *presenter_; }
  int width() const { return display_->width(); }
  int height() const { return display_->height(); }

  // Draws the current texture into the region (x, y, w, h) of the framebuffer (top-left origin; the rest
  // black); then the HUD (when `hud` is set) and `overlay` (a mode's screens) over it.
  struct Region {
    int x = 0, y = 0, w = 1, h = 1;
  };
  void compose(const Region& image, const HudModel* hud, double dt_s, const std::function<void()>& overlay);
  void present() { display_->present(); }
  // The last composed framebuffer (HUD included) as an image, or an empty one when none was kept.
  bool has_screenshot() const { return !screenshot_.empty(); }
  Image screenshot() const;

 private:
  std::unique_ptr<Display> display_;
  std::unique_ptr<GlPresenter> presenter_;
  std::unique_ptr<Hud> hud_;
  bool keep_screenshot_;
  std::vector<std::uint8_t> screenshot_;
  int shot_w_ = 0, shot_h_ = 0;
};

}  // namespace fdvr
