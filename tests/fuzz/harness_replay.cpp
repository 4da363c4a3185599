// Capture (replay) harnesses: a hid-recorder, evemu or GPIO edge-log file from the field is parsed and
// played through InputHub with the shipped bindings, the very path `focusdvr-input-monitor --replay` and
// the kiosk take. The format-specific parser runs first on its own, so each harness reaches its parser
// even where format detection would send the text elsewhere.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "harnesses.h"
#include "fuzz_util.h"
#include "platform/error.h"

#include "input/hub/input_hub.h"
#include "input/replay/recordings.h"

namespace fdvr::fuzz {
namespace {

// The shipped bindings (config/bindings/*.toml), read once.
const std::vector<std::pair<std::string, std::string>>& shipped_bindings() {
  static const std::vector<std::pair<std::string, std::string>> files = [] {
    std::vector<std::pair<std::string, std::string>> out;
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(FOCUSDVR_SOURCE_DIR "/config/bindings", ec)) {
      if (e.path().extension() != ".toml") continue;
      std::ifstream f(e.path());
      std::stringstream s;
      s << f.rdbuf();
      out.emplace_back(e.path().filename().string(), s.str());
    }
    return out;
  }();
  return files;
}

void replay_through_hub(const std::string& path) {
  InputHub hub;
  for (const auto& [name, text] : shipped_bindings()) hub.load_bindings_text(text, name);
  try {
    hub.add_replay(path);
  } catch (const InputError& e) {
    note_rejected(e.what());
    return;
  }
  // Polls spaced ever wider apart (capture times may be anything), ending far past any capture.
  std::int64_t now = 1'000'000'000;
  for (int i = 0; i < 24 && !hub.replays_finished(); ++i) {
    hub.poll(now);
    hub.device_status();
    now += std::int64_t(1) << (2 * i + 14);
  }
  hub.poll(std::numeric_limits<std::int64_t>::max() / 4);
  hub.counters();
}

}  // namespace

void hid_recording(const std::uint8_t* data, std::size_t size) {
  std::string text = as_text(data, size);
  try {
    parse_hid_recording(text, "capture.hid");
  } catch (const InputError& e) {
    note_rejected(e.what());
  }
  replay_through_hub(write_scratch_file("capture.hid", data, size));
}

void evemu_recording(const std::uint8_t* data, std::size_t size) {
  std::string text = as_text(data, size);
  try {
    parse_evemu_recording(text, "capture.evemu");
  } catch (const InputError& e) {
    note_rejected(e.what());
  }
  replay_through_hub(write_scratch_file("capture.evemu", data, size));
}

void gpio_recording(const std::uint8_t* data, std::size_t size) {
  std::string text = as_text(data, size);
  try {
    parse_gpio_recording(text, "capture.edges");
  } catch (const InputError& e) {
    note_rejected(e.what());
  }
  replay_through_hub(write_scratch_file("capture.edges", data, size));
}

}  // namespace fdvr::fuzz
