// The reader study inside the kiosk (`focusdvr --study FILE [--reader ID] [--author]`, app/study/README.md).
// The study library's display-free Session decides what happens; this class feeds it the reader's input
// (mouse, touch, keyboard, the study.yes/no/next controls that foot switches are bound to, and scripts),
// tells the kiosk which case scene to show and which controls are locked, and draws the study screens.
//
// Per case: the primary question with the image hidden and no clock; "show image" starts the clock once the
// case's rendering has converged (still trials: that frozen image, every control locked; interactive
// trials: focus distance, aperture, in-focus range and per-material blur move, each change logged with its
// time); yes/no; after yes the secondary question and a crosshair to click (its patient-space point is the
// surface under it); "no" still possible until the time runs out; time-outs on the clock.
//
// Author mode: the kiosk as usual plus: save the current view as a new case, mark the expert's point,
// size its tolerance circle, update or delete the selected case, edit its questions on screen (Ctrl+E or a
// click on the question band: question_editor.h); every change is saved atomically, in place.
//
// Script controls (besides study.yes / study.no / study.next of the control registry):
//   study.show (trigger)                 show the image (question screen)
//   study.pointer_u, study.pointer_v     crosshair position, 0..1 of the image (set or add)
//   study.click (trigger)                click at the crosshair (marking; author mode: same as author.mark)
//   study.screen_x, study.screen_y       a window point, 0..1 of the framebuffer (set or add)
//   study.tap (trigger)                  a left mouse press / touch there, exactly as one from the display
//   study.author.select                  select case i (set) or step (add); loads its scene
//   study.author.mark (trigger)          the expert's mark at the crosshair     study.author.clear: no mark
//   study.author.circle                  tolerance circle diameter, mm (set or add)
//   study.author.trial                   0 still, 1 interactive (set)
//   study.author.new / .update / .delete (trigger)
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/scene/scene.h"
#include "app/study/session.h"
#include "app/study/study_db.h"
#include "app/study/study_file.h"
#include "controls.h"
#include "platform/display/display.h"
#include "question_editor.h"
#include "study_pick.h"
#include "study_screen.h"

namespace fdvr {

struct StudyModeOptions {
  std::string study_path;
  std::string reader_id;        // empty: asked on screen (needs a keyboard)
  bool author = false;
  bool keyboard = true;         // false headless: a missing reader ID is then an error, not a question
  std::vector<std::string> scene_overrides;  // the kiosk's --set, applied to every case scene
  std::string fallback_scene_text;           // author mode on a study without cases
  std::string fallback_scene_origin;
};

// What the study needs from the kiosk's current view.
struct StudyHost {
  std::function<StudyPick(double u, double v)> pick;  // surface point under an image point
  std::function<Scene()> current_scene;               // the view as the controls have it (author mode)
};

class StudyMode {
 public:
  explicit StudyMode(StudyModeOptions options);
  ~StudyMode();
  void set_host(StudyHost host) { host_ = std::move(host); }

  // The scene to show now (the current case's, with the --set overrides), and whether it changed since the
  // last call (the kiosk then reloads and the case's clock waits for the new image to converge).
  Scene scene() const;
  bool take_scene_change();

  bool is_study_control(const std::string& name) const;
  // Before the control registry sees an event: true when the study took it (its own controls) or refused
  // it (the view is locked), so the kiosk must not apply it.
  bool intercept(const ControlEvent& e);
  // After control changes (each event, and once a loop for changes like pick-to-focus): logs every change
  // of an interactive trial's controls to the session.
  void observe(const ControlRegistry& controls, std::int64_t now_ns);
  // Keyboard, mouse and touch first go here; true when consumed.
  bool on_ui_event(const UiEvent& u, int fb_w, int fb_h);
  // Every loop: the clock (time-outs) and the pending "show image".
  void tick(std::int64_t now_ns, bool view_converged);

  // How soon the loop must come back (clock, countdown bar), and whether the screen must be redrawn although
  // the image has not changed.
  double seconds_until_due(std::int64_t now_ns) const;
  bool needs_redraw(std::int64_t now_ns) const;
  void draw(int w, int h, std::int64_t now_ns);
  // What draw() records without drawing (tests): the screen on display since `now_ns`, unless unchanged.
  void mark_drawn(int w, int h, std::int64_t now_ns);
  // Where the study's screens put the image (at the study's image_aspect), the bands and the buttons.
  StudyLayout layout(int w, int h) const;

