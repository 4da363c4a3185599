// A build without NIfTI or DICOM support still links and says so for the missing format.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "platform/io/volume_io.h"
#include "test_io_util.h"

namespace fdvr {
namespace {

using ::testing::HasSubstr;

#if !FOCUSDVR_TEST_HAVE_NIFTI
TEST(FormatSupport, NiftiOffSaysSo) {
  test::TempDir tmp;
  std::ofstream(tmp.file("a.nii")) << "x";
  EXPECT_THAT(test::input_error_message([&] { load_volume(tmp.file("a.nii")); }),
              HasSubstr("built without NIfTI support"));
  Volume v;
  v.dims = {1, 1, 1};
  v.voxels = {0.f};
  EXPECT_THAT(test::input_error_message([&] { export_nifti(v, tmp.file("b.nii")); }),
              HasSubstr("built without NIfTI support"));
}
#endif

#if !FOCUSDVR_TEST_HAVE_DICOM
TEST(FormatSupport, DicomOffSaysSo) {
  test::TempDir tmp;
  EXPECT_THAT(test::input_error_message([&] { load_volume(tmp.path().string()); }),
              HasSubstr("built without DICOM support"));
}
#endif

TEST(FormatSupport, UnknownExtensionIsRefused) {
  test::TempDir tmp;
  std::ofstream(tmp.file("scan.raw")) << "x";
  EXPECT_THAT(test::input_error_message([&] { load_volume(tmp.file("scan.raw")); }),
              HasSubstr("unknown volume format"));
}

}  // namespace
}  // namespace fdvr
