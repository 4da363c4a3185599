// Strict reading of a TOML table: every key must be read by the parser, so an unknown (misspelt) key is an
// error naming it; values of the wrong type or out of range are errors naming the dotted key.
#pragma once

#include <toml++/toml.h>

#include <set>
#include <string>
#include <vector>

#include "kernels/common.h"
#include "platform/error.h"

namespace fdvr {

class TomlReader {
 public:
  TomlReader(const toml::table& table, std::string prefix, std::string origin)
      : t_(table), prefix_(std::move(prefix)), origin_(std::move(origin)) {}

  bool has(const std::string& key) const { return t_.contains(key); }
  bool is_bool(const std::string& key) const {
    const toml::node* n = t_.get(key);
    return n && n->is_boolean();
  }
  bool is_string(const std::string& key) const {
    const toml::node* n = t_.get(key);
    return n && n->is_string();
  }
  bool is_array(const std::string& key) const {
    const toml::node* n = t_.get(key);
    return n && n->is_array();
  }
  std::string key_name(const std::string& key) const { return prefix_.empty() ? key : prefix_ + "." + key; }
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw InputError(origin_ + ": " + key_name(key) + ": " + what);
  }

  double number(const std::string& key, double fallback, double lo, double hi);
  int integer(const std::string& key, int fallback, int lo, int hi);
  bool boolean(const std::string& key, bool fallback);
  std::string string(const std::string& key, const std::string& fallback);
  std::string choice(const std::string& key, const std::string& fallback, const std::vector<std::string>& allowed);
  Vec3 vec3(const std::string& key, Vec3 fallback, double lo, double hi);
  std::vector<std::vector<double>> rows(const std::string& key, size_t width);  // array of fixed-width arrays
  const toml::table* table(const std::string& key);
  const toml::array* array(const std::string& key);

  // Throws for the first key that was never read.
  void finish() const;

 private:
  const toml::node* get(const std::string& key);
  const toml::table& t_;
  std::string prefix_, origin_;
  std::string nearest_known(const std::string& key) const;  // "" when no known key is close
  std::set<std::string> seen_;
};

}  // namespace fdvr
