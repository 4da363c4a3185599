#include "app/study/simulated_reader.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace fdvr::study {

const ReaderBehaviour& SimulationModel::of(const std::string& method) const {
  auto it = per_method.find(method);
  return it == per_method.end() ? fallback : it->second;
}

SimulationModel null_model() { return SimulationModel{}; }

SimulationModel thesis_like_model() {
  SimulationModel m;
  ReaderBehaviour ref;
  ref.sensitivity = 0.55;
  ref.specificity = 0.85;
  ref.click_sigma = 0.75;
  ref.median_time_s = 7.5;
  m.per_method["FF/NCC"] = ref;
  ReaderBehaviour good;
  good.sensitivity = 0.85;
  good.specificity = 0.85;
  good.click_sigma = 0.55;
  good.median_time_s = 5.0;
  for (const char* code : {"TFBB/NCC", "TFBB/RFBO+", "TFBB/YFCO", "TFBB+DoF/RFBO+", "TFBB+DoF/YFCO"})
    m.per_method[code] = good;
  ReaderBehaviour dof = good;  // DoF borders mistaken for abnormalities; clicks land further off
  dof.specificity = 0.55;
  dof.click_sigma = 0.9;
  m.per_method["TFBB+DoF/NCC"] = dof;
  m.fallback = good;
  return m;
}

int run_simulated_reader(Session& s, const SimulationModel& model, std::uint64_t seed, double& clock, int max_cases) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const double skill = model.reader_skill_sd * normal(rng);
  auto logit = [](double p) { return std::log(p / (1 - p)); };
  auto logistic = [](double x) { return 1 / (1 + std::exp(-x)); };
  int finished = 0;
  while (s.phase() != Phase::Finished && finished < max_cases) {
    if (s.phase() == Phase::Rest) {
      clock += 30;
      s.end_rest(clock);
      continue;
    }
    const Case& c = *s.current_case();
    const ReaderBehaviour& b = model.of(to_string(c.method));
    clock += model.rest_s;
    s.show_image(clock);
    const double shown = clock;
    const double deadline = shown + c.time_limit_s;
    const double p_right = logistic(logit(std::clamp(c.abnormal ? b.sensitivity : b.specificity, 1e-6, 1 - 1e-6)) + skill);
    const bool right = uniform(rng) < p_right;
    const bool says_yes = c.abnormal ? right : !right;
    const double t_answer = shown + b.median_time_s * std::exp(b.time_log_sd * normal(rng));
    if (c.trial == TrialType::Interactive) {  // a few focus adjustments while looking
      for (double t = shown + 0.7; t < std::min(t_answer, deadline) - 0.1; t += 0.9)
        s.control_event("focus_distance", 2.0 * normal(rng), t);
    }
    if (t_answer >= deadline) {
      clock = deadline + 0.01;
      s.tick(clock);
    } else {
      clock = t_answer;
      s.answer(says_yes, clock);
      if (says_yes) {
        const double t_mark = clock + b.median_mark_s * std::exp(0.4 * normal(rng));
        if (uniform(rng) < b.p_take_back) {
          clock = std::max(clock, std::min(t_mark, deadline - 1e-3));
          s.answer(false, clock);
        } else if (t_mark >= deadline) {
          clock = deadline + 0.01;
          s.tick(clock);
        } else {
          clock = t_mark;
          ScreenPoint p{uniform(rng), uniform(rng)};
          std::optional<PatientPoint> mm;
          if (c.mark && c.abnormal && right) {
            const double radius = 0.5 * c.tolerance_diameter;
            if (c.tolerance_unit == ToleranceUnit::Screen) {
              p = {std::clamp(c.mark->screen.u + b.click_sigma * radius * normal(rng), 0.0, 1.0),
                   std::clamp(c.mark->screen.v + b.click_sigma * radius * normal(rng), 0.0, 1.0)};
            } else {
              const auto& m = c.mark->patient_mm;
              mm = PatientPoint{m[0] + b.click_sigma * radius * normal(rng), m[1] + b.click_sigma * radius * normal(rng),
                                m[2] + b.click_sigma * radius * normal(rng)};
              p = c.mark->screen;
            }
          }
          s.click(p, mm, clock);
        }
      }
    }
    ++finished;
  }
  return finished;
}

}  // namespace fdvr::study
