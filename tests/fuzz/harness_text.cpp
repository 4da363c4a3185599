// Text format harnesses: scene files (and command-line overrides), the kiosk configuration, study files.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "harnesses.h"
#include "fuzz_util.h"
#include "platform/error.h"

#include "app/scene/scene.h"
#if FOCUSDVR_FUZZ_HAVE_KIOSK
#include "app/kiosk/kiosk_config.h"
#endif
#if FOCUSDVR_FUZZ_HAVE_STUDY
#include "app/study/study_file.h"
#endif

namespace fdvr::fuzz {

void scene(const std::uint8_t* data, std::size_t size) {
  try {
    parse_scene_text(as_text(data, size), "fuzz.toml");
  } catch (const InputError& e) {
    note_rejected(e.what());
  }
}

// Input: scene text, a line "%%", then one override per line ("camera.distance=3").
void scene_overrides(const std::uint8_t* data, std::size_t size) {
  std::string text = as_text(data, size);
  std::vector<std::string> overrides;
  std::size_t split = text.find("\n%%\n");
  if (split != std::string::npos) {
    std::string rest = text.substr(split + 4);
    text.resize(split + 1);
    std::size_t start = 0;
    while (start <= rest.size()) {
      std::size_t end = rest.find('\n', start);
      if (end == std::string::npos) end = rest.size();
      overrides.push_back(rest.substr(start, end - start));
      start = end + 1;
    }
  }
  try {
    std::string merged = apply_overrides(text, overrides);
    parse_scene_text(merged, "fuzz.toml");
  } catch (const InputError& e) {
    note_rejected(e.what());
  }
}

void kiosk_config(const std::uint8_t* data, std::size_t size) {
#if FOCUSDVR_FUZZ_HAVE_KIOSK
  try {
    parse_kiosk_config(as_text(data, size), "kiosk.toml");
  } catch (const InputError& e) {
    note_rejected(e.what());
  }
#else
  (void)data, (void)size;
#endif
}

void study_file(const std::uint8_t* data, std::size_t size) {
#if FOCUSDVR_FUZZ_HAVE_STUDY
  study::Study s;
  try {
    s = study::parse_study(as_text(data, size), "study.toml");
  } catch (const InputError& e) {
    note_rejected(e.what());
    return;
  }
  // A study that parses must survive its own round trip (save_study_atomic writes exactly this): a
  // rejected write-back would be a study the program saved but cannot open again.
  std::string written = study::to_toml(s);
  try {
    study::parse_study(written, "study.toml (written back)");
  } catch (const InputError& e) {
    std::fprintf(stderr, "study written back does not parse: %s\n%s\n", e.what(), written.c_str());
    std::abort();
  }
#else
  (void)data, (void)size;
#endif
}

}  // namespace fdvr::fuzz
