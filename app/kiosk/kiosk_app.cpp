#include "kiosk_app.h"

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <malloc.h>
#include <time.h>

#include "app/scene/scene.h"
#include "app/scene/scene_build.h"
#include "control_source.h"
#include "controls.h"
#include "first_run_scene.h"
#include "frame_renderer.h"
#include "hud.h"
#include "browser_mode.h"
#include "kiosk_mode.h"
#include "pacs_access.h"
#include "platform/error.h"
#include "platform/image/image_io.h"
#include "platform/os/atomic_file.h"
#include "platform/os/service.h"
#include "platform_report.h"
#include "present_stage.h"
#include "sample_window.h"
#include "script.h"
#include "state_file.h"
#include "study_kiosk_mode.h"
#include "view_model.h"

namespace fdvr {

namespace {

std::int64_t now_ns() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::int64_t(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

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
  void render_frame(std::int64_t now);
  void after_present();
  void reload_config();
  void write_pending_snapshots();
  void save_image(const Image& img, const std::string& path, const char* what);
  void note(const std::string& message, std::int64_t now, double seconds);
  Scene current_scene() const { return view_.view().scene_for(view_.controls(), present_->width(), present_->height()); }
  HudModel hud_model() const;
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
  std::unique_ptr<StateSaver> saver_;
  // Control sources, polled in this order each loop.
  KeyboardMouseSource* keyboard_ = nullptr;
  ScriptSource* script_ = nullptr;
  DemoSource* demo_ = nullptr;
  std::vector<std::unique_ptr<ControlSource>> sources_;

  // Per-frame state.
  RenderParams params_;
  bool hud_visible_ = true, pick_pending_ = false;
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
  view_.load(scene, volume_, present_->width(), present_->height(), first_run ? &stenosis : nullptr);
  if (mode_) mode_->scene_loaded(view_.controls());
  renderer_->set_volume(volume_);
  spdlog::info("scene {}: volume {} ({}x{}x{}), {} materials", scene.origin, volume_.source, volume_.dims.x,
               volume_.dims.y, volume_.dims.z, scene.tf.materials.size());
}

void Kiosk::save_image(const Image& img, const std::string& path, const char* what) {
  try {
    write_image(img, path);
    spdlog::info("{} written to {}", what, path);
    note(std::string(what) + ": " + path, now_ns(), 3);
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
  } else if (a.rfind("study.", 0) == 0) {
    // Study mode hook: the study library (app/study) takes these answers when --study is given.
    spdlog::info("study event {} from {}{}", a, e.source, opt_.study_path.empty() ? " (no --study: ignored)" : "");
  }
}

void Kiosk::handle(const ControlEvent& e, bool from_user) {
  if (from_user && demo_) demo_->user_input(e);  // any input returns control at once
  if (mode_ && mode_->intercept(e)) return;      // the mode's controls, or a control locked in this trial
  ControlRegistry& controls = view_.controls();
  const bool was_sweeping = controls.value("focus.sweep") != 0;
  ControlOutcome out = controls.apply(e);
  if (!out.known) {
    if (e.control.rfind("browser.", 0) == 0) return;  // the browser's controls, without a browser: nothing to do
    spdlog::warn("unknown control \"{}\" from {}", e.control, e.source);
    return;
  }
  if (out.ignored) note("focus locked", e.time_ns, 1.5);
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
  float px = 0.5f * float(present_->width()), py = 0.5f * float(present_->height());
  if (keys.pick_at_pointer()) px = float(keys.pick_x()), py = float(keys.pick_y());
  keys.clear_pick();
  const float d = pick_focus_depth(full, volume_, table, px, py, float(cfg_.pick_threshold));
  if (d > 0 && view_.controls().set("focus_distance", d)) view_.mark_changed(now);
  note(d > 0 ? "focus picked at " + std::to_string(int(std::lround(d))) + " mm" : "pick: nothing opaque there", now, 2);
}

void Kiosk::render_frame(std::int64_t now) {
  const int dw = present_->width(), dh = present_->height();
  const bool moving = view_.moving(now, cfg_.settle_ms);
  level_ = renderer_->level(moving);
  const int w = std::max(16, int(std::lround(dw * level_.scale))), h = std::max(16, int(std::lround(dh * level_.scale)));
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
  if (hud_visible_) m = hud_model(), m.refine_frames = refine;
  present_->compose(hud_visible_ ? &m : nullptr, last_frame_ns_ ? double(now - last_frame_ns_) * 1e-9 : 1.0 / 60,
                    [&] {
                      if (mode_) mode_->draw(dw, dh, now);
                    });
}

// Timings of a presented frame.
void Kiosk::after_present() {
  const std::int64_t presented = now_ns();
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
  if (view_.sweeping() || accumulated == 0) std::snprintf(st, sizeof st, "moving");
  else if (accumulated < refine) std::snprintf(st, sizeof st, "refining %d/%d", accumulated, refine);
  else std::snprintf(st, sizeof st, "converged %d, idle", accumulated);
  m.state = st;
  if (now_ns() < message_until_ns_) m.message = message_;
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
        if (demo_) demo_->user_activity(t);
      });
  keys->keys().set_pan_scale(2.0 * view_.view().radius_mm() / std::max(1, present_->height()));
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
  const std::int64_t start = now_ns();
  start_sources(start);
  view_.restart_still(start, cfg_.settle_ms);  // the first frame is a still view
  bool ready_sent = false;
  ServiceWatchdog watchdog;
  // Headless, the kiosk ends once the script (if any) has played and the view has converged; --max-frames is
  // a cap on top of that, never a reason to wait.
  const bool auto_exit = present_->display().kind() == DisplayKind::Headless && !opt_.keep_running;
  bool exited_converged = false;

