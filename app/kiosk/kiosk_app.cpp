#include "kiosk_app.h"
#include "platform/os/monotonic_clock.h"

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <malloc.h>

#include "app/scene/scene.h"
#include "app/scene/scene_build.h"
#include "control_source.h"
#include "controls.h"
#include "first_run_scene.h"
#include "frame_renderer.h"
#include "browser_mode.h"
#include "hud.h"
#include "input_pump.h"
#include "kiosk_mode.h"
#include "pacs_access.h"
#include "platform/error.h"
#include "platform/image/image_io.h"
#include "platform/os/atomic_file.h"
#include "platform/os/service.h"
#include "platform_report.h"
#include "present_stage.h"
#include "rocking.h"
#include "sample_window.h"
#include "script.h"
#include "state_file.h"
#include "study_kiosk_mode.h"
#include "view_model.h"

namespace fdvr {

namespace {

// No scene configured: the first-run scene (first_run_scene.h), the phantom with depth of field on.
Scene load_kiosk_scene(const std::string& path, const std::vector<std::string>& overrides) {
  const std::string text = path.empty() ? first_run_scene_text() : read_scene_text(path);
  return parse_scene_text(apply_overrides(text, overrides), path.empty() ? "<built-in>" : path);
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, size_t(q * double(v.size() - 1) + 0.5))];
}

double mean_of(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / double(v.size());
}

std::string resolve_backend(const std::string& wanted) {
  if (wanted != "auto") return wanted;
  return cuda_backend_available() ? "cuda" : "cpu";
}

bool same_volume(const VolumeSpec& a, const VolumeSpec& b) {
  return a.source == b.source && a.phantom_size == b.phantom_size && a.series_uid == b.series_uid &&
         a.mapping == b.mapping && a.slope == b.slope && a.intercept == b.intercept;
}

// The kiosk: the stages of one frame, wired together. Control sources -> view model (-> frame request) ->
// frame renderer -> present stage, with the active kiosk mode asked at fixed points and the service plumbing
// (signals, watchdog, state file, state dump) around the loop.
class Kiosk {
 public:
  explicit Kiosk(const KioskOptions& o) : opt_(o), cfg_(o.config) {}
  int run();

 private:
  void start_mode();
  void load_scene();
  void start_sources(std::int64_t start);
  void handle(const ControlEvent& e, bool from_user);
  void act(const std::string& action, const ControlEvent& e);
  void pick_focus(std::int64_t now);
  void focus_along(std::int64_t now);
  void set_rocking(bool on, std::int64_t now);
  void rock_step(std::int64_t now);
  void render_frame(std::int64_t now);
  void after_present();
  void reload_config();
  void write_pending_snapshots();
  void save_image(const Image& img, const std::string& path, const char* what);
  void note(const std::string& message, std::int64_t now, double seconds);
  // The view at the size of the image region (the whole display, or the region a mode leaves the image).
  Scene current_scene() const {
    const KioskMode::ImageRegion r = image_region();
    return view_.view().scene_for(view_.controls(), r.w, r.h);
  }
  KioskMode::ImageRegion image_region() const {
    const int w = std::max(1, present_->width()), h = std::max(1, present_->height());
    return mode_ ? mode_->image_region(w, h) : KioskMode::ImageRegion{0, 0, w, h};
  }
  // A still view still shows HUD and message changes (H, a pick's result, a message running out): the image
  // already in the texture is composited again with the overlays, nothing is rendered.
  std::string overlay_key(std::int64_t now) const {
    return std::string(hud_visible_ ? "hud|" : "-|") + (help_visible_ ? "help|" : "-|") +
           (now < message_until_ns_ ? message_ : "");
  }
  void recomposite();
  HudModel hud_model() const;
  bool hud_shown() const { return hud_visible_ || help_visible_; }  // the help overlay also with the HUD hidden
  void dump_state() const;
  int refine_frames() const { return std::max(cfg_.refine_frames, view_.view().base().quality.frames); }

  KioskOptions opt_;
  KioskConfig cfg_;
  std::string backend_;
  Volume volume_;
  ViewModel view_;
  std::unique_ptr<FrameRenderer> renderer_;
  std::unique_ptr<PresentStage> present_;
  std::unique_ptr<KioskMode> mode_;  // --study: the case scenes, locked controls, the study screens
  FocusAlong along_;               // "focus along": the first of its two points (focus_tools.h)
  RockPlayer rock_;                // rocking: the converged poses and their playback (rocking.h)
  bool mode_rock_started_ = false;  // the mode's scene asked for rocking and got it
  std::int64_t last_user_ns_ = 0;  // the last input a person gave (the idle rock starts after a while without)
  SampleWindow rock_present_ms_;   // playback: upload of the kept frame, draw, HUD and present
  InputPump input_;  // the renderer works on its worker while the display's input is read (and stamped) here
  std::unique_ptr<StateSaver> saver_;
  // Control sources, polled in this order each loop.
  KeyboardMouseSource* keyboard_ = nullptr;
  ScriptSource* script_ = nullptr;
  DemoSource* demo_ = nullptr;
  std::vector<std::unique_ptr<ControlSource>> sources_;

