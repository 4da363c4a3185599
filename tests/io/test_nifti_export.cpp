// Export round trips: what is written loads back with the same values and geometry.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "platform/io/volume_io.h"
#include "test_io_util.h"

namespace fdvr {
namespace {

using test::TempDir;

Volume oblique_volume(bool sheared) {
  Volume v;
  v.dims = {7, 5, 3};
  v.voxels.resize(v.voxel_count());
  for (std::size_t i = 0; i < v.voxels.size(); ++i) v.voxels[i] = float(i) * 1.37f - 1024.f;
  // 30 degrees about x, spacing 0.5, 0.7, 2.5, in LPS.
  float c = std::cos(0.5236f), s = std::sin(0.5236f);
  v.index_to_patient.A = Mat3{{{0.5f, 0.f, 0.f}, {0.f, 0.7f * c, -2.5f * s}, {0.f, 0.7f * s, 2.5f * c}}};
  if (sheared) v.index_to_patient.A.m[1][2] += 0.8f;  // a gantry-tilt-like shear
  v.index_to_patient.t = {-120.f, 33.f, 7.5f};
  v.units = "HU";
  return v;
}

void expect_round_trip(const Volume& v, const std::string& path) {
  export_nifti(v, path);
  Volume back = load_volume(path);
  EXPECT_EQ(back.dims.x, v.dims.x);
  EXPECT_EQ(back.dims.y, v.dims.y);
  EXPECT_EQ(back.dims.z, v.dims.z);
  EXPECT_EQ(back.voxels, v.voxels);  // float32 stored as is: bit-exact
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(back.index_to_patient.A.m[r][c], v.index_to_patient.A.m[r][c], 1e-6);
    EXPECT_NEAR(back.index_to_patient.t[r], v.index_to_patient.t[r], 1e-5);
  }
}

TEST(NiftiExport, RoundTripNii) {
  TempDir tmp;
  expect_round_trip(oblique_volume(false), tmp.file("o.nii"));
}

TEST(NiftiExport, RoundTripNiiGz) {
  TempDir tmp;
  expect_round_trip(oblique_volume(false), tmp.file("o.nii.gz"));
}

TEST(NiftiExport, ShearedGridSurvivesAsSform) {
  TempDir tmp;
  expect_round_trip(oblique_volume(true), tmp.file("sheared.nii.gz"));
}

TEST(NiftiExport, BadTargets) {
  TempDir tmp;
  Volume v = oblique_volume(false);
  EXPECT_THAT(test::input_error_message([&] { export_nifti(v, tmp.file("x.png")); }),
              ::testing::HasSubstr("must end in .nii or .nii.gz"));
  std::string in_missing_dir = tmp.file("no/such/folder/x.nii");
  EXPECT_THAT(test::input_error_message([&] { export_nifti(v, in_missing_dir); }),
              ::testing::HasSubstr("cannot create"));
}

}  // namespace
}  // namespace fdvr
