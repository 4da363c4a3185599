// One reader's pass through a study, as a display-free state machine (thesis 5.2.2). The kiosk draws what
// phase() says and feeds inputs with explicit timestamps (seconds on a monotonic clock), so tests script
// sessions deterministically. Every accepted input is handed to a SessionSink at once (the SQLite store
// commits it before the call returns).
//
//   Question --show_image--> Viewing --answer(no)--> (case done)
//                               |--answer(yes)--> Marking --click / answer(no) / time-out--> (case done)
//                               '--time-out--> (case done: wrong assessment and wrong marking)
//   (case done) --> Question of the next case, or Rest every `rest_every` cases, or Finished.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "app/study/study_file.h"

namespace fdvr::study {

enum class Phase { Question, Viewing, Marking, Rest, Finished };
enum class Answer { None, Yes, No };
// Thesis 5.2.1.3: Primary = time ran out before the yes/no (wrong assessment, wrong marking);
// Secondary = after "yes", before the click (the answer stands, the marking is wrong).
enum class Timeout { None, Primary, Secondary };

struct Click {
  ScreenPoint screen;
  std::optional<PatientPoint> patient_mm;  // the surface point under the click; empty on background
  double t_s = 0;                          // seconds after show_image
};

// The outcome of one case for one reader, with the case's facts copied in so the store alone can be analysed.
struct TrialRecord {
  std::string reader;  // reader ID (or pseudonym, once exported)
  std::string case_id;
  std::string method;  // canonical code
  int order_index = 0;
  bool abnormal = false;
  TrialType trial = TrialType::Still;
  double time_limit_s = 15;
  double tolerance_diameter = 0;
  ToleranceUnit tolerance_unit = ToleranceUnit::Screen;
  Answer first_answer = Answer::None;
  Answer final_answer = Answer::None;
  bool answer_changed = false;  // "yes" changed to "no" during marking
  double answer_time_s = 0;     // from show_image to the final primary answer; the limit on a primary time-out
  std::optional<Click> click;
  Timeout timeout = Timeout::None;
  // Click distance to the expert mark in the tolerance's unit, and divided by the circle's radius
  // (so 1 is the circle's edge, as in the thesis's "between 0 and 1 for correct marking").
  std::optional<double> click_distance;
  std::optional<double> normalized_distance;
  bool marking_correct = false;
  int control_events = 0;
};

// Something that happened, in the order it happened: what the store logs.
struct SessionEvent {
  enum Kind { ShowImage, AnswerGiven, ClickGiven, ControlChanged, TimedOut, RestBegan, RestEnded } kind;
  std::string case_id;
  int order_index = 0;
  double t = 0;          // the caller's clock, seconds
  double t_rel = 0;      // seconds after show_image (0 before it)
  std::string text;      // answer "yes"/"no", control name, time-out "primary"/"secondary"
  double value = 0;      // control value
  std::optional<Click> click;
};

class SessionSink {
 public:
  virtual ~SessionSink() = default;
  // `completed` is set when this event finished a case; both must be stored together.
  virtual void record(const SessionEvent& event, const TrialRecord* completed) = 0;
};

// The case order and progress, as created (new session) or loaded (resumed session).
struct SessionPlan {
  std::string reader_id;
  std::uint64_t seed = 0;
  std::vector<std::string> order;       // case ids
  std::vector<std::string> completed;   // case ids already answered (any order)
};

// Fisher-Yates with a portable generator, so a recorded seed reproduces the order on any standard library.
std::vector<std::string> shuffled_case_order(const Study& study, std::uint64_t seed);

class Session {
 public:
  // The study must outlive the session. Throws InputError if the plan names cases the study lacks.
  Session(const Study& study, SessionPlan plan, SessionSink* sink);

  Phase phase() const { return phase_; }
  // The case on screen (Question/Viewing/Marking), else nullptr.
  const Case* current_case() const;
  int current_index() const { return index_; }  // position in the order
  int cases_total() const { return int(plan_.order.size()); }
  int cases_done() const { return done_count_; }
  // Seconds left on the clock at time t (Viewing/Marking), else the case's full limit.
  double time_left(double t) const;
  const SessionPlan& plan() const { return plan_; }

  // Each returns whether the input was accepted. An input in the wrong phase (e.g. a double key press),
  // or going back in time, is ignored. An input that arrives at or after the deadline first ends the case
  // by its time-out (logged at the deadline) and is then ignored.
  bool show_image(double t);
  bool answer(bool yes, double t);
  bool click(const ScreenPoint& screen, const std::optional<PatientPoint>& patient_mm, double t);
  bool control_event(const std::string& name, double value, double t);
  bool tick(double t);        // ends the case if its time ran out
  bool end_rest(double t);    // leaves the rest screen

 private:
  bool check_time(double t);  // false if t is in the past; applies a due time-out
  void emit(SessionEvent e, const TrialRecord* completed = nullptr);
  SessionEvent event(SessionEvent::Kind k, double t) const;
  void begin_trial();
  void complete(const SessionEvent& finishing, double t);
  void advance();

  const Study& study_;
  SessionPlan plan_;
  SessionSink* sink_;
  Phase phase_ = Phase::Question;
  int index_ = -1;
  int done_count_ = 0;
  std::vector<bool> done_;
  double last_t_ = -1e300;
  double shown_at_ = 0;
  const Case* current_ = nullptr;  // cached: studies have hundreds of cases
  TrialRecord trial_;
};

const char* to_string(Answer a);
const char* to_string(Timeout t);
const char* to_string(Phase p);

}  // namespace fdvr::study