  // Pointer presses (mouse, touch) within this long after a screen change are ignored: the second click of
  // a double-click belongs to the screen before.
  static constexpr double kPointerGuardS = 0.5;
  // After a case ends, "Answer recorded" / "Time is up" stays this long at least (and until the kiosk has
  // drawn the next screen); no input counts for the next case before its question is on display.
  static constexpr double kAcknowledgeS = 1.0;
  // True when what a press means has changed since the last draw: the kiosk presents the study screen at
  // once (before loading or rendering the next case), so the reader sees the acknowledgement.
  bool screen_changed() const { return screen_key() != drawn_key_; }
  // Also past the pointer guard: a script's `converged` (a scripted reader) acts on a screen as a person can.
  bool settled(std::int64_t now_ns) const {
    return !ack_active_ && !screen_changed() && now_ns >= drawn_since_ns_ + std::int64_t(kPointerGuardS * 1e9);
  }

  bool hud_allowed() const { return opt_.author; }
  // The crosshair, 0..1 of the image (author mode picks "focus along" points with it).
  std::pair<double, double> crosshair() const { return {pointer_u_, pointer_v_}; }
  // The current trial asks for rocking (an interactive case with rocking = true).
  bool case_rocking() const;
  bool session_finished() const;
  StudyScreen screen(int w, int h, std::int64_t now_ns) const;  // what draw() shows (tests, screenshots)
  // The screen's text for the kiosk's state dump (--dump-state): what a test can check was on display.
  void describe(const std::function<void(const std::string&, const std::string&)>& add) const;

 private:
  enum class Stage { ReaderId, Session, Author };
  double clock(std::int64_t ns);
  void open_session(std::int64_t now_ns);
  void press(const std::string& what, std::int64_t ns);  // show / yes / no / next / click
  void click_at(double u, double v, std::int64_t ns);
  const study::Case* shown_case() const;
  // A press is taken only for the screen on display when it happened (study_layout.h explains the guard).
  std::string screen_key() const;
  bool accepts(std::int64_t t_ns, bool pointer, const std::string& what) const;
  void acknowledge(study::Phase before, int done_before, bool timed_out, std::int64_t ns);
  void note(const std::string& message, std::int64_t ns);
  // Author mode.
  void author_action(const ControlEvent& e);
  void author_select(int index);
  void author_mark(double u, double v);
  void author_store(bool as_new);
  void author_delete();
  void save_case(const study::Study& next, const std::string& old_id, const std::string& new_id);
  void author_edit_questions();
  bool editor_event(const UiEvent& u, int w, int h);  // while the question editor is open: every key is its
  bool save_questions();                             // false: refused (the editor says why and stays open)
  QuestionEditor editor_;
  static constexpr double kConfirmS = 5.0;
  std::string delete_pending_;    // a case whose deletion waits for its confirmation
  std::int64_t delete_asked_ns_ = 0;

  StudyModeOptions opt_;
  StudyHost host_;
  study::Study study_;
  Stage stage_ = Stage::Session;
  std::string reader_typed_;
  std::unique_ptr<study::StudyDb> db_;
  study::OpenedSession opened_;
  std::unique_ptr<study::SessionSink> sink_;
  std::unique_ptr<study::Session> session_;
  double last_t_ = 0;
  std::string loaded_case_;       // case id whose scene the kiosk shows ("" before the first)
  bool scene_change_ = true;
  bool view_ready_ = false;       // the loaded case's image has converged
  bool show_pending_ = false;
  double pointer_u_ = 0.5, pointer_v_ = 0.5;
  bool pointer_seen_ = false;     // a mouse/touch position is known
  double screen_x_ = 0.5, screen_y_ = 0.5;  // study.tap's window point
  int fb_w_ = 0, fb_h_ = 0;       // the framebuffer of the last draw (study.tap)
  std::string drawn_key_;         // screen_key() of the screen on display ...
  std::int64_t drawn_since_ns_ = 0;  // ... since then
  bool ack_active_ = false;       // "Answer recorded" / "Time is up" between two cases
  std::string ack_text_;
  std::int64_t ack_until_ns_ = 0;
  std::map<std::string, double> baseline_;  // interactive controls' last logged values
  bool baseline_valid_ = false;
  mutable bool dirty_ = true;
  std::int64_t last_draw_ns_ = 0;
  std::string message_;
  std::string lens_readout_;      // interactive trials: the lens values, shown under the image
  std::int64_t message_until_ns_ = 0;
  // Author mode.
  int selected_ = -1;
  bool marking_ = false;          // mark mode: clicks set the mark, the wheel sizes the circle
  std::optional<study::ExpertMark> mark_;
  double mark_mm_per_px_ = 0;
  double circle_mm_ = 16;
  study::TrialType trial_ = study::TrialType::Still;
  std::string author_scene_text_; // scene shown when no case is selected
};

}  // namespace fdvr