  // Per-frame state.
  RenderParams params_;
  bool hud_visible_ = true, pick_pending_ = false;
  bool help_visible_ = false;  // help.toggle (F1, ?): keys and device controls, also over a hidden HUD
  int snapshots_pending_ = 0, snapshot_count_ = 0;
  long frames_ = 0;
  QualityLevel level_;
  double frame_ms_ = 0, render_ms_ = 0, transfer_ms_ = 0;
  std::int64_t last_frame_ns_ = 0;
  // Timing samples for the p50/p99 report, per presented frame: fixed windows of the most recent (sample_window.h).
  SampleWindow latencies_ms_, frame_times_ms_, render_times_ms_, transfer_times_ms_;
  int bad_frames_ = 0;  // frames in a row the renderer refused (see the main loop)
  std::string message_;
  std::int64_t message_until_ns_ = 0;
  std::string presented_overlay_;  // overlay_key() of what is on screen
};

void Kiosk::note(const std::string& message, std::int64_t now, double seconds) {
  message_ = message;
  message_until_ns_ = now + std::int64_t(seconds * 1e9);
}

void Kiosk::start_mode() {
  if (opt_.study_path.empty()) {
    // A store configured: the study browser (its list first, unless a scene was asked for explicitly).
    if (cfg_.intake.store_folder.empty() || opt_.browser == "off") return;
    BrowserOptions b;
    b.catalog = open_store_catalog({cfg_.intake.store_folder, cfg_.intake.settle_s, cfg_.show_patient});
    b.views_dir = cfg_.intake.store_folder + ".views";
    b.start_shown = opt_.browser != "viewer";
    b.pacs = make_pacs_access(cfg_.intake, cfg_.show_patient);
    mode_ = make_browser_mode(std::move(b));
    return;
  }
  StudyLaunch so;
  so.study_path = opt_.study_path;
  so.reader_id = opt_.study_reader;
  so.author = opt_.study_author;
  so.keyboard = parse_display_kind(cfg_.display) != DisplayKind::Headless;
  so.scene_overrides = opt_.scene_overrides;
  if (!cfg_.scene_path.empty()) so.fallback_scene_text = read_scene_text(cfg_.scene_path), so.fallback_scene_origin = cfg_.scene_path;
  so.pick = [this](double u, double v) {
    Scene s = current_scene();
    return pick_patient_point(build_render_params(s, volume_), volume_, build_transfer_table(s, volume_), u, v,
                              float(cfg_.pick_threshold));
  };
  so.current_scene = [this] { return current_scene(); };
  mode_ = make_study_mode(so);
  cfg_.state_file.clear();  // every case starts from its own view
  cfg_.demo_after_min = 0;
  cfg_.rock.after_idle_s = 0;  // a case rocks only when its study file says so
}

void Kiosk::load_scene() {
  WatchdogGrace grace;
  struct TrimAfter {  // the old volume's memory goes back to the system once the new one is in
    ~TrimAfter() { malloc_trim(0); }
  } trim;
  Scene scene = load_kiosk_scene(cfg_.scene_path, opt_.scene_overrides);
  Volume own;
  if (mode_ && mode_->take_volume(own)) {  // a mode with its own volume (a store series)
    volume_ = std::move(own);
    scene = mode_->scene();
  } else if (mode_ && mode_->has_scene()) {  // the mode's scene; its volume is kept when the next one uses the same
    const VolumeSpec old = view_.loaded() ? view_.view().base().volume : VolumeSpec{};
    scene = mode_->scene();
    if (!(view_.loaded() && same_volume(old, scene.volume))) volume_ = load_scene_volume(scene);
  } else {
    // Behind a mode's list (the browser before anything is opened) the built-in phantom is never seen: a small
    // one keeps the start fast.
    if (mode_ && !mode_->shows_image() && cfg_.scene_path.empty()) scene.volume.phantom_size = 32;
    volume_ = load_scene_volume(scene, cfg_.show_patient);  // the identity only where configured (never logged)
  }
  build_render_params(scene, volume_);  // validates the lens against the volume now, not mid-loop
  const Vec3 stenosis = first_run_focus_point();
  const bool first_run = cfg_.scene_path.empty() && !mode_ && scene.volume.source == "phantom:ct-angiography" &&
                         !scene.lens.focus_mm;  // the first run focuses on the stenosis
  const KioskMode::ImageRegion ir = image_region();
  view_.load(scene, volume_, ir.w, ir.h, first_run ? &stenosis : nullptr);
  configure_rock_controls(view_.controls(), cfg_.rock);
  if (mode_) mode_->scene_loaded(view_.controls());
  set_rocking(false, 0);
  renderer_->set_volume(volume_);
  spdlog::info("scene {}: volume {} ({}x{}x{}), {} materials", scene.origin, volume_.source, volume_.dims.x,
               volume_.dims.y, volume_.dims.z, scene.tf.materials.size());
}

void Kiosk::save_image(const Image& img, const std::string& path, const char* what) {
  try {
    write_image(img, path);
    spdlog::info("{} written to {}", what, path);
    note(std::string(what) + ": " + path, monotonic_now_ns(), 3);
  } catch (const InputError& e) {
    spdlog::error("{}", e.what());
  }
}

void Kiosk::write_pending_snapshots() {
  for (; snapshots_pending_ > 0; --snapshots_pending_) {
    char name[64];
    std::snprintf(name, sizeof name, "/snapshot_%03d.png", snapshot_count_++);
    save_image(renderer_->host_image(), cfg_.snapshot_dir + name, "snapshot");
  }
}

