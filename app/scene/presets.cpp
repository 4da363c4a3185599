#include "platform/error.h"
#include "scene.h"

namespace fdvr {

const std::vector<std::pair<std::string, std::string>>& embedded_presets();

std::vector<std::string> preset_names() {
  std::vector<std::string> names;
  for (const auto& p : embedded_presets()) names.push_back(p.first);
  return names;
}

std::string preset_text(const std::string& name) {
  for (const auto& p : embedded_presets())
    if (p.first == name) return p.second;
  std::string known;
  for (const auto& n : preset_names()) known += (known.empty() ? "" : ", ") + n;
  throw InputError("unknown preset \"" + name + "\" (known: " + known + ")");
}

}  // namespace fdvr
