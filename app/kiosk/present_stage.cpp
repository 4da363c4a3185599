#include "present_stage.h"

namespace fdvr {

PresentStage::PresentStage(std::unique_ptr<Display> display, double hud_font_px, const std::string& hud_font,
                           bool keep_screenshot)
    : display_(std::move(display)), presenter_(std::make_unique<GlPresenter>()),
      hud_(std::make_unique<Hud>(hud_font_px, hud_font)), keep_screenshot_(keep_screenshot) {}

void PresentStage::compose(const Region& r, const HudModel* hud, double dt_s, const std::function<void()>& overlay) {
  const int w = width(), h = height();
  presenter_->draw(display_->framebuffer(), w, h, r.x, r.y, r.w, r.h);
  // The HUD's panels in the rows of the image: a mode's bands above and below it (the study author's question
  // and state) stay clear; the mode's screen comes after, over the HUD (the author's question editor).
  if (hud) hud_->draw(*hud, w, h, dt_s, r.y, r.y + r.h);
  if (overlay) overlay();
  // A screenshot is the framebuffer before the swap (afterwards its contents are undefined).
  if (keep_screenshot_) screenshot_ = read_framebuffer_rgba(w, h), shot_w_ = w, shot_h_ = h;
}

Image PresentStage::screenshot() const {
  Image shot(shot_w_, shot_h_);
  const std::vector<std::uint8_t>& px = screenshot_;
  for (size_t i = 0; i < shot.pixels.size(); ++i)
    shot.pixels[i] = {px[i * 4] / 255.f, px[i * 4 + 1] / 255.f, px[i * 4 + 2] / 255.f, 1.f};
  return shot;
}

}  // namespace fdvr
