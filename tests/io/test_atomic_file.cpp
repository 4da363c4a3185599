// write_file_atomic (platform/os/atomic_file.h): the new content replaces the old whole, a failed replace keeps
// the old file and leaves no temporary behind, and kill -9 at any moment of a stream of writes leaves exactly one
// of the versions written (the kiosk state, the study file and the exports all go through it).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

#include "platform/error.h"
#include "platform/os/atomic_file.h"
#include "test_io_util.h"

namespace fdvr {
namespace {

using ::testing::HasSubstr;

std::string slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

TEST(AtomicFile, ReplacesTheContentWhole) {
  test::TempDir tmp;
  const std::string p = tmp.file("state.toml");
  write_file_atomic(p, "first version, longer than the second\n", "the state file");
  write_file_atomic(p, "second\n", "the state file");
  EXPECT_EQ(slurp(p), "second\n");
  EXPECT_FALSE(std::filesystem::exists(p + ".tmp"));
}

TEST(AtomicFile, AFailedReplaceKeepsTheOldFileAndNamesIt) {
  test::TempDir tmp;
  const std::string p = tmp.file("taken");
  std::filesystem::create_directory(p);  // a folder where the file should go: the rename must fail
  std::ofstream(p + "/inside") << "old";
  const std::string msg = test::input_error_message([&] { write_file_atomic(p, "new", "the study file"); });
  EXPECT_THAT(msg, HasSubstr(p));
  EXPECT_THAT(msg, HasSubstr("the study file"));
  EXPECT_EQ(slurp(p + "/inside"), "old");
  EXPECT_FALSE(std::filesystem::exists(p + ".tmp"));
}

TEST(AtomicFile, KillNineAtAnyMomentLeavesAWholeVersion) {
  test::TempDir tmp;
  const std::string p = tmp.file("state.toml");
  // Versions of different lengths (a torn write would show as a mix or a short file), each ending in its number.
  auto version = [](int i) { return std::string(1000 + 3000 * (i % 7), char('a' + i % 26)) + "#" + std::to_string(i) + "\n"; };
  write_file_atomic(p, version(0), "the state file");
  std::mt19937 rng(12345);
  int checked = 0;
  for (int round = 0; round < 60; ++round) {
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      for (int i = 1;; ++i) write_file_atomic(p, version(i), "the state file");
    }
    std::this_thread::sleep_for(std::chrono::microseconds(rng() % 20000));  // somewhere inside some write
    kill(child, SIGKILL);
    int status = 0;
    waitpid(child, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status));
    const std::string got = slurp(p);
    const size_t hash = got.rfind('#');
    ASSERT_NE(hash, std::string::npos) << "round " << round << ": no whole version (" << got.size() << " bytes)";
    const int i = std::stoi(got.substr(hash + 1));
    ASSERT_EQ(got, version(i)) << "round " << round << ": version " << i << " is torn";
    ++checked;
    std::filesystem::remove(p + ".tmp");  // a kill between open and rename leaves it; the next write replaces it
  }
  EXPECT_EQ(checked, 60);
}

TEST(AtomicFile, AMissingFolderIsAClearError) {
  test::TempDir tmp;
  const std::string p = tmp.file("no/such/folder/state.toml");
  const std::string msg = test::input_error_message([&] { write_file_atomic(p, "x", "the state file"); });
  EXPECT_THAT(msg, HasSubstr("cannot write the state file"));
}

}  // namespace
}  // namespace fdvr
