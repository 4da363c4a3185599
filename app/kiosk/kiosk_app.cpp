#include "kiosk_app.h"

#include <GLES3/gl3.h>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <malloc.h>
#include <time.h>

#include "adaptive_quality.h"
#include "app/scene/scene.h"
#include "app/scene/scene_build.h"
#include "controls.h"
#include "focus_tools.h"
#include "frame_transfer.h"
#include "hud.h"
#include "kernels/renderer.h"
#include "keyboard_mouse.h"
#include "platform/display/display.h"
#include "platform/display/gl_presenter.h"
#include "platform/error.h"
#include "platform/image/image_io.h"
#include "platform/os/atomic_file.h"
#include "platform_report.h"
#include "sample_window.h"
#include "script.h"
#include "state_file.h"
#include "view_state.h"

#if FOCUSDVR_HAVE_INPUT
#include "input/hub/input_hub.h"
#endif
#if FOCUSDVR_HAVE_STUDY
#include "study_mode.h"
#endif
#if FOCUSDVR_HAVE_SYSTEMD
#include <systemd/sd-daemon.h>
#endif

namespace fdvr {

namespace {

std::atomic<bool> g_quit{false}, g_reload{false}, g_dump{false};

std::int64_t now_ns() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::int64_t(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

void notify(const char* what) {
#if FOCUSDVR_HAVE_SYSTEMD
  sd_notify(0, what);
#else
  (void)what;
#endif
}

// The watchdog period (0: none) systemd gave the kiosk (WATCHDOG_USEC in the environment).
std::uint64_t watchdog_period_usec() {
  std::uint64_t usec = 0;
#if FOCUSDVR_HAVE_SYSTEMD
  if (sd_watchdog_enabled(0, &usec) <= 0) usec = 0;
#endif
  return usec;
}

// A volume load blocks the main loop for seconds (a large series; the DICOM decoder's own time limit is per
// file), longer than the 10 s watchdog. While one runs, the watchdog is widened to kLoadWatchdogUsec, and
// set back and fed when it ends, so a slow load is not mistaken for a hung kiosk but a hung one still is.
class WatchdogGrace {
 public:
  static constexpr std::uint64_t kLoadWatchdogUsec = 300000000;  // 5 min
  explicit WatchdogGrace(std::uint64_t period_usec) : period_(period_usec) {
    if (period_) notify(("WATCHDOG=1\nWATCHDOG_USEC=" + std::to_string(kLoadWatchdogUsec)).c_str());
  }
  ~WatchdogGrace() {
    if (period_) notify(("WATCHDOG_USEC=" + std::to_string(period_) + "\nWATCHDOG=1").c_str());
  }
  WatchdogGrace(const WatchdogGrace&) = delete;
  WatchdogGrace& operator=(const WatchdogGrace&) = delete;

 private:
  std::uint64_t period_;
};


Scene load_kiosk_scene(const std::string& path, const std::vector<std::string>& overrides) {
  if (path.empty() && overrides.empty()) return default_scene();
  const std::string text = path.empty() ? std::string() : read_scene_text(path);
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

class Kiosk {
 public:
  explicit Kiosk(const KioskOptions& o) : opt_(o), cfg_(o.config) {}
  int run();

 private:
  void load_scene();
  void handle(const ControlEvent& e, bool from_user);
  void act(const std::string& action, const ControlEvent& e);
  void render_frame(std::int64_t now);
  void reload_config();
  void write_pending_snapshots();
  void save_image(const Image& img, const std::string& path, const char* what);
  SavedState saved_state() const { return {view_->base().origin, controls_.persisted_values()}; }
  const Image& frame_image() { return transfer_->host_image(*renderer_); }
  HudModel hud_model() const;
  void dump_state() const;

  KioskOptions opt_;
  KioskConfig cfg_;
  std::unique_ptr<Display> display_;
  std::unique_ptr<GlPresenter> presenter_;
  std::unique_ptr<Hud> hud_;
  std::unique_ptr<Renderer> renderer_;
  std::unique_ptr<FrameTransfer> transfer_;  // renderer -> presenter texture: zero-copy or upload
  std::string backend_;
  Volume volume_;
  std::unique_ptr<KioskView> view_;
  ControlRegistry controls_;
  KeyboardMouse keyboard_;
  FocusSweep sweep_;
  ScriptPlayer script_, demo_;
  bool demo_active_ = false;
  std::unique_ptr<AdaptiveQuality> quality_;
  std::unique_ptr<StateSaver> saver_;
#if FOCUSDVR_HAVE_INPUT
  std::unique_ptr<InputHub> hub_;
  std::vector<std::string> logged_devices_;  // "name state path" as last logged, per hub entry
  void log_device_changes();
#endif
#if FOCUSDVR_HAVE_STUDY
  std::unique_ptr<StudyMode> study_;  // --study: the case scenes, locked controls, the study screens
#endif

  // Per-frame state.
  RenderParams params_;
  TransferTable table_;
  std::string table_key_;
  bool hud_visible_ = true;
  std::int64_t last_change_ns_ = 0, last_user_ns_ = 0, oldest_unpresented_ns_ = 0;
  int accumulated_ = 0;
  bool converged_ = false, pick_pending_ = false;
  int snapshots_pending_ = 0, snapshot_count_ = 0;
  long frames_ = 0;
  QualityLevel level_;
  double frame_ms_ = 0, render_ms_ = 0;
  std::int64_t last_frame_ns_ = 0;
  // Timing samples for the p50/p99 report, per presented frame: fixed windows of the most recent (sample_window.h).
  SampleWindow latencies_ms_, frame_times_ms_, render_times_ms_, transfer_times_ms_;
  double transfer_ms_ = 0;
  int bad_frames_ = 0;  // frames in a row the renderer refused (see the main loop)
  std::vector<std::uint8_t> screenshot_;
  int shot_w_ = 0, shot_h_ = 0;
  std::string message_;
  std::int64_t message_until_ns_ = 0;
};

void Kiosk::load_scene() {
  WatchdogGrace grace(watchdog_period_usec());
  struct TrimAfter {  // the old volume's memory goes back to the system once the new one is in
    ~TrimAfter() { malloc_trim(0); }
  } trim;
  Scene scene = load_kiosk_scene(cfg_.scene_path, opt_.scene_overrides);
#if FOCUSDVR_HAVE_STUDY
  if (study_) {  // the case's scene; its volume is kept when the next case uses the same one
    const VolumeSpec old = view_ ? view_->base().volume : VolumeSpec{};
    scene = study_->scene();
    const VolumeSpec& v = scene.volume;
    if (!(view_ && old.source == v.source && old.phantom_size == v.phantom_size && old.series_uid == v.series_uid &&
          old.mapping == v.mapping && old.slope == v.slope && old.intercept == v.intercept))
      volume_ = load_scene_volume(scene);
  } else
#endif
  volume_ = load_scene_volume(scene, cfg_.show_patient);  // the identity only where configured (never logged)
  build_render_params(scene, volume_);  // validates the lens against the volume now, not mid-loop
  view_ = std::make_unique<KioskView>(scene, volume_, display_->width(), display_->height());
  controls_ = ControlRegistry();
  view_->configure(controls_);
  renderer_->set_volume(volume_);
  table_key_.clear();
  spdlog::info("scene {}: volume {} ({}x{}x{}), {} materials", scene.origin, volume_.source, volume_.dims.x,
               volume_.dims.y, volume_.dims.z, scene.tf.materials.size());
}

void Kiosk::save_image(const Image& img, const std::string& path, const char* what) {
  try {
    write_image(img, path);
    spdlog::info("{} written to {}", what, path);
    message_ = std::string(what) + ": " + path;
    message_until_ns_ = now_ns() + 3000000000LL;
  } catch (const InputError& e) {
    spdlog::error("{}", e.what());
  }
}

void Kiosk::write_pending_snapshots() {
  for (; snapshots_pending_ > 0; --snapshots_pending_) {
    char name[64];
    std::snprintf(name, sizeof name, "/snapshot_%03d.png", snapshot_count_++);
    save_image(frame_image(), cfg_.snapshot_dir + name, "snapshot");
  }
}

void Kiosk::act(const std::string& a, const ControlEvent& e) {
  if (a == "focus.pick") {
    pick_pending_ = true;
  } else if (a == "snapshot") {
    // A converged view is saved as it is now (before any later event of the same batch changes it); a
    // moving one once it has converged.
    ++snapshots_pending_;
    if (converged_) write_pending_snapshots();
  } else if (a == "reset") {
    controls_.reset_to_defaults();
    view_->configure(controls_);
    sweep_.stop();
  } else if (a == "preset.next") {
    const ControlSpec* s = controls_.find("preset.index");
    double next = controls_.value("preset.index") + 1;
    if (next > s->max) next = s->min;
    controls_.set("preset.index", next);
    // The materials change with the preset: new per-material blur controls with the preset's defaults.
    Scene tmp = view_->base();
    tmp.tf = view_->transfer_function(int(next));
    std::vector<std::string> names;
    std::vector<int> blur;
    for (const Material& m : tmp.tf.materials) names.push_back(m.name), blur.push_back(m.blur);
    controls_.set_materials(names, blur, tmp.lens.n_max);
  } else if (a == "hud.toggle") {
    hud_visible_ = !hud_visible_;
  } else if (a.rfind("study.", 0) == 0) {
    // Study mode hook: the study library (app/study) takes these answers when --study is given.
    spdlog::info("study event {} from {}{}", a, e.source, opt_.study_path.empty() ? " (no --study: ignored)" : "");
  }
}

void Kiosk::handle(const ControlEvent& e, bool from_user) {
  if (from_user) {
    last_user_ns_ = e.time_ns;
    if (demo_active_) {  // any input returns control at once
      demo_active_ = false;
      spdlog::info("demo mode ended by {}", e.source);
    }
  }
#if FOCUSDVR_HAVE_STUDY
  if (study_ && study_->intercept(e)) return;  // study controls, or a control locked in this trial
#endif
  const bool was_sweeping = controls_.value("focus.sweep") != 0;
  ControlOutcome out = controls_.apply(e);
  if (!out.known) {
    spdlog::warn("unknown control \"{}\" from {}", e.control, e.source);
    return;
  }
  if (out.ignored) {
    message_ = "focus locked";
    message_until_ns_ = e.time_ns + 1500000000LL;
  }
  if (!out.action.empty()) act(out.action, e);
  const bool sweeping = controls_.value("focus.sweep") != 0;
  if (sweeping && !was_sweeping) {
    const DepthRange dr = volume_depth_range(params_.camera, volume_);
    const double band = cfg_.sweep_band_mm > 0 ? cfg_.sweep_band_mm : 0.5 * (dr.far_mm - dr.near_mm);
    sweep_.start(controls_.value("focus_distance"), band, cfg_.sweep_rate_hz, e.time_ns);
  } else if (!sweeping && was_sweeping) {
    sweep_.stop();
  }
  if (out.changed || !out.action.empty()) {
    if (oldest_unpresented_ns_ == 0) oldest_unpresented_ns_ = e.time_ns;
  }
  if (out.changed || out.action == "reset" || out.action == "preset.next") {
    last_change_ns_ = std::max(last_change_ns_, e.time_ns);
    accumulated_ = 0;
    converged_ = false;
    if (saver_) saver_->changed(e.time_ns);
  }
#if FOCUSDVR_HAVE_STUDY
  if (study_) study_->observe(controls_, e.time_ns);  // logs an interactive trial's control changes
#endif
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
    quality_->set_target_ms(cfg_.target_frame_ms);
    hud_visible_ = cfg_.hud_visible;
    saver_ = std::make_unique<StateSaver>(cfg_.state_file, std::int64_t(cfg_.state_debounce_ms * 1e6));
    if (scene_changed) load_scene();
    accumulated_ = 0;
    converged_ = false;
    spdlog::info("SIGHUP: reloaded {}", opt_.config_path);
  } catch (const std::exception& e) {
    spdlog::error("SIGHUP: {} (keeping the running configuration)", e.what());
  }
}

void Kiosk::render_frame(std::int64_t now) {
  const int dw = display_->width(), dh = display_->height();
  const bool moving = sweep_.running() || now - last_change_ns_ < std::int64_t(cfg_.settle_ms * 1e6);
  level_ = moving ? quality_->level() : QualityLevel{};
  const int w = std::max(16, int(std::lround(dw * level_.scale))), h = std::max(16, int(std::lround(dh * level_.scale)));
  Scene scene = view_->scene_for(controls_, w, h);
  params_ = build_render_params(scene, volume_);
  // The TF is re-baked only when the preset or a material's blur changed.
  std::string key = std::to_string(int(controls_.value("preset.index")));
  for (const Material& m : scene.tf.materials) key += "," + std::to_string(m.blur);
  if (key != table_key_) {
    table_ = build_transfer_table(scene, volume_);
    renderer_->set_transfer(table_);
    table_key_ = key;
    accumulated_ = 0;
  }
  params_.step_mm *= level_.step_factor;
  const bool accumulate = !moving && accumulated_ > 0;
  params_.frame = moving ? uint32_t(frames_) : uint32_t(accumulated_);
  render_ms_ = renderer_->render(params_, accumulate);
  accumulated_ = moving ? 0 : accumulated_ + 1;
  if (moving) quality_->update(level_, render_ms_);
  // Zero-copy on the CUDA backend (device frame -> GL texture), else read_image + upload: frame_transfer.h.
  transfer_ms_ = transfer_->transfer(*renderer_, *presenter_, params_.camera.width, params_.camera.height);
  presenter_->draw(display_->framebuffer(), dw, dh);

  const int refine = std::max(cfg_.refine_frames, scene.quality.frames);
  converged_ = !moving && accumulated_ >= refine;
  if (!opt_.frames_out_dir.empty()) {
    char name[64];
    std::snprintf(name, sizeof name, "/frame_%05ld.png", frames_);
    write_image(frame_image(), opt_.frames_out_dir + name);
  }
  if (converged_ || sweep_.running()) write_pending_snapshots();
  if (hud_visible_) {
    HudModel m = hud_model();
    m.refine_frames = refine;
    hud_->draw(m, dw, dh, last_frame_ns_ ? double(now - last_frame_ns_) * 1e-9 : 1.0 / 60);
  }
#if FOCUSDVR_HAVE_STUDY
  if (study_) study_->draw(dw, dh, now);
#endif
  // A screenshot is the framebuffer before the swap (afterwards its contents are undefined).
  if (!opt_.screenshot_path.empty()) screenshot_ = read_framebuffer_rgba(dw, dh), shot_w_ = dw, shot_h_ = dh;
}

HudModel Kiosk::hud_model() const {
  HudModel m;
  m.patient = volume_.patient_identity;
  m.focus_mm = controls_.value("focus_distance");
  m.aperture_mm = controls_.value("aperture");
  m.half_range_mm = controls_.value("focus_half_range");
  const DepthRange dr = volume_depth_range(params_.camera, volume_);
  m.depth_near_mm = dr.near_mm;
  m.depth_far_mm = dr.far_mm;
  m.focus_locked = controls_.value("focus.lock") != 0;
  m.sweeping = sweep_.running();
  m.yaw = controls_.value("camera.yaw");
  m.pitch = controls_.value("camera.pitch");
  m.roll = controls_.value("camera.roll");
  m.zoom = controls_.value("camera.zoom");
  const int sel = int(controls_.value("material.select"));
  for (size_t i = 0; i < controls_.material_names().size(); ++i)
    m.materials.push_back({controls_.material_names()[i], int(std::lround(controls_.value("material." + std::to_string(i) + ".blur"))),
                           int(i) == sel});
  m.fbcc_mode = format_value(*controls_.find("fbcc.mode"), controls_.value("fbcc.mode"));
  m.fbcc_strength = controls_.value("fbcc.strength");
  m.edge = format_value(*controls_.find("edge.color"), controls_.value("edge.color"));
  const int p = int(controls_.value("preset.index"));
  m.preset = p < 0 ? (view_->base().tf_preset.empty() ? "scene TF" : view_->base().tf_preset) : preset_names()[size_t(p)];
  m.devices.push_back({"keys/mouse", display_->kind() == DisplayKind::Window ? "on" : "n/a"});
  if (script_.active()) m.devices.push_back({"script", script_.finished() ? "ended" : "playing"});
  if (demo_active_) m.devices.push_back({"demo", "playing (any input stops it)"});
#if FOCUSDVR_HAVE_INPUT
  if (hub_)
    for (const DeviceStatus& d : hub_->device_status()) m.devices.push_back({d.name, to_string(d.state)});
#endif
  m.backend = renderer_->device_name();
  m.frame_ms = frame_ms_;
  m.render_ms = render_ms_;
  m.scale = level_.scale;
  m.step_factor = level_.step_factor;
  m.accumulated = accumulated_;
  m.image_w = params_.camera.width;
  m.image_h = params_.camera.height;
  const int refine = std::max(cfg_.refine_frames, view_->base().quality.frames);
  char st[96];
  if (sweep_.running() || accumulated_ == 0) std::snprintf(st, sizeof st, "moving");
  else if (accumulated_ < refine) std::snprintf(st, sizeof st, "refining %d/%d", accumulated_, refine);
  else std::snprintf(st, sizeof st, "converged %d, idle", accumulated_);
  m.state = st;
  if (now_ns() < message_until_ns_) m.message = message_;
  return m;
}

#if FOCUSDVR_HAVE_INPUT
// The journal gets every device arrival, loss and failure (the HUD shows only the present state): an operator
// reading why a knob stopped finds the moment and the reason.
void Kiosk::log_device_changes() {
  const std::vector<DeviceStatus> st = hub_->device_status();
  logged_devices_.resize(std::max(logged_devices_.size(), st.size()));
  for (size_t i = 0; i < st.size(); ++i) {
    const DeviceStatus& d = st[i];
    const std::string key = d.name + " " + to_string(d.state) + " " + d.path + " " + std::to_string(d.connects);
    if (key == logged_devices_[i]) continue;
    logged_devices_[i] = key;
    if (d.state == DeviceState::Connected)
      spdlog::info("input: {} ({}) connected at {} (connection {})", d.name, d.driver, d.path, d.connects);
    else if (d.state == DeviceState::Failed)
      spdlog::warn("input: {} ({}) at {}: {}", d.name, d.driver, d.path, d.message);
    else
      spdlog::info("input: {} ({}) {} at {}{}", d.name, d.driver, to_string(d.state), d.path,
                   d.message.empty() ? "" : ": " + d.message);
  }
}
#endif

void Kiosk::dump_state() const {
  if (opt_.dump_state_path.empty()) return;
  nlohmann::json j;
  for (const ControlSpec& s : controls_.specs())
    if (s.kind != ControlKind::Trigger) j["controls"][s.name] = controls_.value(s.name);
  j["frames"] = frames_;
  j["accumulated"] = accumulated_;
  j["converged"] = converged_;
  j["display"] = display_ ? display_->describe() : "";
  j["backend"] = backend_;
  j["present"] = transfer_ ? transfer_->describe() : "";
  if (display_) {
    const DisplayStats ds = display_->stats();
    j["display_stats"] = {{"presents", ds.presents}, {"modesets", ds.modesets}, {"flips_queued", ds.flips_queued},
                          {"flips_completed", ds.flips_completed}};
  }
#if FOCUSDVR_HAVE_INPUT
  // Every bound device as the HUD shows it, with its counters: how a lab or an operator sees that a device
  // was found, how often it was (re)connected and what it delivered.
  j["devices"] = nlohmann::json::array();
  if (hub_)
    for (const DeviceStatus& d : hub_->device_status())
      j["devices"].push_back({{"name", d.name}, {"driver", d.driver}, {"path", d.path}, {"state", to_string(d.state)},
                              {"message", d.message}, {"replay", d.replay}, {"connects", d.connects},
                              {"reports", d.reports}, {"ignored_reports", d.ignored_reports}, {"events", d.events}});
#endif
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
  // The C heap as glibc sees it: with the resident size this tells live growth (a leak, a growing container)
  // from fragmentation (the soak's memory report).
  const struct mallinfo2 mi = mallinfo2();
  j["heap"] = {{"in_use_bytes", mi.uordblks + mi.hblkhd}, {"arena_bytes", mi.arena + mi.hblkhd}};
  write_file_atomic(opt_.dump_state_path, j.dump(2) + "\n", "the state dump");  // a reader never sees half
}

int Kiosk::run() {
  std::signal(SIGHUP, [](int) { g_reload = true; });
  std::signal(SIGUSR1, [](int) { g_dump = true; });  // write --dump-state now (operations, the soak's samples)
  std::signal(SIGTERM, [](int) { g_quit = true; });
  std::signal(SIGINT, [](int) { g_quit = true; });

  backend_ = resolve_backend(cfg_.backend);
  renderer_ = make_renderer(backend_ == "cuda" ? Backend::Cuda : Backend::Cpu);
#if FOCUSDVR_HAVE_STUDY
  if (!opt_.study_path.empty()) {
    StudyModeOptions so;
    so.study_path = opt_.study_path;
    so.reader_id = opt_.study_reader;
    so.author = opt_.study_author;
    so.keyboard = parse_display_kind(cfg_.display) != DisplayKind::Headless;
    so.scene_overrides = opt_.scene_overrides;
    if (!cfg_.scene_path.empty()) so.fallback_scene_text = read_scene_text(cfg_.scene_path), so.fallback_scene_origin = cfg_.scene_path;
    study_ = std::make_unique<StudyMode>(so);
    study_->scene();       // a bad case scene is an error now, before the display opens
    cfg_.state_file.clear();   // every case starts from its own view
    cfg_.demo_after_min = 0;
  }
#else
  if (!opt_.study_path.empty()) throw InputError("--study needs the study library (this build has FOCUSDVR_STUDY off)");
#endif
  // Validate the scene before touching the display (a bad file must not blank the screen), then load it for
  // the display's aspect.
  load_kiosk_scene(cfg_.scene_path, opt_.scene_overrides);
  DisplayKind kind = parse_display_kind(cfg_.display);
  std::string why;
  display_ = open_display(kind, cfg_.display_options, &why);
  load_scene();
  const Scene& base = view_->base();
  auto known_control = [&](const std::string& n) {
#if FOCUSDVR_HAVE_STUDY
    if (study_ && study_->is_study_control(n)) return true;
#endif
    return controls_.has(n);
  };
  if (!opt_.script_path.empty()) script_ = ScriptPlayer(load_script(opt_.script_path, known_control), now_ns());
  Script demo_script;
  if (cfg_.demo_after_min > 0)
    demo_script = load_script(cfg_.demo_script, [&](const std::string& n) { return controls_.has(n); });

  spdlog::info("display: {}{}", display_->describe(), why.empty() ? "" : " (auto: " + why + ")");
  spdlog::info("renderer: {} on {}", backend_, renderer_->device_name());
  std::vector<std::string> warnings;
  for (const std::string& l : jetson_report(&warnings)) spdlog::info("{}", l);
  for (const std::string& w : warnings) spdlog::warn("{}", w);

  presenter_ = std::make_unique<GlPresenter>();
  transfer_ = std::make_unique<FrameTransfer>(parse_present_mode(opt_.present), *renderer_);
  hud_ = std::make_unique<Hud>(cfg_.hud_font_px, cfg_.hud_font);
  hud_visible_ = cfg_.hud_visible;
#if FOCUSDVR_HAVE_STUDY
  if (study_) {
    if (!study_->hud_allowed()) hud_visible_ = false;  // readers see only the case
    study_->set_host({[this](double u, double v) {
                        const int w = display_->width(), h = display_->height();
                        Scene s = view_->scene_for(controls_, w, h);
                        return pick_patient_point(build_render_params(s, volume_), volume_, build_transfer_table(s, volume_),
                                                  u, v, float(cfg_.pick_threshold));
                      },
                      [this] { return view_->scene_for(controls_, display_->width(), display_->height()); }});
  }
#endif
  quality_ = std::make_unique<AdaptiveQuality>(cfg_.target_frame_ms, float(cfg_.min_scale), float(cfg_.max_step_factor));
  saver_ = std::make_unique<StateSaver>(cfg_.state_file, std::int64_t(cfg_.state_debounce_ms * 1e6));
  keyboard_.set_pan_scale(2.0 * view_->radius_mm() / std::max(1, display_->height()));

  if (!cfg_.state_file.empty()) {
    try {
      if (auto s = read_state(cfg_.state_file)) {
        if (s->scene == base.origin) {
          controls_.restore(s->controls);
          spdlog::info("restored the last view from {}", cfg_.state_file);
        } else {
          spdlog::info("{} belongs to scene {}, not {}: starting from the scene's view", cfg_.state_file, s->scene, base.origin);
        }
      }
    } catch (const InputError& e) {
      spdlog::warn("{} (starting from the scene's view)", e.what());
    }
  }
#if FOCUSDVR_HAVE_INPUT
  if (!cfg_.bindings_path.empty() || !opt_.replay_paths.empty()) {
    hub_ = std::make_unique<InputHub>();
    if (!cfg_.bindings_path.empty()) hub_->load_bindings(cfg_.bindings_path);
    for (const std::string& r : opt_.replay_paths) hub_->add_replay(r);
    if (cfg_.live_input && display_->kind() != DisplayKind::Headless && !cfg_.bindings_path.empty()) hub_->start_live();
  }
#else
  if (!opt_.replay_paths.empty()) throw InputError("--replay needs the input hub (this build has FOCUSDVR_INPUT off)");
#endif

  const std::int64_t start = now_ns();
  last_user_ns_ = start;
  last_change_ns_ = start - std::int64_t(cfg_.settle_ms * 1e6) - 1;  // the first frame is a still view
  bool ready_sent = false;
  const std::uint64_t watchdog_usec = watchdog_period_usec();
  std::int64_t last_watchdog = 0;
  const bool auto_exit = display_->kind() == DisplayKind::Headless && !opt_.keep_running && opt_.max_frames == 0;

  while (!g_quit) {
    std::int64_t now = now_ns();
    if (g_reload.exchange(false)) reload_config();
    // 1. Controls from every source, in one stream.
    for (const UiEvent& u : display_->poll_events()) {
#if FOCUSDVR_HAVE_STUDY
      if (study_ && study_->on_ui_event(u, display_->width(), display_->height())) {
        last_user_ns_ = u.time_ns;
        continue;
      }
#endif
      for (const ControlEvent& e : keyboard_.translate(u)) handle(e, true);
    }
    if (keyboard_.quit_requested()) break;
#if FOCUSDVR_HAVE_INPUT
    if (hub_) {
      for (const ControlEvent& e : hub_->poll(now)) handle(e, e.source.find("replay") == std::string::npos);
      log_device_changes();
    }
#endif
    for (const ControlEvent& e : script_.poll(now, converged_)) handle(e, false);
    // SIGUSR1's dump, once the input that arrived meanwhile (e.g. during a long frame) has been applied: it shows
    // the state as of the signal, not as of the frame before.
    if (g_dump.exchange(false)) {
      try {
        dump_state();
      } catch (const InputError& e) {
        spdlog::error("SIGUSR1: {}", e.what());
      }
    }
    if (cfg_.demo_after_min > 0) {
      if (!demo_active_ && now - last_user_ns_ > std::int64_t(cfg_.demo_after_min * 60e9)) {
        demo_ = ScriptPlayer(demo_script, now);
        demo_active_ = true;
        spdlog::info("no input for {} min: demo mode", cfg_.demo_after_min);
      }
      if (demo_active_) {
        if (demo_.finished()) demo_.restart(now);
        for (const ControlEvent& e : demo_.poll(now, converged_)) handle(e, false);
      }
    }
    if (sweep_.running()) {
      if (controls_.set("focus_distance", sweep_.focus_at(now))) {
        last_change_ns_ = now;
        accumulated_ = 0;
        if (saver_) saver_->changed(now);
      }
    }
    // 2. Pick-to-focus acts on the current view (full resolution, screen centre or pointer).
    if (pick_pending_) {
      pick_pending_ = false;
      Scene s = view_->scene_for(controls_, display_->width(), display_->height());
      RenderParams full = build_render_params(s, volume_);
      if (table_key_.empty()) table_ = build_transfer_table(s, volume_);
      float px = 0.5f * float(display_->width()), py = 0.5f * float(display_->height());
      if (keyboard_.pick_at_pointer()) px = float(keyboard_.pick_x()), py = float(keyboard_.pick_y());
      keyboard_.clear_pick();
      const float d = pick_focus_depth(full, volume_, table_, px, py, float(cfg_.pick_threshold));
      if (d > 0 && controls_.set("focus_distance", d)) {
        last_change_ns_ = now;
        accumulated_ = 0;
        converged_ = false;
        if (saver_) saver_->changed(now);
      }
      message_ = d > 0 ? "focus picked at " + std::to_string(int(std::lround(d))) + " mm" : "pick: nothing opaque there";
      message_until_ns_ = now + 2000000000LL;
    }
#if FOCUSDVR_HAVE_STUDY
    if (study_) {  // the case clock; the next case's scene (its clock waits until that image has converged)
      study_->tick(now, converged_);
      study_->observe(controls_, now);
      if (study_->take_scene_change()) {
        load_scene();
        accumulated_ = 0;
        converged_ = false;
        last_change_ns_ = now - std::int64_t(cfg_.settle_ms * 1e6) - 1;  // a still view: full resolution
      }
    }
#endif
    // A snapshot of a converged view is the image already rendered: no extra frame (which would add a sample).
    if (converged_) write_pending_snapshots();
    // 3. Render and present, or idle.
    const bool idle = converged_ && snapshots_pending_ == 0 && !sweep_.running();
#if FOCUSDVR_HAVE_STUDY
    if (idle && study_ && study_->needs_redraw(now)) {  // the study screen changed over a frozen image
      presenter_->draw(display_->framebuffer(), display_->width(), display_->height());
      study_->draw(display_->width(), display_->height(), now);
      if (!opt_.screenshot_path.empty())
        screenshot_ = read_framebuffer_rgba(display_->width(), display_->height()), shot_w_ = display_->width(),
        shot_h_ = display_->height();
      display_->present();
    }
#endif
    if (idle) {
      if (auto_exit && script_.finished()) break;
      double timeout = cfg_.wait_timeout_ms * 1e-3;
#if FOCUSDVR_HAVE_STUDY
      if (study_) timeout = std::min(timeout, study_->seconds_until_due(now));
#endif
      if (std::int64_t n = script_.ns_until_next(now); n >= 0) timeout = std::min(timeout, double(n) * 1e-9);
      if (watchdog_usec) timeout = std::min(timeout, double(watchdog_usec) * 0.5e-6);
      if (saver_ && saver_->enabled()) timeout = std::min(timeout, cfg_.state_debounce_ms * 1e-3);
      if (timeout > 0) display_->wait_events(timeout);
    } else {
      try {
        render_frame(now);
        bad_frames_ = 0;
      } catch (const InputError& e) {
        // A view the controls reached that the renderer refuses must not end an unattended kiosk: back to the
        // scene's start view with a message, and give up only if even that keeps failing.
        if (++bad_frames_ > 3) throw;
        spdlog::error("{} (back to the scene's start view)", e.what());
        controls_.reset_to_defaults();
        view_->configure(controls_);
        message_ = "That view could not be rendered: back to the start view";
        message_until_ns_ = now + 4000000000LL;
        continue;
      }
      display_->present();
      const std::int64_t presented = now_ns();
      if (oldest_unpresented_ns_) {
        latencies_ms_.add(double(presented - oldest_unpresented_ns_) * 1e-6);
        oldest_unpresented_ns_ = 0;
      }
      frame_ms_ = last_frame_ns_ ? double(presented - last_frame_ns_) * 1e-6 : render_ms_;
      if (last_frame_ns_) frame_times_ms_.add(frame_ms_);
      render_times_ms_.add(render_ms_);
      transfer_times_ms_.add(transfer_ms_);
      last_frame_ns_ = presented;
      ++frames_;
      if (!ready_sent) {
        notify("READY=1");
        ready_sent = true;
      }
      if (opt_.max_frames > 0 && frames_ >= opt_.max_frames) break;
    }
    now = now_ns();
    if (saver_) {
      try {
        saver_->maybe_save(now, saved_state());
      } catch (const InputError& e) {
        spdlog::error("{}", e.what());
      }
    }
    if (watchdog_usec && now - last_watchdog > std::int64_t(watchdog_usec) * 250) {  // every quarter period
      notify("WATCHDOG=1");
      last_watchdog = now;
    }
  }
  notify("STOPPING=1");
  if (saver_) saver_->flush(saved_state());
  if (!opt_.screenshot_path.empty() && !screenshot_.empty()) {  // as shown, HUD included: asked for explicitly
    Image shot(shot_w_, shot_h_);
    const std::vector<std::uint8_t>& px = screenshot_;
    for (size_t i = 0; i < shot.pixels.size(); ++i)
      shot.pixels[i] = {px[i * 4] / 255.f, px[i * 4 + 1] / 255.f, px[i * 4 + 2] / 255.f, 1.f};
    save_image(shot, opt_.screenshot_path, "screenshot");
  }
  if (auto_exit && !g_quit) save_image(frame_image(), cfg_.snapshot_dir + "/focusdvr-headless.png", "converged frame");
  dump_state();
  if (transfer_) spdlog::info("present: {}; frame {:.2f} ms mean, render {:.2f} ms, transfer {:.2f} ms", transfer_->describe(),
                              mean_of(frame_times_ms_.values()), mean_of(render_times_ms_.values()),
                              mean_of(transfer_times_ms_.values()));
  spdlog::info("{} frames; control-to-present latency p50 {:.1f} ms, p99 {:.1f} ms over {} updates", frames_,
               percentile(latencies_ms_.values(), 0.5), percentile(latencies_ms_.values(), 0.99), latencies_ms_.total());
  return 0;
}

}  // namespace

int run_kiosk(const KioskOptions& options) { return Kiosk(options).run(); }

}  // namespace fdvr