void Kiosk::act(const std::string& a, const ControlEvent& e) {
  if (a == "focus.pick") {
    pick_pending_ = true;
  } else if (a == "focus.along") {
    focus_along(e.time_ns);  // now, not deferred: two picks in one batch each need the pointer of their own time
  } else if (a == "snapshot") {
    // A converged view is saved as it is now (before any later event of the same batch changes it); a
    // moving one once it has converged.
    ++snapshots_pending_;
    if (view_.converged()) write_pending_snapshots();
  } else if (a == "reset") {
    view_.reset();
  } else if (a == "preset.next") {
    view_.next_preset();
  } else if (a == "hud.toggle") {
    hud_visible_ = !hud_visible_;
  } else if (a == "help.toggle") {
    // Also with the HUD hidden (a foot switch or knob box without a keyboard can open it); not for a study's
    // reader, whose screen shows only the case and its own key line.
    if (!mode_ || mode_->hud_allowed()) help_visible_ = !help_visible_;
  } else if (a.rfind("study.", 0) == 0) {
    // Study mode hook: the study library (app/study) takes these answers when --study is given.
    spdlog::info("study event {} from {}{}", a, e.source, opt_.study_path.empty() ? " (no --study: ignored)" : "");
  }
}

void Kiosk::handle(const ControlEvent& e, bool from_user) {
  if (from_user && demo_) demo_->user_input(e);  // any input returns control at once
  if (from_user) last_user_ns_ = std::max(last_user_ns_, e.time_ns);
  if (from_user && rock_.active() && stops_rocking(e.control)) view_.controls().set("camera.rock", 0);  // stops it
  if (mode_ && mode_->intercept(e)) return;      // the mode's controls, or a control locked in this trial
  ControlRegistry& controls = view_.controls();
  const bool was_sweeping = controls.value("focus.sweep") != 0;
  const double zoom_before = controls.value("camera.zoom");
  ControlOutcome out = controls.apply(e);
  if (out.changed) keep_focus_through_zoom(controls, view_.view(), zoom_before);  // the focus stays on its point
  if (!out.known) {
    if (e.control.rfind("browser.", 0) == 0) return;  // the browser's controls, without a browser: nothing to do
    spdlog::warn("unknown control \"{}\" from {}", e.control, e.source);
    return;
  }
  if (out.ignored) note("focus locked", e.time_ns, 1.5);
  if (out.changed && out.control != "camera.rock") rock_.drop();  // the poses no longer show the view
  if (!out.action.empty()) act(out.action, e);
  // The band from the view as it is now (params_ has no camera before the first frame: a sweep started by
  // the first event, e.g. a pedal pressed at start, would otherwise get a zero band).
  if ((controls.value("focus.sweep") != 0) != was_sweeping) {
    const Scene now_scene = current_scene();
    const DepthRange dr = volume_depth_range(build_camera(now_scene.camera, volume_, present_->width(), present_->height()), volume_);
    view_.sweep_toggled(was_sweeping, dr, cfg_.sweep_band_mm, cfg_.sweep_rate_hz, e.time_ns);
  }
  if (out.changed || !out.action.empty()) view_.note_unpresented(e.time_ns);
  if (out.changed || out.action == "reset" || out.action == "preset.next") view_.mark_changed(e.time_ns);
  if (mode_) mode_->observe(controls, e.time_ns);  // logs an interactive trial's control changes
}

void Kiosk::reload_config() {
  if (opt_.config_path.empty()) {
    spdlog::info("SIGHUP: no config file to reload");
    return;
  }
  try {
    KioskConfig next = load_kiosk_config(opt_.config_path);
    if (opt_.command_line) opt_.command_line(next);  // the command line still wins over the file
    const bool scene_changed = next.scene_path != cfg_.scene_path;
    const DisplayOptions& a = next.display_options, &b = cfg_.display_options;
    if (next.display != cfg_.display || a.width != b.width || a.height != b.height || a.fullscreen != b.fullscreen ||
        a.kms_card != b.kms_card || a.kms_connector != b.kms_connector || a.kms_mode != b.kms_mode)
      spdlog::warn("SIGHUP: display settings change only at a restart");
    next.display = cfg_.display;
    next.display_options = cfg_.display_options;
    cfg_ = next;
    renderer_->set_target_ms(cfg_.target_frame_ms);
    hud_visible_ = cfg_.hud_visible;
    saver_ = std::make_unique<StateSaver>(cfg_.state_file, std::int64_t(cfg_.state_debounce_ms * 1e6));
    view_.set_saver(saver_.get());
    if (scene_changed) load_scene();
    view_.restart_refinement();
    spdlog::info("SIGHUP: reloaded {}", opt_.config_path);
  } catch (const std::exception& e) {
    spdlog::error("SIGHUP: {} (keeping the running configuration)", e.what());
  }
}

// Pick-to-focus acts on the current view (full resolution, screen centre or pointer).
void Kiosk::pick_focus(std::int64_t now) {
  pick_pending_ = false;
  Scene s = current_scene();
  RenderParams full = build_render_params(s, volume_);
  const TransferTable& table = renderer_->table_for(s, volume_);
  KeyboardMouse& keys = keyboard_->keys();
  const KioskMode::ImageRegion ir = image_region();
  float px = 0.5f * float(ir.w), py = 0.5f * float(ir.h);
  if (keys.pick_at_pointer()) px = float(keys.pick_x() - ir.x), py = float(keys.pick_y() - ir.y);
  keys.clear_pick();
  const float d = pick_focus_depth(full, volume_, table, px, py, float(cfg_.pick_threshold));
  if (d > 0 && view_.controls().set("focus_distance", d)) view_.mark_changed(now);
  note(d > 0 ? "focus picked at " + std::to_string(int(std::lround(d))) + " mm" : "pick: nothing opaque there", now, 2);
}

