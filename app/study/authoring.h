// The author mode's operations (thesis fig. 5.3, the image editor), without a display: turn the current
// view (its scene TOML) plus the expert's mark and circle into a case, edit cases, save the file.
#pragma once

#include <string>

#include "app/study/study_file.h"

namespace fdvr::study {

// What the author chose on screen. The scene is the kiosk's current view serialized as a scene table.
struct CaseDraft {
  std::string id;  // empty: next free "case-NNN"
  std::string method;
  std::string scene_toml;
  std::string scene_file;  // instead of scene_toml: a scene file path relative to the study file
  std::string primary_question;
  std::string secondary_question;
  bool abnormal = false;
  std::optional<ExpertMark> mark;
  double tolerance_diameter = 0.1;
  ToleranceUnit tolerance_unit = ToleranceUnit::Screen;
  std::optional<double> time_limit_s;  // empty: the study's default
  std::optional<Arrow> arrow;
  TrialType trial = TrialType::Still;
};

// Builds and validates a case exactly as the study file parser would (same checks, same messages).
Case make_case(const Study& study, const CaseDraft& draft);

// Adds a new case (its id must be unused) and returns its id.
std::string add_case(Study& study, const CaseDraft& draft);
// Replaces the case with draft.id (which must exist), keeping its position.
void edit_case(Study& study, const CaseDraft& draft);
void remove_case(Study& study, const std::string& id);
// The draft of an existing case, to edit and pass back to edit_case.
CaseDraft draft_of(const Case& c);

std::string next_case_id(const Study& study);

// A question typed on screen: at most this many characters (Unicode code points). Two lines of the question
// band at the reader's smallest window hold about this much.
constexpr size_t kMaxQuestionChars = 160;
// What is wrong with `q` as a question (empty: nothing): blank, too long, a line break or another control
// character (the band shows one paragraph; the file may still hold any string).
std::string question_problem(const std::string& q);
// `q` without leading and trailing spaces.
std::string trim_question(const std::string& q);

}  // namespace fdvr::study
