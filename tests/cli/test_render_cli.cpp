// focusdvr-render run as a program: what reaches stdout, stderr and the exit code.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <sys/wait.h>

#include "test_dicom_util.h"
#include "test_io_util.h"

namespace fdvr {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

struct ToolRun {
  int code = -1;
  std::string out, err;
};

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// Runs focusdvr-render with `args` (already shell-quoted), stdout and stderr kept apart.
ToolRun render(const test::TempDir& tmp, const std::string& args) {
  const std::string out = tmp.file("stdout.txt"), err = tmp.file("stderr.txt");
  const std::string cmd = std::string(FOCUSDVR_RENDER_BIN) + " " + args + " >" + out + " 2>" + err;
  ToolRun r;
  const int status = std::system(cmd.c_str());
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

std::vector<std::string> plain_names() {
  std::vector<std::string> names;
  for (int i = 1; i <= 28; ++i) names.push_back((i < 10 ? "0" : "") + std::to_string(i) + ".dcm");
  return names;
}

#define SKIP_WITHOUT_SERIES() \
  if (test::series_files().size() != 28) GTEST_SKIP() << "shared DICOM series absent"

// The check: `--describe-volume DIR | python3 -m json.tool` works, because the loader's log line (the
// series is resampled: gantry tilt) goes to stderr and stdout holds one JSON document.
TEST(RenderCli, DescribeVolumePrintsOnlyJsonOnStdout) {
  SKIP_WITHOUT_SERIES();
  test::TempDir tmp;
  const ToolRun r = render(tmp, "--describe-volume " + test::dicom_series_dir());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("resampled"));  // the log line is there, on stderr
  nlohmann::json j = nlohmann::json::parse(r.out);  // throws (fails the test) on anything but JSON
  EXPECT_EQ(j["format"], "DICOM");
  EXPECT_EQ(j["modality"], "CT");
  EXPECT_EQ(j["units"], "HU");
}

// volume.series_uid (or --series-uid) picks the series for --describe-volume and --export-volume too, and the
// several-series message says how to choose.
TEST(RenderCli, SeriesChoiceIsHonouredByDescribeAndExport) {
  SKIP_WITHOUT_SERIES();
  test::TempDir tmp;
  const std::string dir = tmp.file("two");
  std::filesystem::create_directory(dir);
  test::copy_series(dir, plain_names());
  const std::string other = "1.2.826.0.1.3680043.2.1125.77";
  for (int i = 15; i <= 28; ++i) test::set_series_uid(dir + "/" + std::to_string(i) + ".dcm", other);
  const std::string original = test::read_tag_string(dir + "/01.dcm", 0x0020, 0x000e);

  const ToolRun none = render(tmp, "--describe-volume " + dir);
  EXPECT_EQ(none.code, 2);
  EXPECT_THAT(none.err, HasSubstr("2 series"));
  EXPECT_THAT(none.err, HasSubstr("--series-uid"));
  EXPECT_THAT(none.err, HasSubstr("volume.series_uid"));
  EXPECT_TRUE(none.out.empty());

  const ToolRun a = render(tmp, "--describe-volume " + dir + " --series-uid " + other);
  ASSERT_EQ(a.code, 0) << a.err;
  EXPECT_EQ(nlohmann::json::parse(a.out)["series_uid"], other);
  const ToolRun b = render(tmp, "--describe-volume " + dir + " --set 'volume.series_uid=\"" + original + "\"'");
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_EQ(nlohmann::json::parse(b.out)["series_uid"], original);

  const ToolRun e = render(tmp, "--export-volume " + dir + " " + tmp.file("other.nii") + " --series-uid " + other);
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_GT(std::filesystem::file_size(tmp.file("other.nii")), 348u);
  const ToolRun bad = render(tmp, "--export-volume " + dir + " " + tmp.file("x.nii") + " --series-uid 9.9.9");
  EXPECT_EQ(bad.code, 2);
  EXPECT_THAT(bad.err, HasSubstr("no series 9.9.9"));
}

// A DICOM MR series under an HU preset: the message names DICOM and the modality, not NIfTI.
TEST(RenderCli, HuPresetOnAnMrSeriesNamesDicom) {
  SKIP_WITHOUT_SERIES();
  test::TempDir tmp;
  const std::string dir = tmp.file("mr");
  std::filesystem::create_directory(dir);
  test::copy_series(dir, plain_names());
  for (const std::string& n : plain_names()) test::set_modality(dir + "/" + n, "MR");
  const ToolRun r = render(tmp, "--volume " + dir + " --out " + tmp.file("x.png"));
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("DICOM MR series"));
  EXPECT_THAT(r.err, Not(HasSubstr("NIfTI")));
}

}  // namespace
}  // namespace fdvr