void Kiosk::render_frame(std::int64_t now) {
  const int dw = present_->width(), dh = present_->height();
  const KioskMode::ImageRegion ir = image_region();
  const bool moving = view_.moving(now, cfg_.settle_ms);
  level_ = renderer_->level(moving);
  const int w = std::max(16, int(std::lround(ir.w * level_.scale))), h = std::max(16, int(std::lround(ir.h * level_.scale)));
  const FrameRequest request = view_.request(w, h, moving, frames_);
  RenderedFrame f = renderer_->render(request, level_, volume_, present_->presenter());
  params_ = f.params;
  render_ms_ = f.render_ms;
  transfer_ms_ = f.transfer_ms;
  const int refine = std::max(cfg_.refine_frames, request.scene.quality.frames);
  view_.frame_rendered(moving, f.accumulated_after, refine);
  if (!opt_.frames_out_dir.empty()) {
    char name[64];
    std::snprintf(name, sizeof name, "/frame_%05ld.png", frames_);
    write_image(renderer_->host_image(), opt_.frames_out_dir + name);
  }
  if (view_.converged() || view_.sweeping()) write_pending_snapshots();
  HudModel m;
  if (hud_shown()) m = hud_model(), m.refine_frames = refine;
  present_->compose({ir.x, ir.y, ir.w, ir.h}, hud_shown() ? &m : nullptr,
                    last_frame_ns_ ? double(now - last_frame_ns_) * 1e-9 : 1.0 / 60, [&] {
                      if (mode_) mode_->draw(dw, dh, monotonic_now_ns());  // on display from now (after the render)
                    });
  presented_overlay_ = overlay_key(monotonic_now_ns());
}

// The last image again with the overlays as they are now (HUD, message, the mode's screen): no render.
void Kiosk::recomposite() {
  const KioskMode::ImageRegion ir = image_region();
  const bool hud = hud_shown() && (!mode_ || mode_->shows_image());
  HudModel m;
  if (hud) m = hud_model(), m.refine_frames = refine_frames();
  present_->compose({ir.x, ir.y, ir.w, ir.h}, hud ? &m : nullptr, 1.0 / 60, [&] {
    if (mode_) mode_->draw(present_->width(), present_->height(), monotonic_now_ns());
  });
  present_->present();
  presented_overlay_ = overlay_key(monotonic_now_ns());
}

// "Focus along": a point under the pointer (or the study author's crosshair, or the screen centre); the second
// one tilts the plane of focus through both.
void Kiosk::focus_along(std::int64_t now) {
  Scene s = current_scene();
  RenderParams full = build_render_params(s, volume_);
  const TransferTable& table = renderer_->table_for(s, volume_);
  const KioskMode::ImageRegion ir = image_region();
  KeyboardMouse& keys = keyboard_->keys();
  float px = 0.5f * float(ir.w), py = 0.5f * float(ir.h);
  if (keys.pick_at_pointer()) px = float(keys.pick_x() - ir.x), py = float(keys.pick_y() - ir.y);
  keys.clear_pick();
  double u = 0, v = 0;
  if (mode_ && mode_->crosshair(&u, &v)) px = float(u * ir.w), py = float(v * ir.h);
  const FocusAlong::Result r = along_.pick(full, volume_, table, px, py, float(cfg_.pick_threshold));
  if (r.plane) {
    ControlRegistry& c = view_.controls();
    bool changed = c.set("focus_distance", r.fit.focus_mm);
    changed = c.set("focus.tilt_x", r.fit.tilt_x_deg) || changed;
    changed = c.set("focus.tilt_y", r.fit.tilt_y_deg) || changed;
    if (changed) {
      view_.mark_changed(now);
      rock_.drop();
    }
  }
  spdlog::info("{}", r.message);
  note(r.message, now, 3);
}

void Kiosk::set_rocking(bool on, std::int64_t now) {
  if (on == rock_.active()) return;
  if (on) {
    rock_.start(now);
    if (view_.sweeping()) {  // a sweeping focus would drop the poses at every frame
      view_.controls().set("focus.sweep", 0);
      view_.sweep_toggled(true, DepthRange{}, cfg_.sweep_band_mm, cfg_.sweep_rate_hz, now);
    }
  } else {
    rock_.stop();
    view_.restart_refinement();  // the screen shows a rocked pose: render the still view again
  }
  spdlog::info("rocking {}", on ? "started" : "stopped");
}

