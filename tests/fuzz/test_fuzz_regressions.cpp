// Replays every input the fuzzers ever crashed on (tests/fuzz/regressions/<harness>/) and the committed
// seeds (tests/fuzz/seeds/<harness>/) through the same harness functions libFuzzer drives. A harness
// swallows only fdvr::InputError, so the property checked is the one the fuzzers check: bad input is
// rejected with an InputError, never a crash, another exception or (under the sanitizers) a memory error.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include "harnesses.h"

namespace fs = std::filesystem;

namespace {

const fs::path kFuzzDir = fs::path(FOCUSDVR_SOURCE_DIR) / "tests" / "fuzz";

// Every harness name, also those a build may leave out (a folder for one of them is then skipped, not wrong).
const std::set<std::string> kAllNames = {
    "nifti", "nifti_gz", "dicom_series", "scene", "scene_overrides", "kiosk_config", "study_file", "bindings",
    "report_descriptor", "generic_hid", "spacemouse", "shuttle", "evdev", "gpio", "hid_recording",
    "evemu_recording", "gpio_recording"};

std::vector<std::uint8_t> read_bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

std::vector<fs::path> files_in(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && e.path().filename().string()[0] != '.') out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

void replay_folder(const std::string& kind, int& count) {
  spdlog::set_level(spdlog::level::off);
  std::error_code ec;
  if (!fs::is_directory(kFuzzDir / kind, ec)) return;
  for (const auto& entry : fs::directory_iterator(kFuzzDir / kind)) {
    if (!entry.is_directory()) continue;
    std::string name = entry.path().filename().string();
    ASSERT_TRUE(kAllNames.count(name)) << kind << "/" << name << " names no harness";
    const fdvr::fuzz::Harness* h = fdvr::fuzz::find_harness(name);
    if (!h) continue;  // that part is not in this build
    for (const fs::path& file : files_in(entry.path())) {
      SCOPED_TRACE(file.string());
      std::vector<std::uint8_t> bytes = read_bytes(file);
      EXPECT_NO_THROW(h->run(bytes.data(), bytes.size()));
      ++count;
    }
  }
}

TEST(FuzzRegressions, EveryCrashInputIsRejectedCleanly) {
  int count = 0;
  replay_folder("regressions", count);
  if (count == 0) GTEST_SKIP() << "no regression inputs in this build's harnesses";
}

TEST(FuzzRegressions, EverySeedRunsCleanly) {
  int count = 0;
  replay_folder("seeds", count);
  EXPECT_GT(count, 0) << "tests/fuzz/seeds/ holds no seed for this build's harnesses";
}

TEST(FuzzRegressions, EveryHarnessSurvivesEmptyAndTinyInputs) {
  spdlog::set_level(spdlog::level::off);
  const std::uint8_t bytes[] = {0xff, 0x00, 0x7f, 0x80, '\n', '[', '=', '"'};
  for (const fdvr::fuzz::Harness& h : fdvr::fuzz::all_harnesses()) {
    SCOPED_TRACE(h.name);
    EXPECT_TRUE(kAllNames.count(h.name));
    EXPECT_NO_THROW(h.run(bytes, 0));
    for (std::size_t n = 1; n <= sizeof bytes; ++n) EXPECT_NO_THROW(h.run(bytes, n));
  }
}

}  // namespace
