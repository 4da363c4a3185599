// write_file_atomic (platform/os/atomic_file.h): the new content replaces the old whole, and a failed replace
// keeps the old file and leaves no temporary behind. (That kill -9 mid-write leaves old-or-new is tested on the
// kiosk state and the study file, which use it: tests/kiosk, tests/study.)
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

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

TEST(AtomicFile, AMissingFolderIsAClearError) {
  test::TempDir tmp;
  const std::string p = tmp.file("no/such/folder/state.toml");
  const std::string msg = test::input_error_message([&] { write_file_atomic(p, "x", "the state file"); });
  EXPECT_THAT(msg, HasSubstr("cannot write the state file"));
}

}  // namespace
}  // namespace fdvr
