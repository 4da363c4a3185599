// A simulated reader that drives a Session like a person at the kiosk would: for tests, for the demo
// report, and for trying a study design (how many readers does an effect of this size need?).
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "app/study/session.h"

namespace fdvr::study {

struct ReaderBehaviour {
  double sensitivity = 0.8;     // P(yes | abnormal)
  double specificity = 0.85;    // P(no | normal)
  double click_sigma = 0.6;     // click scatter around the mark, in tolerance radii (per axis)
  double median_time_s = 5.0;   // time from "show image" to the yes/no (log-normal)
  double time_log_sd = 0.45;
  double median_mark_s = 2.0;   // further time to click after "yes"
  double p_take_back = 0.03;    // P(a "yes" changed to "no" before clicking)
};

struct SimulationModel {
  ReaderBehaviour fallback;
  std::map<std::string, ReaderBehaviour> per_method;  // by canonical method code
  double reader_skill_sd = 0.3;                       // per-reader shift of the log-odds of being right
  double rest_s = 1.0;                                // time between cases

  const ReaderBehaviour& of(const std::string& method) const;
};

// Every method alike: no true effect.
SimulationModel null_model();
// Effects shaped like the thesis's results: the reference misses more and is slower; DoF without chroma
// coding adds false positives.
SimulationModel thesis_like_model();

// Runs the session to its end (or `max_cases` more cases) on a simulated clock that starts at `clock_s`
// and is advanced. Returns the number of cases finished.
int run_simulated_reader(Session& session, const SimulationModel& model, std::uint64_t seed, double& clock_s,
                         int max_cases = 1 << 30);

}  // namespace fdvr::study
