#include "study_mode.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "app/study/authoring.h"
#include "app/study/study_file_edit.h"
#include "platform/error.h"
#include "study_scene_toml.h"

namespace fdvr {

namespace {

using study::Phase;

// The controls a reader may move in an interactive trial (thesis question: does interactive focus remove
// the DoF-border false positives of still images?). The camera stays: the expert's mark is of this view.
bool interactive_control(const std::string& name) {
  return name == "focus_distance" || name == "aperture" || name == "focus_half_range" || name == "focus.pick" ||
         name == "focus.lock" || name.rfind("material.", 0) == 0 || name == "focus.tilt_x" || name == "focus.tilt_y" ||
         name == "focus.along" || name.rfind("camera.rock", 0) == 0;
}

bool pressed(const ControlEvent& e) {
  return e.change == ControlChange::Trigger || e.value > 0.5;  // hold/absolute: the press, not the release
}


std::string case_scene_text(const study::Case& c, const std::string& study_path, std::string* origin) {
  if (!c.scene_file.empty()) {
    const std::string p = (std::filesystem::path(study_path).parent_path() / c.scene_file).lexically_normal().string();
    *origin = p;
    return read_scene_text(p);
  }
  *origin = study_path + " case '" + c.id + "'";
  return c.scene_toml;
}

// A case's scene as the kiosk shows it (relative volume paths of inline scenes resolve against the study file).
Scene parse_case_scene(const study::Case& c, const std::string& study_path, const std::vector<std::string>& overrides) {
  std::string origin;
  const std::string text = case_scene_text(c, study_path, &origin);
  if (c.scene_file.empty()) origin = study_path;
  Scene s = parse_scene_text(apply_overrides(text, overrides), origin);
  // Every reader sees the same stimulus: "auto" skipping would pick per machine and per frame which steps the
  // stochastic methods draw their kernel points on (the same statistics, other noise), so a case skips or not as
  // a fixed choice.
  if (s.quality.empty_space_skipping == SkipMode::Auto) s.quality.empty_space_skipping = SkipMode::On;
  return s;
}

// Before a reader starts: every case's scene parses and names a volume that is there. A study whose scans
// are missing (the real-CT demo on a checkout without ../shared/data) is refused at once, naming the files,
// rather than stopping the reader's session at the first such case.
void check_case_volumes(const study::Study& study, const std::string& study_path,
                        const std::vector<std::string>& overrides) {
  std::vector<std::string> missing;  // "written" (resolved) once each
  int cases = 0;
  for (const study::Case& c : study.cases) {
    const Scene s = parse_case_scene(c, study_path, overrides);
    const std::string& src = s.volume.source;
    std::error_code ec;
    if (src.rfind("phantom:", 0) == 0 || std::filesystem::exists(src, ec)) continue;
    ++cases;
    std::string where = std::filesystem::absolute(src, ec).lexically_normal().string();
    if (where.empty()) where = src;
    const std::string item = "\"" + (s.volume.source_written.empty() ? src : s.volume.source_written) + "\" (at " +
                             where + ")";
    if (std::find(missing.begin(), missing.end(), item) == missing.end()) missing.push_back(item);
  }
  if (missing.empty()) return;
  std::string list;
  for (const std::string& m : missing) list += (list.empty() ? "" : ", ") + m;
  throw InputError(study_path + ": " + std::to_string(cases) + " of " + std::to_string(study.cases.size()) +
                   " cases need a volume that does not exist: " + list +
                   ". The session does not start (it would stop at the first such case); volume paths in a "
                   "study are relative to the study file");
}

constexpr const char* kOwnControls[] = {"study.show", "study.pointer_u", "study.pointer_v", "study.click",
                                        "study.screen_x", "study.screen_y", "study.tap",
                                        "study.author.select", "study.author.mark", "study.author.clear",
                                        "study.author.circle", "study.author.trial", "study.author.new",
                                        "study.author.update", "study.author.delete"};

}  // namespace

StudyMode::StudyMode(StudyModeOptions o) : opt_(std::move(o)) {
  if (opt_.author && !std::filesystem::exists(opt_.study_path)) {
    // Author mode may start a study from nothing.
    study_.name = std::filesystem::path(opt_.study_path).stem().string();
    spdlog::info("study {}: new study file", opt_.study_path);
  } else {
    study_ = study::load_study(opt_.study_path);
  }
  if (opt_.author) {
    stage_ = Stage::Author;
    author_scene_text_ = opt_.fallback_scene_text;
    if (!study_.cases.empty()) author_select(0);
  } else {
    if (study_.cases.empty()) throw InputError(opt_.study_path + ": the study has no cases");
    check_case_volumes(study_, opt_.study_path, opt_.scene_overrides);
    db_ = std::make_unique<study::StudyDb>(study::default_database_path(opt_.study_path));
    if (!opt_.reader_id.empty()) open_session(0);
    else if (!opt_.keyboard) throw InputError("--study without a keyboard (headless) needs --reader ID");
    else stage_ = Stage::ReaderId;
  }
  // The kiosk's first load_scene() shows this case: later changes of the case on screen are reloads.
  loaded_case_ = shown_case() ? shown_case()->id : "";
  scene_change_ = false;
}

StudyMode::~StudyMode() = default;

void StudyMode::open_session(std::int64_t now_ns) {
  opened_ = db_->open_session(study_, opt_.reader_id);
  sink_ = db_->recorder(opened_);
  session_ = std::make_unique<study::Session>(study_, opened_.plan, sink_.get());
  stage_ = Stage::Session;
  spdlog::info("study {}: reader {} ({}), {} session, {} of {} cases done, database {}", study_.name, opt_.reader_id,
               opened_.pseudonym, opened_.resumed ? "resumed" : "new", session_->cases_done(), session_->cases_total(),
               db_->path());
  if (opened_.resumed)
    note("Welcome back: " + std::to_string(session_->cases_done()) + " of " + std::to_string(session_->cases_total()) +
             " cases were already done.", now_ns);
  dirty_ = true;
}

double StudyMode::clock(std::int64_t ns) {
  // Inputs reach the loop in order but may carry a time stamp from before the last tick: the session only
  // takes times that do not go back, so clamp (the error is at most one loop iteration).
  last_t_ = std::max(last_t_, double(ns) * 1e-9);
  return last_t_;
}

void StudyMode::note(const std::string& m, std::int64_t ns) {
  if (ns == 0) ns = std::int64_t(last_t_ * 1e9);
  message_ = m;
  message_until_ns_ = ns + 4000000000LL;
  dirty_ = true;
  spdlog::info("study: {}", m);
}

const study::Case* StudyMode::shown_case() const {
  if (stage_ == Stage::Author)
    return selected_ >= 0 && selected_ < int(study_.cases.size()) ? &study_.cases[size_t(selected_)] : nullptr;
  if (session_) {
    if (const study::Case* c = session_->current_case()) return c;
    if (!loaded_case_.empty()) return study_.find(loaded_case_);  // rest / end: keep what is loaded
  }
  return study_.cases.empty() ? nullptr : &study_.cases.front();
}

Scene StudyMode::scene() const {
  const study::Case* c = shown_case();
  Scene s = c ? parse_case_scene(*c, opt_.study_path, opt_.scene_overrides)
              : parse_scene_text(apply_overrides(author_scene_text_, opt_.scene_overrides),
                                 opt_.fallback_scene_origin.empty() ? "<built-in>" : opt_.fallback_scene_origin);
  // Without TFBB the materials' blur levels mean nothing, but the kiosk turns TFBB on for any level above 1
  // (the angiography preset ships 1/5/9): a full-focus case must stay full focus.
  if (!s.effects.tfbb)
    for (Material& m : s.tf.materials) m.blur = 1;
  // The kiosk's yaw control spans [-180, 180] and would clamp a case's yaw of 200 to 180: wrap it instead.
  s.camera.yaw_deg = float(std::remainder(double(s.camera.yaw_deg), 360.0));
  return s;
}

bool StudyMode::take_scene_change() {
  const study::Case* c = shown_case();
  const std::string id = c ? c->id : "";
  if (id != loaded_case_) scene_change_ = true;
  if (!scene_change_) return false;
  scene_change_ = false;
  loaded_case_ = id;
  view_ready_ = false;
  baseline_valid_ = false;
  dirty_ = true;
  return true;
}

bool StudyMode::is_study_control(const std::string& name) const {
  for (const char* n : kOwnControls)
    if (name == n) return true;
  return false;
}

bool StudyMode::session_finished() const { return session_ && session_->phase() == Phase::Finished; }

bool StudyMode::intercept(const ControlEvent& e) {
  const std::string& n = e.control;
  if (n == "study.pointer_u" || n == "study.pointer_v") {
    double& p = n == "study.pointer_u" ? pointer_u_ : pointer_v_;
    p = std::clamp(e.change == ControlChange::Relative ? p + e.value : e.value, 0.0, 1.0);
    dirty_ = true;
    return true;
  }
  if (n == "study.screen_x" || n == "study.screen_y") {
    double& p = n == "study.screen_x" ? screen_x_ : screen_y_;
    p = std::clamp(e.change == ControlChange::Relative ? p + e.value : e.value, 0.0, 1.0);
    return true;
  }
  if (n == "study.tap") {  // a left press (mouse or touch) at (screen_x, screen_y) of the window, as it came
    if (!pressed(e) || fb_w_ <= 0 || fb_h_ <= 0) return true;
    UiEvent u{UiEvent::ButtonDown};
    u.key = 0;
    u.x = screen_x_ * fb_w_;
    u.y = screen_y_ * fb_h_;
    u.time_ns = e.time_ns;
    on_ui_event(u, fb_w_, fb_h_);
    return true;
  }
  if (stage_ == Stage::Author) {
    if (n.rfind("study.", 0) == 0) {
      author_action(e);
      return true;
    }
    return false;  // the author has the whole kiosk
  }
  if (n == "study.yes" || n == "study.no" || n == "study.next" || n == "study.show" || n == "study.click") {
    if (pressed(e) && accepts(e.time_ns, false, n)) press(n.substr(6), e.time_ns);
    return true;
  }
  if (n.rfind("study.", 0) == 0) return true;  // author controls outside author mode: nothing to do
  if (n == "snapshot") return false;           // saves the rendered image only: harmless, useful for checks
  if (stage_ != Stage::Session || !session_) return true;
  const Phase ph = session_->phase();
  const study::Case* c = session_->current_case();
  const bool live = (ph == Phase::Viewing || ph == Phase::Marking) && c && c->trial == study::TrialType::Interactive;
  return !(live && interactive_control(n));
}

bool StudyMode::case_rocking() const {
  if (!session_ || stage_ != Stage::Session) return false;
  const Phase ph = session_->phase();
  const study::Case* c = session_->current_case();
  return c && c->rocking && c->trial == study::TrialType::Interactive && (ph == Phase::Viewing || ph == Phase::Marking);
}

void StudyMode::observe(const ControlRegistry& controls, std::int64_t now_ns) {
  if (!session_ || stage_ != Stage::Session) return;
  const Phase ph = session_->phase();
  const study::Case* c = session_->current_case();
  if (!c || c->trial != study::TrialType::Interactive || (ph != Phase::Viewing && ph != Phase::Marking)) return;
  {  // the reader's compact lens readout (the HUD stays hidden in a study)
    const int sel = int(controls.value("material.select"));
    char line[200];
    std::snprintf(line, sizeof line, "focus %.0f mm\naperture %.1f mm\nband +/-%.1f mm", controls.value("focus_distance"),
                  controls.value("aperture"), controls.value("focus_half_range"));
    lens_readout_ = line;
    if (sel >= 0 && size_t(sel) < controls.material_names().size())
      lens_readout_ += ", " + controls.material_names()[size_t(sel)] + " blur " +
                       std::to_string(int(std::lround(controls.value("material." + std::to_string(sel) + ".blur"))));
    dirty_ = true;
  }
  std::vector<std::string> names = {"focus_distance", "aperture", "focus_half_range", "focus.tilt_x", "focus.tilt_y",
                                    "camera.rock"};
  for (size_t i = 0; i < controls.material_names().size(); ++i) names.push_back("material." + std::to_string(i) + ".blur");
  if (!baseline_valid_) {
    baseline_.clear();
    for (const std::string& n : names)
      if (controls.has(n)) baseline_[n] = controls.value(n);
    baseline_valid_ = true;
    return;
  }
  for (const std::string& n : names) {
    if (!controls.has(n)) continue;
    const double v = controls.value(n);
    auto it = baseline_.find(n);
    if (it != baseline_.end() && it->second == v) continue;
    baseline_[n] = v;
    // Material controls are logged by material name, which survives a preset's reordering.
    std::string logged = n;
    if (n.rfind("material.", 0) == 0) {
      const size_t i = size_t(std::stoul(n.substr(9)));
      logged = "material." + controls.material_names()[i] + ".blur";
    }
    session_->control_event(logged, v, clock(now_ns));
  }
}

void StudyMode::press(const std::string& what, std::int64_t ns) {
  dirty_ = true;
  if (stage_ == Stage::ReaderId) {
    if (what == "next" || what == "show") open_session(ns);
    return;
  }
  if (!session_) return;
  const double t = clock(ns);
  const Phase before = session_->phase();
  const int done_before = session_->cases_done();
  const bool late = (before == Phase::Viewing || before == Phase::Marking) && session_->time_left(t) <= 0;
  struct Ack {  // whatever ended the case below, say so at once
    StudyMode* m; Phase before; int done; bool late; std::int64_t ns;
    ~Ack() { m->acknowledge(before, done, late, ns); }
  } ack{this, before, done_before, late, ns};
  switch (session_->phase()) {
    case Phase::Question:
      if (what == "show" || what == "next") show_pending_ = true;  // shown once the image has converged
      break;
    case Phase::Viewing:
      if (what == "yes" || what == "no") {
        if (session_->answer(what == "yes", t) && what == "yes" && !pointer_seen_) pointer_u_ = pointer_v_ = 0.5;
      }
      break;
    case Phase::Marking:
      if (what == "no") session_->answer(false, t);
      else if (what == "click" || what == "next") click_at(pointer_u_, pointer_v_, ns);
      break;
    case Phase::Rest:
      if (what == "next" || what == "show") session_->end_rest(t);
      break;
    case Phase::Finished: break;
  }
}

void StudyMode::click_at(double u, double v, std::int64_t ns) {
  StudyPick p = host_.pick ? host_.pick(u, v) : StudyPick{};
  std::optional<study::PatientPoint> patient;
  if (p.patient_mm) patient = *p.patient_mm;
  session_->click({u, v}, patient, clock(ns));
  dirty_ = true;
}

void StudyMode::tick(std::int64_t now_ns, bool view_converged) {
  const double t = clock(now_ns);
  if (scene_change_) return;  // the kiosk has not loaded the new scene yet
  if (!view_ready_ && view_converged) dirty_ = true;
  view_ready_ = view_converged;
  if (!session_) return;
  if (ack_active_ && now_ns >= ack_until_ns_) {  // the acknowledgement has been seen: the next screen
    ack_active_ = false;
    dirty_ = true;
  }
  const Phase before = session_->phase();
  const int done_before = session_->cases_done();
  if (session_->tick(t)) {
    dirty_ = true;
    acknowledge(before, done_before, true, now_ns);
  }
  if (show_pending_ && session_->phase() == Phase::Question && view_ready_ && !scene_change_) {
    const study::Case* c = session_->current_case();
    if (c && c->id == loaded_case_) {
      show_pending_ = false;
      if (session_->show_image(t)) {
        baseline_valid_ = false;
        dirty_ = true;
      }
    }
  }
  if (session_->phase() != Phase::Question) show_pending_ = false;
}

void StudyMode::acknowledge(Phase before, int done_before, bool timed_out, std::int64_t ns) {
  if (!session_ || session_->cases_done() == done_before) return;
  if (!timed_out) ack_text_ = "Answer recorded.";
  else if (before == Phase::Marking) ack_text_ = "Time is up.\nYour \"yes\" is recorded; no point was marked.";
  else ack_text_ = "Time is up.\nNo answer was given for this case.";
  ack_active_ = true;
  ack_until_ns_ = ns + std::int64_t(kAcknowledgeS * 1e9);
  dirty_ = true;
  spdlog::info("study: {} ({} of {} cases done)", ack_text_.substr(0, ack_text_.find('\n')), session_->cases_done(),
               session_->cases_total());
}

double StudyMode::seconds_until_due(std::int64_t now_ns) const {
  if (!session_) return 1.0;
  if (ack_active_) return std::clamp(double(ack_until_ns_ - now_ns) * 1e-9, 0.0, 1.0);
  double due = 1.0;
  const Phase ph = session_->phase();
  if (ph != Phase::Viewing && ph != Phase::Marking) {
    due = show_pending_ ? 0.05 : 1.0;
  } else {
    const double t = std::max(last_t_, double(now_ns) * 1e-9);
    due = std::clamp(std::min(session_->time_left(t), 0.25), 0.0, 0.25);
  }
  const std::int64_t guard_end = drawn_since_ns_ + std::int64_t(kPointerGuardS * 1e9);  // settled() from then
  if (now_ns < guard_end) due = std::min(due, double(guard_end - now_ns) * 1e-9);
  return due;
}

bool StudyMode::needs_redraw(std::int64_t now_ns) const {
  if (dirty_) return true;
  if (now_ns < message_until_ns_ + 100000000LL && now_ns - last_draw_ns_ > 500000000LL) return true;
  if (session_ && (session_->phase() == Phase::Viewing || session_->phase() == Phase::Marking))
    return now_ns - last_draw_ns_ >= 250000000LL;  // the countdown bar
  return false;
}

void StudyMode::draw(int w, int h, std::int64_t now_ns) {
  draw_study_screen(screen(w, h, now_ns), w, h);
  mark_drawn(w, h, now_ns);
}

void StudyMode::mark_drawn(int w, int h, std::int64_t now_ns) {
  fb_w_ = w;
  fb_h_ = h;
  dirty_ = false;
  last_draw_ns_ = now_ns;
  const std::string key = screen_key();
  if (key != drawn_key_) {
    if (ack_active_) spdlog::info("study: acknowledgement on screen {:.0f} ms after the case ended", std::max(0.0, double(now_ns - (ack_until_ns_ - std::int64_t(kAcknowledgeS * 1e9))) * 1e-6));
    drawn_key_ = key;
    drawn_since_ns_ = now_ns;
  }
}

std::string StudyMode::screen_key() const {
  // What a press means: the stage, the phase and the case (with its place in the order, for a study that
  // shows one case twice). Messages, the clock bar and the crosshair change nothing a press means.
  std::string k = std::to_string(int(stage_));
  if (ack_active_) return k + "/ack/" + std::to_string(session_ ? session_->cases_done() : 0);
  if (stage_ == Stage::Session && session_) {
    k += "/" + std::to_string(int(session_->phase())) + "/" + std::to_string(session_->cases_done());
    if (const study::Case* c = session_->current_case()) k += "/" + c->id;
  }
  return k;
}

bool StudyMode::accepts(std::int64_t t_ns, bool pointer, const std::string& what) const {
  if (stage_ == Stage::Author) return true;
  std::string why;
  if (ack_active_) why = "the case before has just ended (\"" + ack_text_.substr(0, ack_text_.find('\n')) + "\" is on display)";
  else if (screen_key() != drawn_key_) why = "its screen was not on display yet";
  else if (t_ns < drawn_since_ns_) why = "it came before its screen was on display";
  else if (pointer && t_ns < drawn_since_ns_ + std::int64_t(kPointerGuardS * 1e9))
    why = "it came within " + std::to_string(int(kPointerGuardS * 1000)) + " ms of a screen change (double-click guard)";
  if (why.empty()) return true;
  spdlog::info("study: ignored {} at {:.3f} s: {}", what, double(t_ns) * 1e-9, why);
  return false;
}

StudyLayout StudyMode::layout(int w, int h) const { return study_layout(w, h, study_.image_aspect); }

StudyScreen StudyMode::screen(int w, int h, std::int64_t now_ns) const {
  StudyScreen s;
  s.layout = layout(w, h);
  const StudyLayout& L = s.layout;
  auto px = [&](const study::ScreenPoint& p) {
    std::array<float, 2> q;
    image_to_pixel(L, p.u, p.v, &q[0], &q[1]);
    return q;
  };
  auto pointer_px = [&] { return px({pointer_u_, pointer_v_}); };
  auto button = [&](ButtonSlot slot, const char* id, const char* label) { return slot_button(L, slot, id, label); };
  if (now_ns < message_until_ns_) s.footer = message_;

  if (stage_ == Stage::Author) {
    s.hide_image = false;
    // Outside the image the presenter's black stays: the HUD (drawn before this screen) lies beside the image,
    // and solid bands would paint over it.
    s.bands = false;
    const study::Case* c = shown_case();
    char line[256];
    std::snprintf(line, sizeof line, "AUTHOR %s  |  %s  |  circle %.0f mm  |  %s%s", study_.name.c_str(),
                  c ? ("case " + std::to_string(selected_ + 1) + "/" + std::to_string(study_.cases.size()) + ": " +
                       c->id + " (" + c->method_text + ")").c_str()
                    : "new view",
                  circle_mm_, study::to_string(trial_), marking_ ? "  |  MARK MODE" : "");
    // The question band shows what the reader will read over this image; the question after "yes" and the
    // author's state go in the button row (the author has no buttons).
    s.banner = c ? c->primary_question : "New view: Ctrl+N saves it as a case, then Ctrl+E edits its questions.";
    s.status = (c ? "After yes: " + c->secondary_question + "\n" : std::string()) + line;
    if (s.footer.empty())
      s.footer = "M mark mode (click: mark, wheel/+-: circle)  Ctrl+N new case  Ctrl+U update  Ctrl+D delete  "
                 "Ctrl+E edit questions  Tab next case  Ctrl+I still/interactive  Ctrl+K clear mark";
    if (editor_.is_open()) {
      StudyScreen::Editor e;
      e.title = "The questions of case " + editor_.case_id();
      e.labels = {"Question (asked with the image hidden, then shown over it)", "After \"yes\" (the point to click)"};
      for (int i = 0; i < 2; ++i)
        e.labels[size_t(i)] += "   " + std::to_string(utf8_length(editor_.text(i))) + "/" +
                               std::to_string(study::kMaxQuestionChars);
      e.texts = {editor_.text(0), editor_.text(1)};
      e.field = editor_.field();
      e.cursor = editor_.cursor();
      e.message = editor_.message;
      e.hint = "Enter: save to the study file   Esc: cancel   Tab / Up / Down: the other question   "
               "Left / Right / Home / End, Backspace / Delete: edit";
      s.editor = e;
      s.footer = "Editing the questions of case " + editor_.case_id() + ": keys go to the text.";
      if (now_ns < message_until_ns_) s.footer = message_;
    }
    if (mark_) {
      auto p = px(mark_->screen);
      s.crosshair = p;
      if (mark_mm_per_px_ > 0) s.circle = std::array<float, 3>{p[0], p[1], float(0.5 * circle_mm_ / mark_mm_per_px_)};
    } else if (marking_) {
      s.crosshair = pointer_px();
    }
    if (c && c->arrow) s.arrow = std::array<float, 4>{px(c->arrow->from)[0], px(c->arrow->from)[1], px(c->arrow->to)[0], px(c->arrow->to)[1]};
    return s;
  }
  if (stage_ == Stage::ReaderId) {
    s.title = "Reader study: " + study_.name;
    s.body = "Please type your reader ID (a pseudonym, not your name) and press Enter.\n\n" + reader_typed_ + "_";
    s.buttons = {button(ButtonSlot::Centre, "next", "Start")};
    return s;
  }
  if (!session_) return s;
  const double t = std::max(last_t_, double(now_ns) * 1e-9);
  const study::Case* c = session_->current_case();
  const std::string progress = "Case " + std::to_string(std::min(session_->cases_done() + 1, session_->cases_total())) +
                               " of " + std::to_string(session_->cases_total());
  if (ack_active_) {  // between cases: what happened, until the next screen can be trusted to be seen
    // The case that has just ended (cases_done() already counts it), not the next one.
    s.title = "Case " + std::to_string(std::max(1, session_->cases_done())) + " of " +
              std::to_string(session_->cases_total());
    s.body = ack_text_;
    return s;
  }
  switch (session_->phase()) {
    case Phase::Question:
      s.title = progress;
      s.body = c ? c->primary_question : "";
      if (show_pending_ || !view_ready_) s.body += "\n\n(preparing the image...)";
      s.buttons = {button(ButtonSlot::Centre, "show", "Show image")};
      s.footer = s.footer.empty() ? "Space / Enter / Next: show the image. The clock starts then." : s.footer;
      break;
    case Phase::Viewing:
    case Phase::Marking: {
      s.hide_image = false;
      const bool marking = session_->phase() == Phase::Marking;
      s.banner = marking ? c->secondary_question : c->primary_question;
      if (marking) {
        s.buttons = {button(ButtonSlot::Right, "no", "No (N)")};  // where No was: never where Yes was
        s.crosshair = pointer_px();
        if (s.footer.empty()) s.footer = "Click or tap the point (arrows move the crosshair, Enter clicks). N: change to no.";
      } else {
        s.buttons = {button(ButtonSlot::Left, "yes", "Yes (Y)"), button(ButtonSlot::Right, "no", "No (N)")};
        if (s.footer.empty() && c->trial == study::TrialType::Interactive)
          s.footer = "Focus F/V, aperture A/Z, band R/E, material [ ], blur B less / shift+B more, P pick focus; Y yes, N no";
      }
      if (c->trial == study::TrialType::Interactive && !lens_readout_.empty()) {
        s.readout = lens_readout_;
      }
      if (c->arrow) s.arrow = std::array<float, 4>{px(c->arrow->from)[0], px(c->arrow->from)[1], px(c->arrow->to)[0], px(c->arrow->to)[1]};
      s.time_left_fraction = c->time_limit_s > 0 ? session_->time_left(t) / c->time_limit_s : -1;
      break;
    }
    case Phase::Rest:
      s.title = progress;
      s.body = "Rest. Continue when you are ready.";
      s.buttons = {button(ButtonSlot::Centre, "next", "Continue")};
      break;
    case Phase::Finished:
      s.body = "Thank you. All " + std::to_string(session_->cases_total()) + " cases are done.";
      s.footer = "Esc closes the program.";
      break;
  }
  return s;
}

bool StudyMode::on_ui_event(const UiEvent& u, int w, int h) {
  const bool down = u.type == UiEvent::KeyDown, key = down || u.type == UiEvent::KeyRepeat;
  const bool ctrl = u.mods & keys::ModControl, shift = u.mods & keys::ModShift;
  bool in_image = false;  // the pointer is over the case image (study_layout.h): only there it marks
  if (u.type == UiEvent::PointerMove || u.type == UiEvent::ButtonDown) {
    if (w > 0 && h > 0) {
      double iu, iv;
      pixel_to_image(layout(w, h), u.x, u.y, &iu, &iv);
      in_image = iu >= 0 && iu <= 1 && iv >= 0 && iv <= 1;
      pointer_u_ = std::clamp(iu, 0.0, 1.0);
      pointer_v_ = std::clamp(iv, 0.0, 1.0);
      pointer_seen_ = true;
    }
  }
  if (stage_ == Stage::Author) {
    if (editor_.is_open()) return editor_event(u, w, h);
    if (u.type == UiEvent::ButtonDown && u.key == 0 && !marking_ && w > 0 && layout(w, h).top.contains(u.x, u.y))
      return author_edit_questions(), true;  // a click on the question: edit it
    if (u.type == UiEvent::PointerMove && marking_) dirty_ = true;
    auto act = [&](const char* c, ControlChange ch = ControlChange::Trigger, double v = 0) {
      author_action({c, ch, v, u.time_ns, "keyboard"});
      return true;
    };
    if (down && ctrl) {
      switch (u.key) {
        case 'N': return act("study.author.new");
        case 'U': return act("study.author.update");
        case 'D': return act("study.author.delete");
        case 'I': return act("study.author.trial", ControlChange::Absolute, trial_ == study::TrialType::Still ? 1 : 0);
        case 'K': return act("study.author.clear");
        case 'E': return author_edit_questions(), true;
        default: break;
      }
    }
    if (down && u.key == keys::Tab) return act("study.author.select", ControlChange::Relative, shift ? -1 : 1);
    if (down && u.key == 'M' && !ctrl) {
      marking_ = !marking_;
      dirty_ = true;
      return true;
    }
    if (marking_) {
      if (down && u.key == keys::Escape) return marking_ = false, dirty_ = true, true;
      if (u.type == UiEvent::ButtonDown && u.key == 0) return act("study.author.mark");
      if (u.type == UiEvent::Scroll) return act("study.author.circle", ControlChange::Relative, u.y > 0 ? 1 : -1);
      if (key && (u.key == keys::Equal || u.key == keys::KpAdd)) return act("study.author.circle", ControlChange::Relative, 1);
      if (key && (u.key == keys::Minus || u.key == keys::KpSubtract)) return act("study.author.circle", ControlChange::Relative, -1);
    }
    return false;
  }
  if (stage_ == Stage::ReaderId) {
    if (down && u.key == keys::Escape) return false;  // quit
    if (down && u.key == keys::Enter && !reader_typed_.empty()) {
      opt_.reader_id = reader_typed_;
      try {
        open_session(u.time_ns);
      } catch (const InputError& e) {
        note(e.what(), u.time_ns);
        stage_ = Stage::ReaderId;
      }
    } else if (key && u.key == keys::Backspace && !reader_typed_.empty()) {
      reader_typed_.pop_back();
    } else if (down && reader_typed_.size() < 32 &&
               ((u.key >= 'A' && u.key <= 'Z') || (u.key >= '0' && u.key <= '9') || u.key == keys::Minus)) {
      reader_typed_ += char(u.key >= 'A' && u.key <= 'Z' && !shift ? std::tolower(u.key) : u.key);
    } else if (u.type == UiEvent::ButtonDown && !reader_typed_.empty()) {
      for (const StudyButton& b : screen(w, h, u.time_ns).buttons)
        if (b.contains(u.x, u.y)) {
          opt_.reader_id = reader_typed_;
          try {
            open_session(u.time_ns);
          } catch (const InputError& e) {
            note(e.what(), u.time_ns);
            stage_ = Stage::ReaderId;
          }
        }
    }
    dirty_ = true;
    return u.type != UiEvent::CloseRequest;
  }
  if (!session_) return false;
  const Phase ph = session_->phase();
  if (u.type == UiEvent::PointerMove) {
    if (ph == Phase::Marking) dirty_ = true;
    return ph != Phase::Viewing && ph != Phase::Marking;  // drags must not orbit a locked view
  }
  if (u.type == UiEvent::ButtonDown) {
    if (u.key == 2) return false;  // middle click: pick-to-focus (interactive trials; refused otherwise)
    if (u.key != 0) return true;
    for (const StudyButton& b : screen(w, h, u.time_ns).buttons)
      if (b.contains(u.x, u.y)) {
        if (accepts(u.time_ns, true, "the " + b.id + " button")) press(b.id, u.time_ns);
        return true;
      }
    if (ph == Phase::Marking && in_image && accepts(u.time_ns, true, "a marking click"))
      click_at(pointer_u_, pointer_v_, u.time_ns);
    return true;
  }
  if (u.type == UiEvent::ButtonUp || u.type == UiEvent::Scroll) return true;
  if (!key) return u.type == UiEvent::KeyUp;
  if (u.key == keys::Escape) return false;  // the kiosk quits; the session resumes next time
  auto key_press = [&](const char* what) {
    if (accepts(u.time_ns, false, std::string("key ") + what)) press(what, u.time_ns);
    return true;
  };
  if (down && u.key == 'Y') return key_press("yes");
  if (down && u.key == 'N') return key_press("no");
  if (down && (u.key == keys::Space || u.key == keys::Enter)) return key_press(ph == Phase::Marking ? "click" : "next");
  if (ph == Phase::Marking) {
    const double step = shift ? 0.05 : 0.01;
    switch (u.key) {
      case keys::Left: pointer_u_ = std::max(0.0, pointer_u_ - step); break;
      case keys::Right: pointer_u_ = std::min(1.0, pointer_u_ + step); break;
      case keys::Up: pointer_v_ = std::max(0.0, pointer_v_ - step); break;
      case keys::Down: pointer_v_ = std::min(1.0, pointer_v_ + step); break;
      default: return true;
    }
    dirty_ = true;
    return true;
  }
  // Interactive trials keep the kiosk's lens and blur keys (F/V, A/Z, [ ], B / shift+B; N answers "no" here, so
  // raising a material's blur is for the knobs), pick-to-focus (P, middle click); the registry filter above
  // refuses everything else.
  return false;
}

// ---- author mode ----------------------------------------------------------------------------------------

void StudyMode::author_action(const ControlEvent& e) {
  const std::string a = e.control.substr(std::string("study.").size());
  dirty_ = true;
  clock(e.time_ns);
  try {
    if (a == "author.select") {
      const int n = int(study_.cases.size());
      if (n == 0) return note("the study has no cases yet", e.time_ns);
      int i = e.change == ControlChange::Relative ? selected_ + int(std::lround(e.value)) : int(std::lround(e.value));
      author_select(((i % n) + n) % n);
    } else if (a == "author.mark" || a == "click") {
      if (!pressed(e)) return;
      author_mark(pointer_u_, pointer_v_);
    } else if (a == "author.clear") {
      mark_.reset();
      note("mark cleared: the case will be a normal one", e.time_ns);
    } else if (a == "author.circle") {
      circle_mm_ = std::clamp(e.change == ControlChange::Relative ? circle_mm_ + e.value : e.value, 1.0, 200.0);
    } else if (a == "author.trial") {
      trial_ = e.value > 0.5 ? study::TrialType::Interactive : study::TrialType::Still;
    } else if (a == "author.new" || a == "author.update") {
      if (!pressed(e)) return;
      author_store(a == "author.new");
    } else if (a == "author.delete") {
      if (!pressed(e)) return;
      author_delete();
    } else if (a == "yes" || a == "no" || a == "next" || a == "show") {
      // no session in author mode
    }
  } catch (const InputError& err) {
    note(std::string("not saved: ") + err.what(), e.time_ns);
  }
}

void StudyMode::author_select(int index) {
  selected_ = index;
  const study::Case& c = study_.cases[size_t(index)];
  mark_ = c.mark;
  mark_mm_per_px_ = 0;
  if (c.tolerance_unit == study::ToleranceUnit::Millimetres) circle_mm_ = c.tolerance_diameter;
  trial_ = c.trial;
  scene_change_ = true;  // the kiosk loads its scene; the mark's circle size comes with the next pick
  note("case " + c.id + " (" + c.method_text + ")", 0);
}

void StudyMode::author_mark(double u, double v) {
  StudyPick p = host_.pick ? host_.pick(u, v) : StudyPick{};
  if (!p.patient_mm) return note("no surface under the mark: mark a visible structure", 0);
  study::ExpertMark m;
  m.screen = {u, v};
  m.patient_mm = *p.patient_mm;
  mark_ = m;
  mark_mm_per_px_ = p.mm_per_pixel;
  char buf[160];
  std::snprintf(buf, sizeof buf, "mark at (%.3f, %.3f), patient (%.1f, %.1f, %.1f) mm", u, v, m.patient_mm[0], m.patient_mm[1],
                m.patient_mm[2]);
  note(buf, 0);
}

void StudyMode::author_store(bool as_new) {
  if (!host_.current_scene) return;
  if (!as_new && selected_ < 0) return note("no case selected to update (Ctrl+N saves a new one)", 0);
  const Scene current = host_.current_scene();
  study::CaseDraft d;
  const study::Case* base = selected_ >= 0 ? &study_.cases[size_t(selected_)] : nullptr;
  if (base) d = study::draft_of(*base);
  if (as_new) {
    d.id.clear();
    d.arrow.reset();  // an arrow belongs to its case's view
    d.time_limit_s.reset();
  }
  if (!base) {
    d.primary_question = "Is there an abnormality?";
    d.secondary_question = "Click on the centre of the abnormality.";
  }
  d.method = method_code_of(current);
  d.scene_toml = scene_to_toml(current, std::filesystem::path(opt_.study_path).parent_path().string(), false);
  d.scene_file.clear();
  d.abnormal = mark_.has_value();
  d.mark = mark_;
  d.tolerance_diameter = circle_mm_;
  d.tolerance_unit = study::ToleranceUnit::Millimetres;
  d.trial = trial_;
  study::Study next = study_;
  std::string id;
  if (as_new) {
    id = study::add_case(next, d);
  } else {
    id = d.id;
    study::edit_case(next, d);
  }
  save_case(next, as_new ? "" : id, id);
  study_ = std::move(next);
  selected_ = int(std::find_if(study_.cases.begin(), study_.cases.end(), [&](const study::Case& c) { return c.id == id; }) -
                  study_.cases.begin());
  loaded_case_ = id;  // the view on screen is this case's scene already: no reload
  note(std::string(as_new ? "saved new case " : "updated case ") + id + " (" + d.method + ") to " + opt_.study_path, 0);
}

void StudyMode::save_case(const study::Study& next, const std::string& old_id, const std::string& new_id) {
  // In place: only this case's block changes; comments, order and the other cases stay as written.
  std::error_code ec;
  if (!std::filesystem::exists(opt_.study_path, ec)) return study::save_study_atomic(next, opt_.study_path);
  std::string block;
  for (const study::Case& c : next.cases)
    if (c.id == new_id) block = study::case_block(c);
  const std::string text = read_scene_text(opt_.study_path);
  study::save_study_text_atomic(study::splice_case(text, old_id, block), opt_.study_path);
}

void StudyMode::author_edit_questions() {
  dirty_ = true;
  if (selected_ < 0)
    return note("no case selected: Ctrl+N saves the view as a case, then Ctrl+E edits its questions", 0);
  const study::Case& c = study_.cases[size_t(selected_)];
  marking_ = false;
  editor_.open(c.id, c.primary_question, c.secondary_question);
  spdlog::info("study: editing the questions of case {}", c.id);
}

bool StudyMode::editor_event(const UiEvent& u, int w, int h) {
  // Everything from the keyboard is the editor's: F is a letter here, not "focus", and Q is no quit.
  dirty_ = true;
  switch (u.type) {
    case UiEvent::Text: editor_.on_text(u.text); return true;
    case UiEvent::KeyDown:
    case UiEvent::KeyRepeat:
      if (u.mods & keys::ModControl) return true;  // no author shortcuts while the questions are open
      switch (editor_.on_key(u.key, u.mods)) {
        case QuestionEditor::Outcome::Confirm:
          if (u.type == UiEvent::KeyDown && save_questions()) editor_.close();
          break;
        case QuestionEditor::Outcome::Cancel:
          editor_.close();
          note("questions not changed (Esc)", u.time_ns);
          break;
        case QuestionEditor::Outcome::Editing: break;
      }
      return true;
    case UiEvent::ButtonDown:  // a click in a field puts the cursor there (at its end)
      for (int i = 0; i < 2 && u.key == 0; ++i)
        if (question_field_rect(layout(w, h), i).contains(u.x, u.y)) editor_.set_field(i);
      return true;
    case UiEvent::CloseRequest: return false;  // the window may still close (nothing is saved then)
    default: return true;                      // no orbit, pan or zoom under the editor
  }
}

bool StudyMode::save_questions() {
  study::Case* c = study_.find(editor_.case_id());
  if (!c) {
    editor_.message = "case " + editor_.case_id() + " is no longer in the study: nothing saved";
    return false;
  }
  const std::array<std::string, 2> q = {study::trim_question(editor_.text(0)), study::trim_question(editor_.text(1))};
  for (int i = 0; i < 2; ++i)
    if (const std::string p = study::question_problem(q[size_t(i)]); !p.empty()) {
      editor_.set_field(i);
      editor_.message = std::string(i ? "After \"yes\": " : "Question: ") + p + ". Nothing saved.";
      spdlog::warn("study: case {}: {}", c->id, editor_.message);
      return false;
    }
  if (q[0] == c->primary_question && q[1] == c->secondary_question) {
    note("questions unchanged", 0);
    return true;
  }
  try {
    // In place, as Ctrl+U: only the changed values change, in their lines.
    std::string text = read_scene_text(opt_.study_path);
    if (q[0] != c->primary_question) text = study::set_case_string(text, c->id, "primary", q[0]);
    if (q[1] != c->secondary_question) text = study::set_case_string(text, c->id, "secondary", q[1]);
    study::save_study_text_atomic(text, opt_.study_path);
  } catch (const InputError& e) {
    editor_.message = std::string("Not saved: ") + e.what();
    spdlog::error("study: case {}: {}", c->id, editor_.message);
    return false;
  }
  c->primary_question = q[0];
  c->secondary_question = q[1];
  note("saved the questions of case " + c->id + " to " + opt_.study_path, 0);
  return true;
}

void StudyMode::describe(const std::function<void(const std::string&, const std::string&)>& add) const {
  const StudyScreen s = screen(fb_w_ > 0 ? fb_w_ : 1280, fb_h_ > 0 ? fb_h_ : 800, std::int64_t(last_t_ * 1e9));
  add("name", "study");
  add("stage", stage_ == Stage::Author ? "author" : stage_ == Stage::ReaderId ? "reader_id" : "session");
  add("title", s.title);
  add("body", s.body);
  add("banner", s.banner);
  add("status", s.status);
  add("footer", s.footer);
  add("editor", s.editor ? "open" : "closed");
  if (s.editor) {
    add("editor_primary", s.editor->texts[0]);
    add("editor_secondary", s.editor->texts[1]);
    add("editor_message", s.editor->message);
  }
}

void StudyMode::author_delete() {
  if (selected_ < 0) return note("no case selected", 0);
  const std::string id = study_.cases[size_t(selected_)].id;
  // A deletion is confirmed by a second Ctrl+D (or study.author.delete) within kConfirmS.
  const std::int64_t now = std::int64_t(last_t_ * 1e9);
  if (delete_pending_ != id || now - delete_asked_ns_ > std::int64_t(kConfirmS * 1e9)) {
    delete_pending_ = id;
    delete_asked_ns_ = now;
    return note("delete case " + id + "? Press Ctrl+D again to delete it", 0);
  }
  delete_pending_.clear();
  study::Study next = study_;
  study::remove_case(next, id);
  save_case(next, id, "");
  study_ = std::move(next);
  note("deleted case " + id, 0);
  if (study_.cases.empty()) {
    selected_ = -1;
    mark_.reset();
  } else {
    author_select(std::min(selected_, int(study_.cases.size()) - 1));
  }
}

}  // namespace fdvr
