#include "default_bindings.h"

#include <utility>

namespace fdvr {

const std::vector<std::pair<std::string, std::string>>& embedded_bindings();  // generated: cmake/embed_text_files.cmake

const std::vector<std::string>& shipped_bindings_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& [name, text] : embedded_bindings()) n.push_back(name);
    return n;
  }();
  return names;
}

std::vector<BindingsSource> kiosk_bindings(const std::vector<std::string>& configured) {
  std::vector<BindingsSource> out;
  auto shipped = [&] {
    for (const auto& [name, text] : embedded_bindings()) out.push_back({name + " (built in)", text});
  };
  bool any = false;
  for (const std::string& c : configured) {
    if (c.empty()) continue;
    any = true;
    if (c == "shipped") shipped();
    else out.push_back({c, ""});
  }
  if (!any) shipped();
  return out;
}

}  // namespace fdvr