// One step of the rock (RockPlayer::step): the kiosk's renderer and present stage behind RockHost.
void Kiosk::rock_step(std::int64_t now) {
  const KioskMode::ImageRegion ir = image_region();
  const int w = ir.w, h = ir.h;
  std::int64_t shown_at = 0;
  auto compose = [&] {
    HudModel m;
    if (hud_shown()) m = hud_model(), m.refine_frames = refine_frames();
    present_->compose({ir.x, ir.y, ir.w, ir.h}, hud_shown() ? &m : nullptr,
                      last_frame_ns_ ? double(now - last_frame_ns_) * 1e-9 : 1.0 / 60, [&] {
                        if (mode_) mode_->draw(present_->width(), present_->height(), monotonic_now_ns());
                      });
    present_->present();
  };
  RockHost host;
  host.scene = [&](int sw, int sh) { return view_.view().scene_for(view_.controls(), sw, sh); };
  host.render = [&](const Scene& scene, std::uint32_t frame, bool accumulate) {
    RenderParams p = build_render_params(scene, volume_);
    renderer_->ensure_table(view_.request(w, h, false, frames_).table_key, scene, volume_);
    p.frame = frame;
    render_ms_ = renderer_->renderer().render(p, accumulate);
  };
  host.read_image = [&](Image& out) { renderer_->renderer().read_image(out); };
  host.progress = [&](int ready, int poses) {
    if (ready == poses) spdlog::info("rocking: {} poses converged, {:.1f} MB", poses, double(rock_.cache().bytes()) / 1e6);
    if (hud_shown()) compose();  // the still view stays on screen; the HUD tells how far the poses are
  };
  host.wait = [&](double s) { present_->display().wait_events(std::max(1e-3, std::min(s, cfg_.wait_timeout_ms * 1e-3))); };
  host.show = [&](const std::uint8_t* rgba, int sw, int sh) {
    const std::int64_t t0 = monotonic_now_ns();
    present_->presenter().upload_rgba8(rgba, sw, sh);
    compose();
    shown_at = monotonic_now_ns();
    rock_present_ms_.add(double(shown_at - t0) * 1e-6);
    if (!opt_.frames_out_dir.empty()) {
      Image img(sw, sh);
      for (size_t i = 0; i < img.pixels.size(); ++i)
        img.pixels[i] = {rgba[i * 4] / 255.f, rgba[i * 4 + 1] / 255.f, rgba[i * 4 + 2] / 255.f, 1.f};
      char name[64];
      std::snprintf(name, sizeof name, "/frame_%05ld.png", frames_);
      write_image(img, opt_.frames_out_dir + name);
    }
  };
  const Scene now_scene = current_scene();
  const float focus = now_scene.lens.focus_mm ? *now_scene.lens.focus_mm : view_.view().start_distance_mm();
  const int refine = std::max(cfg_.refine_frames, now_scene.quality.frames);
  if (!rock_.step(host, rock_settings(view_.controls(), cfg_.rock), focus, refine, w, h, now)) return;
  frame_ms_ = last_frame_ns_ ? double(shown_at - last_frame_ns_) * 1e-6 : 0.0;
  if (last_frame_ns_) frame_times_ms_.add(frame_ms_);
  last_frame_ns_ = shown_at;
  ++frames_;
}

// Timings of a presented frame.
void Kiosk::after_present() {
  const std::int64_t presented = monotonic_now_ns();
  if (const std::int64_t t = view_.take_unpresented()) latencies_ms_.add(double(presented - t) * 1e-6);
  frame_ms_ = last_frame_ns_ ? double(presented - last_frame_ns_) * 1e-6 : render_ms_;
  if (last_frame_ns_) frame_times_ms_.add(frame_ms_);
  render_times_ms_.add(render_ms_);
  transfer_times_ms_.add(transfer_ms_);
  last_frame_ns_ = presented;
  ++frames_;
}

HudModel Kiosk::hud_model() const {
  const ControlRegistry& c = view_.controls();
  HudModel m;
  m.patient = volume_.patient_identity;
  m.focus_mm = c.value("focus_distance");
  m.aperture_mm = c.value("aperture");
  m.half_range_mm = c.value("focus_half_range");
  m.help = help_visible_;
  m.panels = hud_visible_;
  if (help_visible_)
    for (const auto& s : sources_) s->help_devices(c, m.device_help, m.devices_absent);
  m.n_max = view_.view().base().lens.n_max;
  m.tilt_x_deg = c.value("focus.tilt_x");
  m.tilt_y_deg = c.value("focus.tilt_y");
  const DepthRange dr = volume_depth_range(params_.camera, volume_);
  m.depth_near_mm = dr.near_mm;
  m.depth_far_mm = dr.far_mm;
  m.focus_locked = c.value("focus.lock") != 0;
  m.sweeping = view_.sweeping();
  m.yaw = c.value("camera.yaw");
  m.pitch = c.value("camera.pitch");
  m.roll = c.value("camera.roll");
  m.zoom = c.value("camera.zoom");
  const int sel = int(c.value("material.select"));
  for (size_t i = 0; i < c.material_names().size(); ++i)
    m.materials.push_back({c.material_names()[i], int(std::lround(c.value("material." + std::to_string(i) + ".blur"))),
                           int(i) == sel});
  m.fbcc_mode = format_value(*c.find("fbcc.mode"), c.value("fbcc.mode"));
  m.fbcc_strength = c.value("fbcc.strength");
  m.edge = format_value(*c.find("edge.color"), c.value("edge.color"));
  const int p = int(c.value("preset.index"));
  const Scene& base = view_.view().base();
  m.preset = p < 0 ? (base.tf_preset.empty() ? "scene TF" : base.tf_preset) : preset_names()[size_t(p)];
  for (const auto& s : sources_) s->hud_devices(m.devices);
  m.backend = renderer_->renderer().device_name();
  m.frame_ms = frame_ms_;
  m.render_ms = render_ms_;
  m.scale = level_.scale;
  m.step_factor = level_.step_factor;
  const int accumulated = view_.accumulated();
  m.accumulated = accumulated;
  m.image_w = params_.camera.width;
  m.image_h = params_.camera.height;
  const int refine = refine_frames();
  char st[96];
  const RockCache& rc = rock_.cache();
  if (rock_.active() && !rc.complete())
    std::snprintf(st, sizeof st, "rocking: converging pose %d/%d", rc.ready() + 1, int(cfg_.rock.poses));
  else if (rock_.active())
    std::snprintf(st, sizeof st, "rocking, %d poses, %.0f MB", int(cfg_.rock.poses), double(rc.bytes()) / 1e6);
  else if (view_.sweeping() || accumulated == 0) std::snprintf(st, sizeof st, "moving");
  else if (accumulated < refine) std::snprintf(st, sizeof st, "refining %d/%d", accumulated, refine);
  else std::snprintf(st, sizeof st, "converged %d, idle", accumulated);
  m.state = st;
  if (monotonic_now_ns() < message_until_ns_) m.message = message_;
  return m;
}

