#include "toml_reader.h"

#include <algorithm>
#include <vector>

#include <cmath>
#include <sstream>

namespace fdvr {

namespace {
std::string fmt_range(double lo, double hi) {
  std::ostringstream s;
  s << "[" << lo << ", " << hi << "]";
  return s.str();
}
}  // namespace

const toml::node* TomlReader::get(const std::string& key) {
  seen_.insert(key);
  return t_.get(key);
}

double TomlReader::number(const std::string& key, double fallback, double lo, double hi) {
  const toml::node* n = get(key);
  if (!n) return fallback;
  double v;
  if (auto f = n->value_exact<double>()) v = *f;
  else if (auto i = n->value_exact<int64_t>()) v = double(*i);
  else fail(key, "must be a number");
  if (!std::isfinite(v) || v < lo || v > hi) {
    std::ostringstream s;
    s << v;
    fail(key, "value " + s.str() + " is out of range " + fmt_range(lo, hi));
  }
  return v;
}

int TomlReader::integer(const std::string& key, int fallback, int lo, int hi) {
  const toml::node* n = get(key);
  if (!n) return fallback;
  auto i = n->value_exact<int64_t>();
  if (!i) fail(key, "must be an integer");
  if (*i < lo || *i > hi) fail(key, "value " + std::to_string(*i) + " is out of range " + fmt_range(lo, hi));
  return int(*i);
}

bool TomlReader::boolean(const std::string& key, bool fallback) {
  const toml::node* n = get(key);
  if (!n) return fallback;
  auto b = n->value_exact<bool>();
  if (!b) fail(key, "must be true or false");
  return *b;
}

std::string TomlReader::string(const std::string& key, const std::string& fallback) {
  const toml::node* n = get(key);
  if (!n) return fallback;
  auto s = n->value_exact<std::string>();
  if (!s) fail(key, "must be a string");
  return *s;
}

std::string TomlReader::choice(const std::string& key, const std::string& fallback,
                               const std::vector<std::string>& allowed) {
  std::string v = string(key, fallback);
  for (const auto& a : allowed)
    if (a == v) return v;
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + ("\"" + a + "\"");
  fail(key, "\"" + v + "\" is not one of " + list);
}

Vec3 TomlReader::vec3(const std::string& key, Vec3 fallback, double lo, double hi) {
  const toml::node* n = get(key);
  if (!n) return fallback;
  const toml::array* a = n->as_array();
  if (!a || a->size() != 3) fail(key, "must be an array of 3 numbers");
  Vec3 v;
  for (size_t i = 0; i < 3; ++i) {
    const toml::node& e = *a->get(i);
    double d;
    if (auto f = e.value_exact<double>()) d = *f;
    else if (auto k = e.value_exact<int64_t>()) d = double(*k);
    else fail(key, "must be an array of 3 numbers");
    if (!std::isfinite(d) || d < lo || d > hi) fail(key, "element " + std::to_string(i) + " is out of range " + fmt_range(lo, hi));
    v[int(i)] = float(d);
  }
  return v;
}

std::vector<std::vector<double>> TomlReader::rows(const std::string& key, size_t width) {
  std::vector<std::vector<double>> out;
  const toml::node* n = get(key);
  if (!n) return out;
  const toml::array* a = n->as_array();
  if (!a) fail(key, "must be an array of [" + std::to_string(width) + " numbers] rows");
  for (size_t r = 0; r < a->size(); ++r) {
    const toml::array* row = a->get(r)->as_array();
    if (!row || row->size() != width)
      fail(key, "row " + std::to_string(r) + " must be an array of " + std::to_string(width) + " numbers");
    std::vector<double> vals;
    for (size_t i = 0; i < width; ++i) {
      const toml::node& e = *row->get(i);
      double d;
      if (auto f = e.value_exact<double>()) d = *f;
      else if (auto k = e.value_exact<int64_t>()) d = double(*k);
      else fail(key, "row " + std::to_string(r) + " must hold numbers");
      if (!std::isfinite(d)) fail(key, "row " + std::to_string(r) + " holds a non-finite number");
      vals.push_back(d);
    }
    out.push_back(vals);
  }
  return out;
}

const toml::table* TomlReader::table(const std::string& key) {
  const toml::node* n = get(key);
  if (!n) return nullptr;
  if (!n->is_table()) fail(key, "must be a table");
  return n->as_table();
}

const toml::array* TomlReader::array(const std::string& key) {
  const toml::node* n = get(key);
  if (!n) return nullptr;
  if (!n->is_array()) fail(key, "must be an array");
  return n->as_array();
}

namespace {

// Edit distance (insertions, deletions, substitutions): how far a mistyped key is from a known one.
size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

}  // namespace

std::string TomlReader::nearest_known(const std::string& key) const {
  std::string best;
  size_t best_d = std::string::npos;
  for (const std::string& k : seen_) {
    // A known key that begins with the typed one (aperture -> aperture_mm) is the likeliest meaning.
    const size_t d = k.rfind(key, 0) == 0 || key.rfind(k, 0) == 0 ? 1 : edit_distance(key, k);
    if (d < best_d) best_d = d, best = k;
  }
  return best_d <= std::max<size_t>(2, key.size() / 3) ? best : std::string();
}

void TomlReader::finish() const {
  for (auto&& [k, v] : t_) {
    std::string key(k.str());
    if (seen_.count(key)) continue;
    const std::string near = nearest_known(key);
    throw InputError(origin_ + ": unknown key \"" + key_name(key) + "\"" +
                     (near.empty() ? "" : " (did you mean \"" + key_name(near) + "\"?)"));
  }
}

}  // namespace fdvr
