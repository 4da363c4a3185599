#include "app/study/authoring.h"

#include <algorithm>
#include <cstdio>

#include "platform/error.h"

namespace fdvr::study {

std::string trim_question(const std::string& q) {
  const size_t a = q.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  return q.substr(a, q.find_last_not_of(" \t") - a + 1);
}

std::string question_problem(const std::string& q) {
  if (trim_question(q).empty()) return "a question must not be empty";
  size_t chars = 0;
  for (const char ch : q) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if ((c & 0xC0) != 0x80) ++chars;  // not a UTF-8 continuation byte: a new code point
    if (c < 0x20 || c == 0x7F) return "a question is one line of text (it has a control character)";
  }
  if (chars > kMaxQuestionChars)
    return "a question of " + std::to_string(chars) + " characters is too long (at most " +
           std::to_string(kMaxQuestionChars) + ")";
  return "";
}

Case make_case(const Study& study, const CaseDraft& d) {
  Case c;
  c.id = d.id.empty() ? next_case_id(study) : d.id;
  c.method_text = d.method;
  c.method = parse_method_code(d.method, "case '" + c.id + "' key 'method'");
  c.scene_toml = d.scene_toml;
  c.scene_file = d.scene_file;
  c.primary_question = d.primary_question;
  c.secondary_question = d.secondary_question;
  c.abnormal = d.abnormal;
  c.mark = d.mark;
  c.tolerance_diameter = d.tolerance_diameter;
  c.tolerance_unit = d.tolerance_unit;
  c.time_limit_s = d.time_limit_s.value_or(study.default_time_limit_s);
  c.arrow = d.arrow;
  c.trial = d.trial;
  // Validate through the file format itself, so authoring can never save what loading would refuse.
  Study probe;
  probe.name = study.name.empty() ? "probe" : study.name;
  probe.default_time_limit_s = study.default_time_limit_s;
  probe.image_aspect = study.image_aspect;
  probe.cases.push_back(c);
  Study back = parse_study(to_toml(probe), "new case '" + c.id + "'");
  return back.cases.front();
}

std::string add_case(Study& study, const CaseDraft& draft) {
  if (!draft.id.empty() && study.find(draft.id))
    throw InputError("case id '" + draft.id + "' is already used in study '" + study.name + "'");
  Case c = make_case(study, draft);
  study.cases.push_back(c);
  return c.id;
}

void edit_case(Study& study, const CaseDraft& draft) {
  Case* existing = study.find(draft.id);
  if (!existing) throw InputError("case id '" + draft.id + "' is not in study '" + study.name + "'");
  *existing = make_case(study, draft);
}

void remove_case(Study& study, const std::string& id) {
  auto it = std::find_if(study.cases.begin(), study.cases.end(), [&](const Case& c) { return c.id == id; });
  if (it == study.cases.end()) throw InputError("case id '" + id + "' is not in study '" + study.name + "'");
  study.cases.erase(it);
}

CaseDraft draft_of(const Case& c) {
  CaseDraft d;
  d.id = c.id;
  d.method = c.method_text.empty() ? to_string(c.method) : c.method_text;
  d.scene_toml = c.scene_toml;
  d.scene_file = c.scene_file;
  d.primary_question = c.primary_question;
  d.secondary_question = c.secondary_question;
  d.abnormal = c.abnormal;
  d.mark = c.mark;
  d.tolerance_diameter = c.tolerance_diameter;
  d.tolerance_unit = c.tolerance_unit;
  d.time_limit_s = c.time_limit_s;
  d.arrow = c.arrow;
  d.trial = c.trial;
  return d;
}

std::string next_case_id(const Study& study) {
  for (int n = int(study.cases.size()) + 1;; ++n) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "case-%03d", n);
    if (!study.find(buf)) return buf;
  }
}

}  // namespace fdvr::study