void Kiosk::dump_state() const {
  if (opt_.dump_state_path.empty()) return;
  nlohmann::json j;
  const ControlRegistry& c = view_.controls();
  for (const ControlSpec& s : c.specs())
    if (s.kind != ControlKind::Trigger) j["controls"][s.name] = c.value(s.name);
  j["frames"] = frames_;
  j["accumulated"] = view_.accumulated();
  j["converged"] = view_.converged();
  j["display"] = present_ ? present_->display().describe() : "";
  j["backend"] = backend_;
  j["present"] = renderer_ && renderer_->presenting() ? renderer_->describe_present() : "";
  if (present_) {
    const DisplayStats ds = present_->display().stats();
    j["display_stats"] = {{"presents", ds.presents}, {"modesets", ds.modesets}, {"flips_queued", ds.flips_queued},
                          {"flips_completed", ds.flips_completed}};
  }
  // Every bound device as the HUD shows it, with its counters: how a lab or an operator sees that a device was
  // found, how often it was (re)connected and what it delivered.
  j["devices"] = nlohmann::json::array();
  for (const auto& source : sources_) source->dump_devices(j["devices"]);
  // The help overlay as it reads (whether shown or not): what each connected device's inputs do.
  {
    std::vector<HudDeviceHelp> connected;
    std::vector<std::string> absent;
    for (const auto& source : sources_) source->help_devices(c, connected, absent);
    nlohmann::json help = {{"visible", help_visible_}, {"devices", nlohmann::json::array()}, {"absent", absent}};
    for (const HudDeviceHelp& d : connected) {
      nlohmann::json rows = nlohmann::json::array();
      for (const HudHelpRow& r : d.rows) rows.push_back({{"input", r.input}, {"what", r.what}, {"active", r.active}});
      help["devices"].push_back({{"name", d.device}, {"state", d.state}, {"rows", rows}});
    }
    j["help"] = help;
  }
  auto stats = [](const SampleWindow& w) {
    const std::vector<double> v = w.values();
    return nlohmann::json{{"count", w.total()}, {"mean", mean_of(v)}, {"p50", percentile(v, 0.5)}, {"p99", percentile(v, 0.99)}};
  };
  // frame: present to present (the first frame has none); render: the backend's own timing; transfer:
  // the device frame into the texture (zero-copy) or readback + upload.
  j["timing_ms"] = {{"frame", stats(frame_times_ms_)}, {"render", stats(render_times_ms_)},
                    {"transfer", stats(transfer_times_ms_)}};
  j["image"] = {params_.camera.width, params_.camera.height};
  j["latency_ms"] = stats(latencies_ms_);
  j["snapshots"] = snapshot_count_;
  j["rocking"] = {{"active", rock_.active()}, {"poses", rock_.cache().ready()}, {"complete", rock_.cache().complete()},
                  {"bytes", rock_.cache().bytes()}, {"presented", rock_.presented()},
                  {"present_ms", stats(rock_present_ms_)}};
  if (mode_) mode_->describe([&](const std::string& k, const std::string& v) { j["mode"][k] = v; });
  // The C heap as glibc sees it: with the resident size this tells live growth (a leak, a growing container)
  // from fragmentation (the soak's memory report).
  const struct mallinfo2 mi = mallinfo2();
  j["heap"] = {{"in_use_bytes", mi.uordblks + mi.hblkhd}, {"arena_bytes", mi.arena + mi.hblkhd}};
  write_file_atomic(opt_.dump_state_path, j.dump(2) + "\n", "the state dump");  // a reader never sees half
}

// Keyboard/mouse, the input hub, the script, the idle demo: one stream, polled in this order.
void Kiosk::start_sources(std::int64_t start) {
  auto keys = std::make_unique<KeyboardMouseSource>(
      present_->display(),
      [this](const UiEvent& u) { return mode_ && mode_->on_ui_event(u, present_->width(), present_->height()); },
      [this](std::int64_t t) {
        last_user_ns_ = std::max(last_user_ns_, t);
        if (demo_) demo_->user_activity(t);
      });
  keys->keys().set_pan_scale(2.0 * view_.view().radius_mm() / image_region().h);
  keys->set_pump(&input_);
  keyboard_ = keys.get();
  sources_.push_back(std::move(keys));
  HubSourceOptions hub;
  hub.bindings_paths = cfg_.bindings_paths;
  hub.replay_paths = opt_.replay_paths;
  hub.live = cfg_.live_input && present_->display().kind() != DisplayKind::Headless;
  hub.notice = [this](const std::string& what, std::int64_t now) { note(what, now, 3); };
  if (auto h = make_hub_source(hub)) sources_.push_back(std::move(h));
  auto known_control = [&](const std::string& n) { return (mode_ && mode_->is_mode_control(n)) || view_.controls().has(n); };
  auto script = std::make_unique<ScriptSource>(opt_.script_path.empty() ? Script{} : load_script(opt_.script_path, known_control),
                                               start);
  script_ = script.get();
  sources_.push_back(std::move(script));
  if (cfg_.demo_after_min > 0) {
    auto demo = std::make_unique<DemoSource>(
        load_script(cfg_.demo_script, [&](const std::string& n) { return view_.controls().has(n); }), cfg_.demo_after_min,
        start);
    demo_ = demo.get();
    sources_.push_back(std::move(demo));
  }
}

