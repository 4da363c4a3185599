// --set dotted.key=value overrides, applied to the scene's TOML before it is validated.
#include <toml++/toml.h>

#include <sstream>

#include "platform/error.h"
#include "scene.h"

namespace fdvr {

namespace {

toml::table parse_or_throw(const std::string& text, const std::string& origin) {
  try {
    return toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    std::ostringstream m;
    m << origin << ":" << e.source().begin.line << ": " << e.description();
    throw InputError(m.str());
  }
}

}  // namespace

std::string apply_overrides(const std::string& scene_text, const std::vector<std::string>& overrides) {
  toml::table root = parse_or_throw(scene_text, "scene");
  for (const std::string& o : overrides) {
    size_t eq = o.find('=');
    if (eq == std::string::npos || eq == 0) throw InputError("--set " + o + ": expected dotted.key=value");
    std::string key = o.substr(0, eq), value = o.substr(eq + 1);
    // The value in TOML syntax (numbers, true/false, "strings", [arrays]); a bare word is taken as a string.
    toml::table holder;
    try {
      holder = toml::parse("v = " + value);
    } catch (const toml::parse_error&) {
      holder = toml::table{{"v", value}};
    }
    std::vector<std::string> parts;
    std::stringstream ks(key);
    for (std::string part; std::getline(ks, part, '.');) {
      if (part.empty()) throw InputError("--set " + o + ": empty component in the key");
      parts.push_back(part);
    }
    toml::table* t = &root;
    for (size_t i = 0; i + 1 < parts.size(); ++i) {
      toml::node* n = t->get(parts[i]);
      if (!n) {
        t->insert(parts[i], toml::table{});
        n = t->get(parts[i]);
      }
      if (!n->is_table()) throw InputError("--set " + o + ": " + parts[i] + " is not a table");
      t = n->as_table();
    }
    t->insert_or_assign(parts.back(), *holder.get("v"));
  }
  std::ostringstream out;
  out << root;
  return out.str();
}

}  // namespace fdvr
