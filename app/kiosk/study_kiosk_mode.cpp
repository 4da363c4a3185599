#include "study_kiosk_mode.h"

#include <algorithm>
#include <tuple>

#include "study_mode.h"

namespace fdvr {

namespace {

class StudyKioskMode : public KioskMode {
 public:
  explicit StudyKioskMode(const StudyLaunch& l) : study_(options(l)), author_(l.author) {
    study_.scene();  // a bad case scene is an error now, before the display opens
    study_.set_host({l.pick, l.current_scene});
  }
  bool is_mode_control(const std::string& n) const override { return study_.is_study_control(n); }
  bool intercept(const ControlEvent& e) override { return study_.intercept(e); }
  void observe(const ControlRegistry& c, std::int64_t now) override { study_.observe(c, now); }
  bool on_ui_event(const UiEvent& u, int w, int h) override { return study_.on_ui_event(u, w, h); }
  void tick(std::int64_t now, bool converged) override { study_.tick(now, converged); }
  bool has_scene() const override { return true; }
  Scene scene() const override { return study_.scene(); }
  bool take_scene_change() override { return study_.take_scene_change(); }
  void draw(int w, int h, std::int64_t now) override { study_.draw(w, h, now); }
  bool needs_redraw(std::int64_t now) const override { return study_.needs_redraw(now); }
  double seconds_until_due(std::int64_t now) const override { return study_.seconds_until_due(now); }
  bool hud_allowed() const override { return study_.hud_allowed(); }
  ImageRegion image_region(int w, int h) const override {
    const PixelRect p = study_.layout(w, h).image;
    return {int(p.x0), int(p.y0), std::max(1, int(p.width())), std::max(1, int(p.height()))};
  }
  bool screen_changed() const override { return study_.screen_changed(); }
  bool settled(std::int64_t now) const override { return study_.settled(now); }
  bool crosshair(double* u, double* v) const override {
    if (!author_) return false;
    std::tie(*u, *v) = study_.crosshair();
    return true;
  }
  bool wants_rocking() const override { return study_.case_rocking(); }
  bool allows_idle_rocking() const override { return false; }
  void describe(std::function<void(const std::string&, const std::string&)> add) const override {
    study_.describe(add);
  }

 private:
  static StudyModeOptions options(const StudyLaunch& l) {
    StudyModeOptions so;
    so.study_path = l.study_path;
    so.reader_id = l.reader_id;
    so.author = l.author;
    so.keyboard = l.keyboard;
    so.scene_overrides = l.scene_overrides;
    so.fallback_scene_text = l.fallback_scene_text;
    so.fallback_scene_origin = l.fallback_scene_origin;
    return so;
  }
  StudyMode study_;
  bool author_;
};

}  // namespace

std::unique_ptr<KioskMode> make_study_mode(const StudyLaunch& launch) {
  return std::make_unique<StudyKioskMode>(launch);
}

}  // namespace fdvr