  while (!ServiceSignals::quit()) {
    std::int64_t now = now_ns();
    if (ServiceSignals::take_reload()) reload_config();
    if (ServiceSignals::take_dump()) {
      try {
        dump_state();
      } catch (const InputError& e) {
        spdlog::error("SIGUSR1: {}", e.what());
      }
    }
    // 1. Controls from every source, in one stream.
    bool quit = false;
    // A mode's full-screen list hides the image: nothing is rendered, and scripts need not wait for it.
    const bool image_hidden = mode_ && !mode_->shows_image();
    for (const auto& source : sources_) {
      std::vector<SourcedEvent> events;
      source->poll(now, view_.converged() || image_hidden, events);
      for (const SourcedEvent& e : events) handle(e.event, e.from_user);
      if (source.get() == keyboard_ && keyboard_->keys().quit_requested()) {
        quit = true;
        break;
      }
    }
    if (quit) break;
    view_.advance_sweep(now);
    // 2. Pick-to-focus acts on the current view (full resolution, screen centre or pointer).
    if (pick_pending_) pick_focus(now);
    if (mode_) {  // the case clock; the next case's scene (its clock waits until that image has converged)
      mode_->tick(now, view_.converged());
      mode_->observe(view_.controls(), now);
      if (mode_->take_scene_change()) {
        try {
          load_scene();
        } catch (const InputError& e) {  // a series that does not load must not end the kiosk
          spdlog::error("{}", e.what());
          note(e.what(), now, 5);
        }
        view_.restart_still(now, cfg_.settle_ms);
      }
    }
    // A snapshot of a converged view is the image already rendered: no extra frame (which would add a sample).
    if (view_.converged()) write_pending_snapshots();
    // 3. Render and present, or idle.
    const bool list_only = mode_ && !mode_->shows_image();
    const bool idle = (view_.converged() || list_only) && snapshots_pending_ == 0 && !view_.sweeping();
    if (idle && mode_ && mode_->needs_redraw(now)) {  // the mode's screen changed over a frozen image
      present_->compose(nullptr, 0, [&] { mode_->draw(present_->width(), present_->height(), now); });
      present_->present();
      if (!ready_sent) {  // a kiosk that starts on a list is ready once the list is up
        service_notify("READY=1");
        ready_sent = true;
      }
    }
    if (idle) {
      if (auto_exit && script_->finished()) {
        exited_converged = true;
        break;
      }
      double timeout = cfg_.wait_timeout_ms * 1e-3;
      if (mode_) timeout = std::min(timeout, mode_->seconds_until_due(now));
      for (const auto& source : sources_)
        if (const double s = source->seconds_until_due(now); s >= 0) timeout = std::min(timeout, s);
      if (watchdog.max_wait_s() >= 0) timeout = std::min(timeout, watchdog.max_wait_s());
      if (saver_ && saver_->enabled()) timeout = std::min(timeout, cfg_.state_debounce_ms * 1e-3);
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
    now = now_ns();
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
