// Peer check: the tilted, unevenly spaced GE series loaded here against dcm2niix's tilt-corrected, evenly
// spaced conversion (ge_Tilt_Eq_1.nii), compared in patient space: each sampled voxel of our export is
// mapped through both affines into dcm2niix's grid and sampled trilinearly there.
//
// dcm2niix (v1.0.20220720 at least) writes that file with qform and sform both code 1 but different: the
// qform is the tilt-corrected grid (in-plane axes of the slices, third axis on their normal, which is what
// the voxels hold), while the sform is sheared and puts the data several mm off (mean difference of about
// 300 HU against ours, against about 4 HU with the qform). So its geometry is taken from the qform here,
// read through niftilib, rather than from load_volume's sform-first rule.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <vector>

#include <nifti1_io.h>

#include "platform/io/volume_io.h"
#include "test_dicom_util.h"
#include "test_io_util.h"

namespace fdvr {
namespace {

struct Comparison {
  std::size_t count = 0;
  double mean_abs = 0, p99_abs = 0, max_abs = 0;
};

// Our voxels on a stride that lie inside the scanned stack on both sides: above our fill value (which
// marks "no slice here") and inside dcm2niix's grid, above its background. `shift` moves the sample in mm.
Comparison compare(const Volume& ours, const Volume& theirs, Vec3 shift, int stride, int kstride) {
  Affine to_theirs;
  EXPECT_TRUE(invert(theirs.index_to_patient, to_theirs));
  float our_fill, their_fill, hi;
  value_range(ours, our_fill, hi);
  value_range(theirs, their_fill, hi);
  std::vector<float> diffs;
  for (int k = 0; k < ours.dims.z; k += kstride)
    for (int j = 0; j < ours.dims.y; j += stride)
      for (int i = 0; i < ours.dims.x; i += stride) {
        float mine = ours.at(i, j, k);
        if (mine <= our_fill) continue;
        Vec3 p = ours.index_to_patient.point({float(i), float(j), float(k)}) + shift;
        float other;
        if (!test::sample_trilinear(theirs, to_theirs.point(p), other) || other <= their_fill) continue;
        diffs.push_back(std::fabs(mine - other));
      }
  Comparison c;
  c.count = diffs.size();
  if (diffs.empty()) return c;
  double sum = 0;
  for (float d : diffs) sum += d;
  c.mean_abs = sum / double(diffs.size());
  auto p99 = diffs.begin() + static_cast<std::ptrdiff_t>(diffs.size() * 99 / 100);
  std::nth_element(diffs.begin(), p99, diffs.end());
  c.p99_abs = *p99;
  c.max_abs = *std::max_element(diffs.begin(), diffs.end());
  return c;
}

// The shift (mm) that best aligns dcm2niix's volume with ours: coordinate descent over patient x, y, z,
// first on a 0.5 mm lattice within +-3 mm, then on 0.1 mm within +-0.5 mm of the best. Same geometry: zero.
Vec3 best_aligning_shift(const Volume& ours, const Volume& theirs) {
  Vec3 best = {0, 0, 0};
  double best_mean = compare(ours, theirs, best, 8, 4).mean_abs;
  for (float step : {0.5f, 0.1f}) {
    Vec3 centre = best;
    for (int axis = 0; axis < 3; ++axis)
      for (int n = -6; n <= 6; ++n) {
        if (step < 0.5f && std::abs(n) > 5) continue;
        Vec3 t = best;
        t[axis] = centre[axis] + step * n;
        double mean = compare(ours, theirs, t, 8, 4).mean_abs;
        if (mean < best_mean - 1e-9) best_mean = mean, best = t;
      }
  }
  return best;
}

TEST(DicomVsDcm2niix, SameHounsfieldUnitsInPatientSpace) {
  if (test::series_files().size() != 28) GTEST_SKIP() << "shared DICOM series absent";
  if (std::system("command -v dcm2niix > /dev/null 2>&1") != 0) GTEST_SKIP() << "dcm2niix not installed";
  test::TempDir tmp;
  std::string cmd = "dcm2niix -o '" + tmp.path().string() + "' -f ge '" + test::dicom_series_dir() + "' > '" +
                    tmp.file("dcm2niix.log") + "' 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::string peer, listing;
  for (const auto& e : std::filesystem::directory_iterator(tmp.path())) {
    std::string name = e.path().filename().string();
    listing += name + " ";
    if (name.find("Tilt_Eq") != std::string::npos && e.path().extension() == ".nii") peer = e.path().string();
  }
  ASSERT_FALSE(peer.empty()) << "no *Tilt_Eq*.nii among: " << listing;

  Volume theirs = load_volume(peer);
  {
    nifti_image* nim = nifti_image_read(peer.c_str(), 0);
    ASSERT_NE(nim, nullptr);
    ASSERT_GT(nim->qform_code, 0);
    for (int r = 0; r < 3; ++r) {
      float sign = r < 2 ? -1.f : 1.f;  // RAS -> LPS
      for (int c = 0; c < 3; ++c) theirs.index_to_patient.A.m[r][c] = sign * nim->qto_xyz.m[r][c];
      theirs.index_to_patient.t[r] = sign * nim->qto_xyz.m[r][3];
    }
    nifti_image_free(nim);
  }
  // Ours as exported: the series through export_nifti and back, which must change nothing.
  const Volume loaded = load_volume(test::dicom_series_dir());
  export_nifti(loaded, tmp.file("ours.nii"));
  const Volume ours = load_volume(tmp.file("ours.nii"));
  ASSERT_TRUE(ours.voxels == loaded.voxels);
  for (int r = 0; r < 3; ++r) {
    EXPECT_NEAR(ours.index_to_patient.t[r], loaded.index_to_patient.t[r], 1e-4);
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(ours.index_to_patient.A.m[r][c], loaded.index_to_patient.A.m[r][c], 1e-6);
  }

  // Geometry 1: both grids' axes. Ours runs along +rows, +columns, +normal; dcm2niix flips the row axis.
  const auto& A = ours.index_to_patient.A;
  const auto& B = theirs.index_to_patient.A;
  double worst_angle = 0;
  for (int c = 0; c < 3; ++c) {
    double cosine = std::fabs(dot(normalize(A.column(c)), normalize(B.column(c))));
    worst_angle = std::max(worst_angle, std::acos(std::min(1.0, cosine)) * 180 / M_PI);
  }
  // Geometry 2: the planes bounding each stack, along the shared normal (both should be slices 1 and 28).
  Vec3 n = normalize(A.column(2));
  auto plane = [&](const Volume& v, int k) { return dot(v.index_to_patient.point({0.f, 0.f, float(k)}), n); };
  double first_plane_mm = std::fabs(plane(ours, 0) - plane(theirs, 0));
  double last_plane_mm = std::fabs(plane(ours, ours.dims.z - 1) - plane(theirs, theirs.dims.z - 1));
  // Geometry 3: the residual shift that best aligns the voxel contents.
  Vec3 shift = best_aligning_shift(ours, theirs);

  Comparison c = compare(ours, theirs, {0, 0, 0}, 2, 1);
  std::printf(
      "dcm2niix peer (%s): %zu voxels compared: mean |HU diff| %.2f, 99th percentile %.1f, max %.1f\n"
      "  axes agree to %.4f deg; first/last planes %.3f / %.3f mm apart; best-aligning shift (%.2f, %.2f, %.2f) mm\n",
      std::filesystem::path(peer).filename().c_str(), c.count, c.mean_abs, c.p99_abs, c.max_abs, worst_angle,
      first_plane_mm, last_plane_mm, shift.x, shift.y, shift.z);

  // Both are linear interpolations of the same slices onto grids of different spacing (ours 1.08 mm along
  // the normal, dcm2niix's 2.62 mm), so they differ only where the 4 to 7 mm gaps are interpolated across
  // bone/air edges of thousands of HU/mm. Measured: mean 4.3 HU, 99th percentile about 80 HU, max about
  // 780 HU; a misplaced grid (e.g. dcm2niix's own sform, a few mm off) gives a mean near 300 HU.
  EXPECT_GT(c.count, ours.voxel_count() / 8);
  EXPECT_LT(c.mean_abs, 10.0);
  EXPECT_LT(c.p99_abs, 150.0);
  EXPECT_LT(c.max_abs, 1500.0);
  EXPECT_LT(worst_angle, 0.01);
  EXPECT_LT(first_plane_mm, 0.05);
  EXPECT_LT(last_plane_mm, 0.05);
  EXPECT_LT(length(shift), 0.25f);  // residual misalignment below half a pixel
}

}  // namespace
}  // namespace fdvr
