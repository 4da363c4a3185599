#include "state_file.h"

#include <fcntl.h>
#include <toml++/toml.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "platform/error.h"
#include "platform/os/atomic_file.h"

namespace fdvr {

void write_state_atomic(const std::string& path, const SavedState& state) {
  toml::table controls;
  for (const auto& [k, v] : state.controls) controls.insert_or_assign(k, v);
  toml::table root;
  root.insert_or_assign("version", 1);
  root.insert_or_assign("scene", state.scene);
  root.insert_or_assign("controls", std::move(controls));
  std::ostringstream text;
  text << "# focusdvr kiosk state: the last view and lens (written by the kiosk; safe to delete)\n" << root << "\n";
  write_file_atomic(path, text.str(), "the state file");
}

std::optional<SavedState> read_state(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return std::nullopt;
  std::stringstream ss;
  ss << f.rdbuf();
  toml::table root;
  try {
    root = toml::parse(ss.str(), path);
  } catch (const toml::parse_error& e) {
    throw InputError(path + ": corrupt state file: " + std::string(e.description()));
  }
  SavedState s;
  s.scene = root["scene"].value_or(std::string());
  if (const toml::table* c = root["controls"].as_table())
    for (auto&& [k, v] : *c)
      if (auto d = v.value<double>()) s.controls[std::string(k.str())] = *d;
  return s;
}

bool StateSaver::maybe_save(std::int64_t now, const SavedState& state) {
  if (!enabled() || !dirty_) return false;
  if (now - last_change_ns_ < debounce_ns_ && now - first_change_ns_ < 4 * debounce_ns_) return false;
  flush(state);
  return true;
}

void StateSaver::flush(const SavedState& state) {
  if (!enabled() || !dirty_) return;
  write_state_atomic(path_, state);
  dirty_ = false;
  ++writes_;
}

}  // namespace fdvr
