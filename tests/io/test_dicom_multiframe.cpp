// Objects a scanner may send besides classic slices, generated from the shared series by
// tests/io/make_dicom_variants.py (pydicom): an Enhanced CT multi-frame object placed by its functional groups must
// give exactly the volume of the classic series; a Siemens mosaic is refused with a message that says so.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "platform/io/volume_io.h"
#include "test_dicom_util.h"
#include "test_io_util.h"

namespace fdvr {
namespace {

using ::testing::HasSubstr;

// Debian's python3 with python3-pydicom (the one on PATH may be another Python without it).
bool have_pydicom() { return std::system("/usr/bin/python3 -c 'import pydicom' >/dev/null 2>&1") == 0; }

std::string make(const std::string& mode, const std::string& src, const std::string& out) {
  const std::string cmd = "/usr/bin/python3 " + std::string(FOCUSDVR_SOURCE_DIR) + "/tests/io/make_dicom_variants.py " +
                          mode + " " + src + " " + out;
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  return out;
}

#define SKIP_WITHOUT_TOOLS()                                                                  \
  if (test::series_files().size() != 28) GTEST_SKIP() << "shared DICOM series absent";      \
  if (!have_pydicom()) GTEST_SKIP() << "python3-pydicom not installed (Debian package python3-pydicom)"

TEST(DicomMultiFrame, EnhancedCtIsPlacedByItsFunctionalGroupsLikeTheClassicSeries) {
  SKIP_WITHOUT_TOOLS();
  test::TempDir tmp;
  const std::string file = make("enhanced", test::dicom_series_dir(), tmp.file("enhanced.dcm"));
  const Volume classic = load_volume(test::dicom_series_dir());
  const Volume enhanced = load_volume(file);  // one file, 28 frames stored out of spatial order
  EXPECT_EQ(enhanced.format, "DICOM");
  EXPECT_EQ(enhanced.units, "HU");  // from the shared PixelValueTransformation group
  ASSERT_EQ(enhanced.dims.x, classic.dims.x);
  ASSERT_EQ(enhanced.dims.y, classic.dims.y);
  ASSERT_EQ(enhanced.dims.z, classic.dims.z);  // the tilt and uneven gaps resampled as for the files
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) EXPECT_FLOAT_EQ(enhanced.index_to_patient.A.m[r][c], classic.index_to_patient.A.m[r][c]);
    EXPECT_FLOAT_EQ(enhanced.index_to_patient.t[r], classic.index_to_patient.t[r]);
  }
  EXPECT_TRUE(enhanced.voxels == classic.voxels);
  // In a folder beside other files it is found and read the same way.
  std::filesystem::create_directory(tmp.file("folder"));
  std::filesystem::copy_file(file, tmp.file("folder/enhanced.dcm"));
  EXPECT_TRUE(load_volume(tmp.file("folder")).voxels == classic.voxels);
}

TEST(DicomMultiFrame, SiemensMosaicIsRefusedSayingItIsAMosaic) {
  SKIP_WITHOUT_TOOLS();
  test::TempDir tmp;
  const std::string file = make("mosaic", test::series_files()[3], tmp.file("mosaic.dcm"));
  const std::string msg = test::input_error_message([&] { load_volume(file); });
  EXPECT_THAT(msg, HasSubstr("mosaic.dcm"));
  EXPECT_THAT(msg, HasSubstr("Siemens mosaic"));
}

}  // namespace
}  // namespace fdvr
