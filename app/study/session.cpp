#include "app/study/session.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "platform/error.h"

namespace fdvr::study {
namespace {

// splitmix64: tiny, portable and well mixed; std::shuffle and std::uniform_int_distribution are not
// specified exactly by the standard, so they could reorder a recorded seed on another library.
std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

std::uint64_t uniform_below(std::uint64_t n, std::uint64_t& state) {
  const std::uint64_t limit = ~std::uint64_t(0) - (~std::uint64_t(0) % n);  // reject the biased tail
  for (;;) {
    const std::uint64_t r = splitmix64(state);
    if (r < limit) return r % n;
  }
}

}  // namespace

std::vector<std::string> shuffled_case_order(const Study& study, std::uint64_t seed) {
  std::vector<std::string> ids;
  for (const Case& c : study.cases) ids.push_back(c.id);
  std::uint64_t state = seed;
  for (std::size_t i = ids.size(); i > 1; --i) std::swap(ids[i - 1], ids[uniform_below(i, state)]);
  return ids;
}

Session::Session(const Study& study, SessionPlan plan, SessionSink* sink)
    : study_(study), plan_(std::move(plan)), sink_(sink) {
  std::set<std::string> seen;
  for (const std::string& id : plan_.order) {
    if (!study_.find(id))
      throw InputError("session of reader '" + plan_.reader_id + "': case '" + id + "' is not in study '" +
                       study_.name + "' (was it removed after the session started?)");
    if (!seen.insert(id).second) throw InputError("session order lists case '" + id + "' twice");
  }
  done_.assign(plan_.order.size(), false);
  for (const std::string& id : plan_.completed) {
    auto it = std::find(plan_.order.begin(), plan_.order.end(), id);
    if (it == plan_.order.end()) throw InputError("completed case '" + id + "' is not in the session order");
    if (!done_[it - plan_.order.begin()]) ++done_count_;
    done_[it - plan_.order.begin()] = true;
  }
  advance();
}

const Case* Session::current_case() const {
  if (phase_ == Phase::Finished || phase_ == Phase::Rest || index_ < 0) return nullptr;
  return current_;
}

double Session::time_left(double t) const {
  const Case* c = current_case();
  if (!c) return 0;
  if (phase_ == Phase::Question) return c->time_limit_s;
  return std::max(0.0, shown_at_ + c->time_limit_s - t);
}

void Session::advance() {
  index_ = -1;
  for (std::size_t i = 0; i < done_.size(); ++i)
    if (!done_[i]) {
      index_ = int(i);
      break;
    }
  phase_ = index_ < 0 ? Phase::Finished : Phase::Question;
  current_ = index_ < 0 ? nullptr : study_.find(plan_.order[index_]);
}

SessionEvent Session::event(SessionEvent::Kind k, double t) const {
  SessionEvent e{k, {}, index_, t, 0, {}, 0, std::nullopt};
  if (const Case* c = current_case()) e.case_id = c->id;
  if (phase_ == Phase::Viewing || phase_ == Phase::Marking) e.t_rel = t - shown_at_;
  return e;
}

void Session::emit(SessionEvent e, const TrialRecord* completed) {
  if (sink_) sink_->record(e, completed);
}

bool Session::check_time(double t) {
  if (!std::isfinite(t) || t < last_t_) return false;
  last_t_ = t;
  tick(t);
  return true;
}

bool Session::tick(double t) {
  if (!std::isfinite(t) || t < last_t_) return false;
  last_t_ = t;
  if (phase_ != Phase::Viewing && phase_ != Phase::Marking) return false;
  const Case* c = current_case();
  const double deadline = shown_at_ + c->time_limit_s;
  if (t < deadline) return false;
  trial_.timeout = phase_ == Phase::Viewing ? Timeout::Primary : Timeout::Secondary;
  if (trial_.timeout == Timeout::Primary) trial_.answer_time_s = c->time_limit_s;
  SessionEvent e = event(SessionEvent::TimedOut, deadline);
  e.text = to_string(trial_.timeout);
  complete(e, deadline);
  return true;
}

void Session::begin_trial() {
  const Case& c = *current_case();
  trial_ = TrialRecord{};
  trial_.reader = plan_.reader_id;
  trial_.case_id = c.id;
  trial_.method = to_string(c.method);
  trial_.order_index = index_;
  trial_.abnormal = c.abnormal;
  trial_.trial = c.trial;
  trial_.time_limit_s = c.time_limit_s;
  trial_.tolerance_diameter = c.tolerance_diameter;
  trial_.tolerance_unit = c.tolerance_unit;
}

// Scores the trial from the case, stores it with the event that finished it, then moves on.
void Session::complete(const SessionEvent& e, double t) {
  const Case& c = *current_case();
  if (trial_.click && c.mark) {
    std::optional<double> d;
    if (c.tolerance_unit == ToleranceUnit::Screen) {
      d = screen_distance(trial_.click->screen, c.mark->screen, study_.image_aspect);
    } else if (trial_.click->patient_mm) {  // a click on background has no patient point: wrong marking
      const auto& p = *trial_.click->patient_mm;
      const auto& m = c.mark->patient_mm;
      d = std::sqrt((p[0] - m[0]) * (p[0] - m[0]) + (p[1] - m[1]) * (p[1] - m[1]) + (p[2] - m[2]) * (p[2] - m[2]));
    }
    if (d) {
      trial_.click_distance = d;
      trial_.normalized_distance = *d / (0.5 * c.tolerance_diameter);
    }
  }
  trial_.marking_correct = c.abnormal && trial_.final_answer == Answer::Yes && trial_.timeout == Timeout::None &&
                           trial_.normalized_distance && *trial_.normalized_distance <= 1.0;
  // Stored first (event and record in one transaction): if storing throws, the case stays on screen.
  emit(e, &trial_);
  done_[index_] = true;
  ++done_count_;
  advance();
  if (phase_ == Phase::Question && study_.rest_every > 0 && done_count_ % study_.rest_every == 0) {
    phase_ = Phase::Rest;
    emit(event(SessionEvent::RestBegan, t));
  }
}

bool Session::show_image(double t) {
  if (!check_time(t) || phase_ != Phase::Question) return false;
  begin_trial();
  shown_at_ = t;
  phase_ = Phase::Viewing;
  emit(event(SessionEvent::ShowImage, t));
  return true;
}

bool Session::answer(bool yes, double t) {
  if (!check_time(t)) return false;
  if (phase_ == Phase::Viewing) {
    SessionEvent e = event(SessionEvent::AnswerGiven, t);
    e.text = yes ? "yes" : "no";
    trial_.first_answer = trial_.final_answer = yes ? Answer::Yes : Answer::No;
    trial_.answer_time_s = t - shown_at_;
    if (yes) {
      phase_ = Phase::Marking;
      emit(e);
    } else {
      complete(e, t);
    }
    return true;
  }
  if (phase_ == Phase::Marking && !yes) {  // the reader takes the "yes" back before the time runs out
    SessionEvent e = event(SessionEvent::AnswerGiven, t);
    e.text = "no";
    trial_.final_answer = Answer::No;
    trial_.answer_changed = true;
    trial_.answer_time_s = t - shown_at_;
    complete(e, t);
    return true;
  }
  return false;
}

bool Session::click(const ScreenPoint& screen, const std::optional<PatientPoint>& patient_mm, double t) {
  if (!check_time(t) || phase_ != Phase::Marking) return false;
  if (!(screen.u >= 0 && screen.u <= 1 && screen.v >= 0 && screen.v <= 1)) return false;  // off the image
  SessionEvent e = event(SessionEvent::ClickGiven, t);
  trial_.click = Click{screen, patient_mm, t - shown_at_};
  e.click = trial_.click;
  complete(e, t);
  return true;
}

bool Session::control_event(const std::string& name, double value, double t) {
  if (!check_time(t) || (phase_ != Phase::Viewing && phase_ != Phase::Marking)) return false;
  if (current_case()->trial != TrialType::Interactive) return false;  // still trials show a frozen image
  SessionEvent e = event(SessionEvent::ControlChanged, t);
  e.text = name;
  e.value = value;
  ++trial_.control_events;
  emit(e);
  return true;
}

bool Session::end_rest(double t) {
  if (!check_time(t) || phase_ != Phase::Rest) return false;
  phase_ = Phase::Question;
  emit(event(SessionEvent::RestEnded, t));
  return true;
}

const char* to_string(Answer a) { return a == Answer::Yes ? "yes" : a == Answer::No ? "no" : "none"; }
const char* to_string(Timeout t) {
  return t == Timeout::Primary ? "primary" : t == Timeout::Secondary ? "secondary" : "none";
}
const char* to_string(Phase p) {
  switch (p) {
    case Phase::Question: return "question";
    case Phase::Viewing: return "viewing";
    case Phase::Marking: return "marking";
    case Phase::Rest: return "rest";
    case Phase::Finished: return "finished";
  }
  return "?";
}

}  // namespace fdvr::study