int Kiosk::run() {
  ServiceSignals::install();  // SIGHUP reload, SIGUSR1 state dump (operations, the soak's samples), SIGTERM/INT quit

  backend_ = resolve_backend(cfg_.backend);
  renderer_ = std::make_unique<FrameRenderer>(backend_, cfg_.target_frame_ms, float(cfg_.min_scale),
                                              float(cfg_.max_step_factor));
  renderer_->set_runner([this](const std::function<void()>& work) { input_.run(present_->display(), work); });
  start_mode();  // a bad study or case scene is an error now, before the display opens
  if (!opt_.frames_out_dir.empty()) {  // --save-frames DIR: made here (with its parents) rather than refused
    std::error_code ec;
    std::filesystem::create_directories(opt_.frames_out_dir, ec);
    if (ec || !std::filesystem::is_directory(opt_.frames_out_dir))
      throw InputError("--frames-out " + opt_.frames_out_dir + ": cannot create the folder (" +
                       (ec ? ec.message() : std::string("a file of that name exists")) + ")");
  }
  // Validate the scene before touching the display (a bad file must not blank the screen), then load it for
  // the display's aspect.
  load_kiosk_scene(cfg_.scene_path, opt_.scene_overrides);
  std::string why;
  std::unique_ptr<Display> display = open_display(parse_display_kind(cfg_.display), cfg_.display_options, &why);
  const std::string display_text = display->describe();
  present_ = std::make_unique<PresentStage>(std::move(display), cfg_.hud_font_px, cfg_.hud_font, !opt_.screenshot_path.empty());
  load_scene();
  const Scene& base = view_.view().base();

  spdlog::info("display: {}{}", display_text, why.empty() ? "" : " (auto: " + why + ")");
  spdlog::info("renderer: {} on {}", backend_, renderer_->renderer().device_name());
  std::vector<std::string> warnings;
  for (const std::string& l : jetson_report(&warnings)) spdlog::info("{}", l);
  for (const std::string& w : warnings) spdlog::warn("{}", w);
  // The storage SCP a PACS pushes to, into the study store (dicom.listen). Not in study mode: a reader study is
  // blinded and shows only its cases. Stopped when run() returns.
  std::shared_ptr<void> storage_scp;
  if (cfg_.intake.listen && opt_.study_path.empty()) storage_scp = start_storage_scp(cfg_.intake);

  renderer_->start_present(parse_present_mode(opt_.present));
  hud_visible_ = cfg_.hud_visible && (!mode_ || mode_->hud_allowed());  // readers see only the case
  saver_ = std::make_unique<StateSaver>(cfg_.state_file, std::int64_t(cfg_.state_debounce_ms * 1e6));
  view_.set_saver(saver_.get());

  if (!cfg_.state_file.empty()) {
    try {
      if (auto s = read_state(cfg_.state_file)) {
        if (s->scene == base.origin) {
          view_.controls().restore(s->controls);
          spdlog::info("restored the last view from {}", cfg_.state_file);
        } else {
          spdlog::info("{} belongs to scene {}, not {}: starting from the scene's view", cfg_.state_file, s->scene, base.origin);
        }
      }
    } catch (const InputError& e) {
      spdlog::warn("{} (starting from the scene's view)", e.what());
    }
  }
  const std::int64_t start = monotonic_now_ns();
  last_user_ns_ = start;
  start_sources(start);
  view_.restart_still(start, cfg_.settle_ms);  // the first frame is a still view
  bool ready_sent = false;
  ServiceWatchdog watchdog;
  // Headless, the kiosk ends once the script (if any) has played and the view has converged; --max-frames is
  // a cap on top of that, never a reason to wait.
  const bool auto_exit = present_->display().kind() == DisplayKind::Headless && !opt_.keep_running;
  bool exited_converged = false;

  while (!ServiceSignals::quit()) {
    std::int64_t now = monotonic_now_ns();
    if (ServiceSignals::take_reload()) reload_config();
    // 1. Controls from every source, in one stream.
    bool quit = false;
    // A mode's full-screen list hides the image: nothing is rendered, and scripts need not wait for it.
    const bool image_hidden = mode_ && !mode_->shows_image();
    for (const auto& source : sources_) {
      std::vector<SourcedEvent> events;
      source->poll(now, (view_.converged() || image_hidden) && (!mode_ || mode_->settled(now)), events);
      for (const SourcedEvent& e : events) handle(e.event, e.from_user);
      if (source.get() == keyboard_ && keyboard_->keys().quit_requested()) {
        quit = true;
        break;
      }
    }
    if (quit) break;
    // SIGUSR1's dump, once the input that arrived meanwhile (e.g. during a long frame) has been applied: it shows
    // the state as of the signal, not as of the frame before.
    if (ServiceSignals::take_dump()) {
      try {
        dump_state();
      } catch (const InputError& e) {
        spdlog::error("SIGUSR1: {}", e.what());
      }
    }
    view_.advance_sweep(now);
    // 2. Pick-to-focus acts on the current view (full resolution, screen centre or pointer).
    if (pick_pending_) pick_focus(now);
    if (mode_) {  // the case clock; the next case's scene (its clock waits until that image has converged)
      mode_->tick(now, view_.converged());
      mode_->observe(view_.controls(), now);
      if (mode_->screen_changed()) recomposite();  // "answer recorded" at once, before a slow load or frame
      // A scene that asks for rocking (an interactive case with rocking = true) rocks once its image is shown.
      if (mode_->wants_rocking() && !mode_rock_started_) {
        mode_rock_started_ = true;
        view_.controls().set("camera.rock", 1);
      }
      if (mode_->take_scene_change()) {
        mode_rock_started_ = false;
        try {
          load_scene();
        } catch (const InputError& e) {  // a series that does not load must not end the kiosk
          spdlog::error("{}", e.what());
          note(e.what(), now, 5);
        }
        view_.restart_still(now, cfg_.settle_ms);
      }
    }
    // Rocking: on the control, or by itself after the configured idle time; any input stops it (handle()).
    if (cfg_.rock.after_idle_s > 0 && !rock_.active() && (!mode_ || mode_->allows_idle_rocking()) &&
        now - last_user_ns_ > std::int64_t(cfg_.rock.after_idle_s * 1e9))
      view_.controls().set("camera.rock", 1);
    set_rocking(view_.controls().value("camera.rock") != 0, now);
    // A snapshot of a converged view is the image already rendered: no extra frame (which would add a sample).
    if (view_.converged()) write_pending_snapshots();
    // 3. Render and present, or idle.
    const bool list_only = mode_ && !mode_->shows_image();
    const bool idle = (view_.converged() || list_only) && snapshots_pending_ == 0 && !view_.sweeping();
    if (idle && mode_ && mode_->needs_redraw(now)) {  // the mode's screen changed over a frozen image
      recomposite();
      if (!ready_sent) {  // a kiosk that starts on a list is ready once the list is up
        service_notify("READY=1");
        ready_sent = true;
      }
    }
    if (idle && overlay_key(now) != presented_overlay_) recomposite();  // HUD or message changed, view still
    if (rock_.active()) {
      rock_step(now);
      if (opt_.max_frames > 0 && frames_ >= opt_.max_frames) break;
    } else if (idle) {
      if (auto_exit && script_->finished() && (!mode_ || mode_->settled(now))) {  // e.g. no series still loading
        exited_converged = true;
        break;
      }
      double timeout = cfg_.wait_timeout_ms * 1e-3;
      if (mode_) timeout = std::min(timeout, mode_->seconds_until_due(now));
      for (const auto& source : sources_)
        if (const double s = source->seconds_until_due(now); s >= 0) timeout = std::min(timeout, s);
      if (watchdog.max_wait_s() >= 0) timeout = std::min(timeout, watchdog.max_wait_s());
      if (saver_ && saver_->enabled()) timeout = std::min(timeout, cfg_.state_debounce_ms * 1e-3);
      if (message_until_ns_ > now) timeout = std::min(timeout, double(message_until_ns_ - now) * 1e-9);  // clear it
      if (timeout > 0) present_->display().wait_events(timeout);
    } else {
      try {
        render_frame(now);
        bad_frames_ = 0;
      } catch (const InputError& e) {
        // A view the controls reached that the renderer refuses must not end an unattended kiosk: back to the
        // scene's start view with a message, and give up only if even that keeps failing.
        if (++bad_frames_ > 3) throw;
        spdlog::error("{} (back to the scene's start view)", e.what());
        view_.reset();
        note("That view could not be rendered: back to the start view", now, 4);
        continue;
      }
      present_->present();
      after_present();
      if (!ready_sent) {
        service_notify("READY=1");
        ready_sent = true;
      }
      if (opt_.max_frames > 0 && frames_ >= opt_.max_frames) break;
    }
    now = monotonic_now_ns();
    if (saver_) {
      try {
        saver_->maybe_save(now, view_.saved_state());
      } catch (const InputError& e) {
        spdlog::error("{}", e.what());
      }
    }
    watchdog.feed(now);
  }
  service_notify("STOPPING=1");
  if (saver_) saver_->flush(view_.saved_state());
  if (present_->has_screenshot()) save_image(present_->screenshot(), opt_.screenshot_path, "screenshot");  // HUD included
  if (exited_converged && frames_ > 0) save_image(renderer_->host_image(), cfg_.snapshot_dir + "/focusdvr-headless.png", "converged frame");
  dump_state();
  spdlog::info("present: {}; frame {:.2f} ms mean, render {:.2f} ms, transfer {:.2f} ms", renderer_->describe_present(),
               mean_of(frame_times_ms_.values()), mean_of(render_times_ms_.values()), mean_of(transfer_times_ms_.values()));
  spdlog::info("{} frames; control-to-present latency p50 {:.1f} ms, p99 {:.1f} ms over {} updates", frames_,
               percentile(latencies_ms_.values(), 0.5), percentile(latencies_ms_.values(), 0.99), latencies_ms_.total());
  return 0;
}

}  // namespace

int run_kiosk(const KioskOptions& options) { return Kiosk(options).run(); }

}  // namespace fdvr
