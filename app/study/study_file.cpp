#include "app/study/study_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "platform/error.h"
#include "platform/os/atomic_file.h"

namespace fdvr::study {
namespace {

constexpr int kFormat = 1;

// Reads one table's keys, remembering which were used, so leftovers can be reported as unknown.
class Reader {
 public:
  Reader(const toml::table& t, std::string where) : table_(t), where_(std::move(where)) {}

  const std::string& where() const { return where_; }
  [[noreturn]] void fail(const std::string& key, const std::string& why) const {
    throw InputError(where_ + " key '" + key + "': " + why);
  }
  const toml::node* get(const std::string& key) {
    used_.insert(key);
    return table_.get(key);
  }
  std::string string(const std::string& key, std::optional<std::string> fallback = std::nullopt) {
    const toml::node* n = get(key);
    if (!n) {
      if (fallback) return *fallback;
      fail(key, "is missing");
    }
    if (auto s = n->value<std::string>()) return *s;
    fail(key, "must be a string");
  }
  double number(const std::string& key, std::optional<double> fallback, double lo, double hi) {
    const toml::node* n = get(key);
    if (!n) {
      if (fallback) return *fallback;
      fail(key, "is missing");
    }
    if (!n->is_number()) fail(key, "must be a number");
    const double v = *n->value<double>();
    if (!std::isfinite(v) || v < lo || v > hi) {
      std::ostringstream os;
      os << "value " << v << " is out of range [" << lo << ", " << hi << "]";
      fail(key, os.str());
    }
    return v;
  }
  bool boolean(const std::string& key, std::optional<bool> fallback) {
    const toml::node* n = get(key);
    if (!n) {
      if (fallback) return *fallback;
      fail(key, "is missing");
    }
    if (auto b = n->value<bool>()) return *b;
    fail(key, "must be true or false");
  }
  std::vector<double> numbers(const std::string& key, std::size_t count, double lo, double hi) {
    const toml::node* n = get(key);
    if (!n) fail(key, "is missing");
    const toml::array* a = n->as_array();
    if (!a || a->size() != count) fail(key, "must be an array of " + std::to_string(count) + " numbers");
    std::vector<double> out;
    for (const auto& e : *a) {
      if (!e.is_number()) fail(key, "must be an array of " + std::to_string(count) + " numbers");
      const double v = *e.value<double>();
      if (!std::isfinite(v) || v < lo || v > hi) {
        std::ostringstream os;
        os << "value " << v << " is out of range [" << lo << ", " << hi << "]";
        fail(key, os.str());
      }
      out.push_back(v);
    }
    return out;
  }
  const toml::table* subtable(const std::string& key) {
    const toml::node* n = get(key);
    if (!n) return nullptr;
    if (!n->is_table()) fail(key, "must be a table");
    return n->as_table();
  }
  void reject_unknown() const {
    for (auto&& [k, v] : table_) {
      if (!used_.count(std::string(k.str()))) fail(std::string(k.str()), "is not a known key");
    }
  }

