// The nine measures of the thesis's table 5.2, computed per reader per method from trial records.
// Counts (assessments, markings) are per reader per method, as in the thesis's ANOVA tables (77 values for
// 7 methods x 11 readers). Distances and times are per-reader means by default; the thesis itself fed
// every single trial into those ANOVAs (e.g. 1533 error df for time to answer), which ContinuousUnit::Trial
// reproduces.
#pragma once

#include <string>
#include <vector>

#include "app/study/session.h"

namespace fdvr::study {

enum class MeasureId {
  CorrectAssessment,
  FalsePositives,
  FalseNegatives,
  CorrectMarking,
  CorrectAssessmentWrongMarking,
  CombinedMissed,
  NormalizedDistance,
  TimeToAnswer,
  TimeToAnswerCorrectly,
};

struct MeasureInfo {
  MeasureId id;
  const char* key;    // file names, CSV
  const char* title;  // as in table 5.2
  const char* unit;   // "count", "tolerance radii", "s"
  bool higher_is_better;
  bool is_count;
};
const std::vector<MeasureInfo>& all_measures();

enum class ContinuousUnit { ReaderMean, Trial };

// One measure's observations, grouped by method (groups[0] is the reference FF/NCC when present).
struct MeasureData {
  MeasureInfo info;
  std::vector<std::string> methods;
  std::vector<std::vector<double>> values;        // per method
  std::vector<std::vector<std::string>> labels;   // per value: the reader (pseudonym)
};

// Per-trial scoring rules (thesis 5.2.1.3 and 5.3): a primary time-out is a wrong assessment (so it counts
// as a false negative on an abnormal case and a false positive on a normal one) and a wrong marking; a
// secondary time-out keeps the "yes" and is a wrong marking.
bool assessed_correctly(const TrialRecord& t);

std::vector<MeasureData> compute_measures(const std::vector<TrialRecord>& trials,
                                          ContinuousUnit unit = ContinuousUnit::ReaderMean);

// Reference first, then the thesis's order, then any other codes alphabetically.
std::vector<std::string> ordered_methods(const std::vector<TrialRecord>& trials);

}  // namespace fdvr::study
