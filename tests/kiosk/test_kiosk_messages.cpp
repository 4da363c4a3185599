// Bad settings end with exit code 2 and a message naming the problem, as every other bad input does.
#include <gtest/gtest.h>

#include <filesystem>

#include "child_process.h"

namespace fdvr {
namespace {

using namespace fdvr::testing;

TEST(KioskMessages, KmsWithoutAnOutputIsABadSettingNotACrash) {
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/dev/dri", ec))
    if (e.path().filename().string().rfind("card", 0) == 0) GTEST_SKIP() << "this machine has a DRM card";
  const std::string dir = temp_dir("kms-none");
  Child k = spawn({FOCUSDVR_KIOSK_BIN, "--display", "kms", "--size", "64x48"}, dir + "/log.txt");
  EXPECT_EQ(wait_for(k, 60), 2) << read_file(dir + "/log.txt");
  EXPECT_NE(read_file(dir + "/log.txt").find("kms display: no usable output"), std::string::npos) << read_file(dir + "/log.txt");
}

}  // namespace
}  // namespace fdvr