 private:
  const toml::table& table_;
  std::string where_;
  std::set<std::string> used_;
};

ScreenPoint screen_point(Reader& r, const std::string& key) {
  const auto v = r.numbers(key, 2, 0.0, 1.0);
  return {v[0], v[1]};
}

Case parse_case(const toml::table& t, const std::string& where, double default_limit) {
  Reader r(t, where);
  Case c;
  c.id = r.string("id");
  if (c.id.empty()) r.fail("id", "must not be empty");
  Reader named(t, where + " (case '" + c.id + "')");
  named.get("id");
  c.method_text = named.string("method");
  c.method = parse_method_code(c.method_text, named.where() + " key 'method'");
  const std::string trial = named.string("trial", std::string("still"));
  if (trial == "still") c.trial = TrialType::Still;
  else if (trial == "interactive") c.trial = TrialType::Interactive;
  else named.fail("trial", "value '" + trial + "' must be \"still\" or \"interactive\"");
  c.rocking = named.boolean("rocking", false);
  if (c.rocking && c.trial != TrialType::Interactive)
    named.fail("rocking", "needs trial = \"interactive\" (a still trial shows one frozen image)");
  c.primary_question = named.string("primary");
  if (c.primary_question.empty()) named.fail("primary", "must not be empty");
  c.secondary_question = named.string("secondary");
  if (c.secondary_question.empty()) named.fail("secondary", "must not be empty");
  c.abnormal = named.boolean("abnormal", std::nullopt);
  c.time_limit_s = named.number("time_limit_s", default_limit, 0.5, 3600.0);

  const toml::table* scene = named.subtable("scene");
  const toml::node* scene_file = named.get("scene_file");
  if (scene && scene_file) named.fail("scene", "and 'scene_file' are both given; give one");
  if (scene) {
    std::ostringstream os;
    os << *scene;
    c.scene_toml = os.str();
  } else if (scene_file) {
    if (auto s = scene_file->value<std::string>(); s && !s->empty()) c.scene_file = *s;
    else named.fail("scene_file", "must be a non-empty string");
  } else {
    named.fail("scene", "is missing (give a [case.scene] table or scene_file = \"path\")");
  }

  if (const toml::table* m = named.subtable("mark")) {
    Reader mr(*m, named.where() + " [mark]");
    ExpertMark mark;
    const auto p = mr.numbers("patient_mm", 3, -1e5, 1e5);
    mark.patient_mm = {p[0], p[1], p[2]};
    mark.screen = screen_point(mr, "screen");
    mr.reject_unknown();
    c.mark = mark;
  } else if (c.abnormal) {
    named.fail("mark", "is missing: an abnormal case needs the expert's mark");
  }
  if (const toml::table* tol = named.subtable("tolerance")) {
    Reader tr(*tol, named.where() + " [tolerance]");
    const std::string unit = tr.string("unit", std::string("screen"));
    if (unit == "screen") c.tolerance_unit = ToleranceUnit::Screen;
    else if (unit == "mm") c.tolerance_unit = ToleranceUnit::Millimetres;
    else tr.fail("unit", "value '" + unit + "' must be \"screen\" or \"mm\"");
    c.tolerance_diameter = c.tolerance_unit == ToleranceUnit::Screen ? tr.number("diameter", std::nullopt, 1e-4, 2.0)
                                                                     : tr.number("diameter", std::nullopt, 1e-3, 1e4);
    tr.reject_unknown();
  } else if (c.abnormal) {
    named.fail("tolerance", "is missing: an abnormal case needs the tolerance circle");
  }
  if (const toml::table* a = named.subtable("arrow")) {
    Reader ar(*a, named.where() + " [arrow]");
    c.arrow = Arrow{screen_point(ar, "from"), screen_point(ar, "to")};
    ar.reject_unknown();
  }
  named.reject_unknown();
  return c;
}

toml::array point_array(const ScreenPoint& p) { return toml::array{p.u, p.v}; }

}  // namespace

const Case* Study::find(const std::string& id) const {
  for (const auto& c : cases)
    if (c.id == id) return &c;
  return nullptr;
}
Case* Study::find(const std::string& id) {
  for (auto& c : cases)
    if (c.id == id) return &c;
  return nullptr;
}

Study parse_study(const std::string& toml_text, const std::string& origin) {
  toml::table root;
  try {
    root = toml::parse(toml_text, origin);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << origin << ": TOML syntax error at line " << e.source().begin.line << ": " << e.description();
    throw InputError(os.str());
  }
  Reader top(root, origin + ":");
  Study s;
  const toml::table* meta = top.subtable("study");
  if (!meta) top.fail("study", "is missing (a [study] table with at least name)");
  Reader mr(*meta, origin + ": [study]");
  s.name = mr.string("name");
  if (s.name.empty()) mr.fail("name", "must not be empty");
  s.description = mr.string("description", std::string());
  const double format = mr.number("format", kFormat, 1, 1e9);
  if (format != kFormat) mr.fail("format", "version " + std::to_string(int(format)) + " is not supported (only 1)");
  s.default_time_limit_s = mr.number("time_limit_s", 15.0, 0.5, 3600.0);
  s.image_aspect = mr.number("image_aspect", 1.0, 0.1, 10.0);
  s.rest_every = int(mr.number("rest_every", 0.0, 0.0, 1e6));
  mr.reject_unknown();

  if (const toml::node* cases = top.get("case")) {
    const toml::array* arr = cases->as_array();
    if (!arr || !arr->is_array_of_tables()) top.fail("case", "must be an array of tables ([[case]])");
    std::set<std::string> ids;
    for (std::size_t i = 0; i < arr->size(); ++i) {
      Case c = parse_case(*arr->get(i)->as_table(), origin + ": case #" + std::to_string(i + 1),
                          s.default_time_limit_s);
      if (!ids.insert(c.id).second) throw InputError(origin + ": case #" + std::to_string(i + 1) + " key 'id': '" + c.id + "' is used twice");
      s.cases.push_back(std::move(c));
    }
  }
  top.reject_unknown();
  return s;
}

Study load_study(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the study file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_study(ss.str(), path);
}

std::string to_toml(const Study& s) {
  toml::table root;
  toml::table meta{{"name", s.name}, {"format", kFormat}, {"time_limit_s", s.default_time_limit_s},
                   {"image_aspect", s.image_aspect}, {"rest_every", s.rest_every}};
  if (!s.description.empty()) meta.insert("description", s.description);
  root.insert("study", std::move(meta));
  toml::array cases;
  for (const Case& c : s.cases) {
    toml::table t{{"id", c.id},
                  {"method", c.method_text.empty() ? to_string(c.method) : c.method_text},
                  {"trial", to_string(c.trial)},
                  {"primary", c.primary_question},
                  {"secondary", c.secondary_question},
                  {"abnormal", c.abnormal},
                  {"time_limit_s", c.time_limit_s}};
    if (c.rocking) t.insert("rocking", true);
    if (c.mark) {
      t.insert("mark", toml::table{{"patient_mm", toml::array{c.mark->patient_mm[0], c.mark->patient_mm[1],
                                                              c.mark->patient_mm[2]}},
                                   {"screen", point_array(c.mark->screen)}});
    }
    t.insert("tolerance", toml::table{{"diameter", c.tolerance_diameter}, {"unit", to_string(c.tolerance_unit)}});
    if (c.arrow) t.insert("arrow", toml::table{{"from", point_array(c.arrow->from)}, {"to", point_array(c.arrow->to)}});
    if (!c.scene_file.empty()) {
      t.insert("scene_file", c.scene_file);
    } else {
      if (c.scene_toml.find_first_not_of(" \t\r\n") == std::string::npos)
        throw InputError("case '" + c.id + "' key 'scene': the case has no scene (neither a table nor a scene_file)");
      try {
        t.insert("scene", toml::parse(c.scene_toml, "case " + c.id + " scene"));
      } catch (const toml::parse_error& e) {
        throw InputError("case '" + c.id + "' scene: the scene TOML does not parse: " + std::string(e.description()));
      }
    }
    cases.push_back(std::move(t));
  }
  if (!cases.empty()) root.insert("case", std::move(cases));
  std::ostringstream os;
  os << "# focusdvr reader study (format in app/study/README.md)\n" << root << "\n";
  return os.str();
}

void save_study_atomic(const Study& study, const std::string& path) {
  const std::string text = to_toml(study);
  parse_study(text, path + " (as written)");  // never write a file we could not read back
  // Written, flushed to disk, renamed, folder flushed: readers of `path` see the old file or the new one, never half.
  write_file_atomic(path, text, "the study file");
}

double screen_distance(const ScreenPoint& a, const ScreenPoint& b, double aspect) {
  double dx = a.u - b.u, dy = a.v - b.v;
  if (aspect >= 1.0) dx *= aspect;  // wider than tall: height is the shorter side
  else dy /= aspect;
  return std::hypot(dx, dy);
}

const char* to_string(TrialType t) { return t == TrialType::Still ? "still" : "interactive"; }
const char* to_string(ToleranceUnit u) { return u == ToleranceUnit::Screen ? "screen" : "mm"; }

}  // namespace fdvr::study
