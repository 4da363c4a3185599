#include "app/study/measures.h"

#include <algorithm>
#include <map>
#include <set>

#include "app/study/method_code.h"

namespace fdvr::study {

const std::vector<MeasureInfo>& all_measures() {
  static const std::vector<MeasureInfo> m = {
      {MeasureId::CorrectAssessment, "correct_assessment", "Correct Assessment", "count", true, true},
      {MeasureId::FalsePositives, "false_positives", "False Positive Assessment", "count", false, true},
      {MeasureId::FalseNegatives, "false_negatives", "False Negative Assessment", "count", false, true},
      {MeasureId::CorrectMarking, "correct_marking", "Correct Marking", "count", true, true},
      {MeasureId::CorrectAssessmentWrongMarking, "correct_assessment_wrong_marking",
       "Correct Assessment Wrong Marking", "count", false, true},
      {MeasureId::CombinedMissed, "combined_missed", "Combined Missed Abnormalities", "count", false, true},
      {MeasureId::NormalizedDistance, "normalized_distance", "Distance of Marked Location", "tolerance radii",
       false, false},
      {MeasureId::TimeToAnswer, "time_to_answer", "Time of Assessment", "s", false, false},
      {MeasureId::TimeToAnswerCorrectly, "time_to_answer_correctly", "Time of Correct Assessment", "s", false,
       false},
  };
  return m;
}

bool assessed_correctly(const TrialRecord& t) {
  if (t.timeout == Timeout::Primary) return false;
  return t.final_answer == (t.abnormal ? Answer::Yes : Answer::No);
}

namespace {

// For count measures: does the trial count? For continuous ones: the value, if the trial qualifies.
std::optional<double> trial_value(MeasureId id, const TrialRecord& t) {
  const bool correct = assessed_correctly(t);
  switch (id) {
    case MeasureId::CorrectAssessment: return correct ? 1.0 : 0.0;
    case MeasureId::FalsePositives: return !t.abnormal && !correct ? 1.0 : 0.0;
    case MeasureId::FalseNegatives: return t.abnormal && !correct ? 1.0 : 0.0;
    case MeasureId::CorrectMarking: return t.marking_correct ? 1.0 : 0.0;
    case MeasureId::CorrectAssessmentWrongMarking: return t.abnormal && correct && !t.marking_correct ? 1.0 : 0.0;
    case MeasureId::CombinedMissed: return t.abnormal && !t.marking_correct ? 1.0 : 0.0;
    case MeasureId::NormalizedDistance:
      if (t.abnormal && correct && t.normalized_distance) return *t.normalized_distance;
      return std::nullopt;
    case MeasureId::TimeToAnswer: return t.answer_time_s;
    case MeasureId::TimeToAnswerCorrectly:
      if (correct) return t.answer_time_s;
      return std::nullopt;
  }
  return std::nullopt;
}

}  // namespace

std::vector<std::string> ordered_methods(const std::vector<TrialRecord>& trials) {
  std::set<std::string> present;
  for (const auto& t : trials) present.insert(t.method);
  std::vector<std::string> out;
  for (const MethodCode& m : thesis_methods())
    if (present.erase(to_string(m))) out.push_back(to_string(m));
  out.insert(out.end(), present.begin(), present.end());
  return out;
}

std::vector<MeasureData> compute_measures(const std::vector<TrialRecord>& trials, ContinuousUnit unit) {
  const std::vector<std::string> methods = ordered_methods(trials);
  std::map<std::string, std::size_t> method_index;
  for (std::size_t i = 0; i < methods.size(); ++i) method_index[methods[i]] = i;
  std::vector<std::string> readers;
  for (const auto& t : trials)
    if (std::find(readers.begin(), readers.end(), t.reader) == readers.end()) readers.push_back(t.reader);

  std::vector<MeasureData> out;
  for (const MeasureInfo& info : all_measures()) {
    MeasureData d{info, methods, std::vector<std::vector<double>>(methods.size()),
                  std::vector<std::vector<std::string>>(methods.size())};
    // (method, reader) -> sum and count of qualifying values; `seen` marks cells with any trial at all.
    std::map<std::pair<std::size_t, std::string>, std::pair<double, int>> cells;
    std::set<std::pair<std::size_t, std::string>> seen;
    for (const auto& t : trials) {
      const std::size_t m = method_index[t.method];
      seen.insert({m, t.reader});
      const auto v = trial_value(info.id, t);
      if (!v) continue;
      if (!info.is_count && unit == ContinuousUnit::Trial) {
        d.values[m].push_back(*v);
        d.labels[m].push_back(t.reader);
        continue;
      }
      auto& c = cells[{m, t.reader}];
      c.first += *v;
      c.second += 1;
    }
    if (info.is_count || unit == ContinuousUnit::ReaderMean) {
      for (std::size_t m = 0; m < methods.size(); ++m)
        for (const std::string& r : readers) {
          if (!seen.count({m, r})) continue;
          auto it = cells.find({m, r});
          if (info.is_count) {
            d.values[m].push_back(it == cells.end() ? 0.0 : it->second.first);
          } else if (it != cells.end() && it->second.second > 0) {
            d.values[m].push_back(it->second.first / it->second.second);
          } else {
            continue;  // no qualifying trial (e.g. no correct click): no mean for this reader
          }
          d.labels[m].push_back(r);
        }
    }
    out.push_back(std::move(d));
  }
  return out;
}

}  // namespace fdvr::study
