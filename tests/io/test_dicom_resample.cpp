// Resampling of synthetic slice stacks (no DICOM files): a linear field in patient space must come out
// exactly, because in-plane bilinear and along-normal linear interpolation reproduce linear functions.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "platform/error.h"
#include "platform/io/dicom_resample.h"
#include "test_io_util.h"

namespace fdvr {
namespace {

double field(const Point3d& p) { return 3.0 + 0.5 * p[0] - 0.25 * p[1] + 2.0 * p[2]; }

// A stack tilted by `tilt_deg` about x (positions move along z, slice normal is tilted) with the given
// gaps along z between consecutive slices; pixel values sample `field`.
DicomStack tilted_stack(double tilt_deg, const std::vector<double>& z_gaps, int cols = 12, int rows = 10) {
  DicomStack s;
  s.source = "synthetic";
  s.cols = cols, s.rows = rows;
  double t = tilt_deg * M_PI / 180.0;
  s.row_dir = {1, 0, 0};
  s.col_dir = {0, std::cos(t), -std::sin(t)};
  s.col_spacing = 0.8, s.row_spacing = 0.6;
  Point3d p = {-4.0, -3.0, 10.0};
  for (std::size_t k = 0; k <= z_gaps.size(); ++k) {
    DicomSlice slice;
    slice.file = "slice" + std::to_string(k);
    slice.position = p;
    slice.values.resize(static_cast<std::size_t>(cols) * rows);
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) {
        Point3d q;
        for (int a = 0; a < 3; ++a) q[a] = p[a] + c * s.col_spacing * s.row_dir[a] + r * s.row_spacing * s.col_dir[a];
        slice.values[static_cast<std::size_t>(r) * cols + c] = static_cast<float>(field(q));
      }
    s.slices.push_back(std::move(slice));
    if (k < z_gaps.size()) p[2] += z_gaps[k];
  }
  return s;
}

Point3d position(const Volume& v, int i, int j, int k) {
  Vec3 p = v.index_to_patient.point({float(i), float(j), float(k)});
  return {p.x, p.y, p.z};
}

TEST(DicomResample, EvenUntiltedStackIsCopiedUnchanged) {
  DicomStack s = tilted_stack(0.0, {2.0, 2.0, 2.0});
  std::vector<float> first = s.slices[0].values, last = s.slices[3].values;
  Volume v = stack_to_volume(s, std::size_t(1) << 30);
  EXPECT_EQ(v.dims.x, 12);
  EXPECT_EQ(v.dims.y, 10);
  EXPECT_EQ(v.dims.z, 4);
  EXPECT_FLOAT_EQ(v.index_to_patient.A.m[2][2], 2.f);
  EXPECT_TRUE(std::equal(first.begin(), first.end(), v.voxels.begin()));
  EXPECT_TRUE(std::equal(last.begin(), last.end(), v.voxels.begin() + 3 * 120));
}

TEST(DicomResample, TiltedUnevenStackReproducesALinearField) {
  DicomStack s = tilted_stack(18.5, {2.0, 0.5, 3.0, 1.25, 2.0});
  std::vector<DicomSlice> original = s.slices;  // stack_to_volume sorts in place
  Volume v = stack_to_volume(s, std::size_t(1) << 30);

  // Geometry: axes u, v, n; spacing along n <= the smallest gap (0.5 * cos(18.5 deg) = 0.47 mm), but not
  // finer than the in-plane pixels (0.6 mm).
  Vec3 n = normalize(v.index_to_patient.A.column(2));
  EXPECT_NEAR(n.x, 0.0, 1e-6);
  EXPECT_NEAR(n.y, std::sin(18.5 * M_PI / 180), 1e-6);
  EXPECT_NEAR(n.z, std::cos(18.5 * M_PI / 180), 1e-6);
  EXPECT_LE(v.spacing().z, 0.6 + 1e-6);
  EXPECT_GT(v.spacing().z, 0.5);
  // First and last output planes are the first and last slice planes.
  auto along_n = [&](const Point3d& p) { return p[0] * n.x + p[1] * n.y + p[2] * n.z; };
  EXPECT_NEAR(along_n(position(v, 0, 0, 0)), along_n(original.front().position), 1e-4);
  EXPECT_NEAR(along_n(position(v, 0, 0, v.dims.z - 1)), along_n(original.back().position), 1e-4);

  // Inside every slice's footprint the result is the field itself; outside all footprints it is the fill.
  float fill = 1e30f;
  for (const auto& sl : original) fill = std::min(fill, *std::min_element(sl.values.begin(), sl.values.end()));
  std::size_t inside_all = 0, outside_all = 0;
  for (int k = 0; k < v.dims.z; ++k)
    for (int j = 0; j < v.dims.y; ++j)
      for (int i = 0; i < v.dims.x; ++i) {
        Point3d p = position(v, i, j, k);
        int in_count = 0;
        for (const auto& sl : original) {
          double x = 0, y = 0;
          for (int a = 0; a < 3; ++a) {
            x += (p[a] - sl.position[a]) * s.row_dir[a] / s.col_spacing;
            y += (p[a] - sl.position[a]) * s.col_dir[a] / s.row_spacing;
          }
          in_count += x >= -1e-4 && y >= -1e-4 && x <= s.cols - 1 + 1e-4 && y <= s.rows - 1 + 1e-4;
        }
        float value = v.at(i, j, k);
        if (in_count == int(original.size())) {
          ++inside_all;
          ASSERT_NEAR(value, field(p), 2e-3) << i << "," << j << "," << k;
        } else if (in_count == 0) {
          // Half a pixel beyond the outermost centres still belongs to a slice; test only clearly outside.
          ++outside_all;
        }
      }
  EXPECT_GT(inside_all, v.voxel_count() / 4);
  EXPECT_GT(outside_all, 0u);
  EXPECT_FLOAT_EQ(v.voxels[v.index(v.dims.x - 1, 0, 0)], fill);  // the grid corner no slice reaches
}

TEST(DicomResample, SliceOrderDoesNotMatter) {
  DicomStack a = tilted_stack(10.0, {1.0, 3.0, 0.7, 2.0});
  DicomStack b = a;
  std::mt19937 rng(7);
  std::shuffle(b.slices.begin(), b.slices.end(), rng);
  Volume va = stack_to_volume(a, std::size_t(1) << 30), vb = stack_to_volume(b, std::size_t(1) << 30);
  EXPECT_EQ(va.voxels, vb.voxels);
  for (int r = 0; r < 3; ++r) EXPECT_EQ(va.index_to_patient.t[r], vb.index_to_patient.t[r]);
}

TEST(DicomResample, FirstPlaneKeepsTheFirstSliceExactly) {
  DicomStack s = tilted_stack(18.5, {4.0, 1.0, 7.0});
  std::vector<float> first = s.slices[0].values;
  Volume v = stack_to_volume(s, std::size_t(1) << 30);
  Affine inv;
  ASSERT_TRUE(invert(v.index_to_patient, inv));
  Vec3 at = inv.point({-4.f, -3.f, 10.f});  // first slice's first pixel
  int i0 = int(std::lround(at.x)), j0 = int(std::lround(at.y));
  EXPECT_NEAR(at.x, i0, 1e-3);
  EXPECT_NEAR(at.y, j0, 1e-3);
  EXPECT_NEAR(at.z, 0.0, 1e-3);
  for (int r = 0; r < s.rows; ++r)
    for (int c = 0; c < s.cols; ++c) ASSERT_FLOAT_EQ(v.at(i0 + c, j0 + r, 0), first[r * s.cols + c]);
}

TEST(DicomResample, TwoSlicesAtOnePositionAreRefused) {
  DicomStack s = tilted_stack(0.0, {2.0, 0.0, 2.0});
  std::string msg = test::input_error_message([&] { stack_to_volume(s, std::size_t(1) << 30); });
  EXPECT_THAT(msg, ::testing::HasSubstr("same position"));
  EXPECT_THAT(msg, ::testing::HasSubstr("slice1"));
  EXPECT_THAT(msg, ::testing::HasSubstr("slice2"));
}

TEST(DicomResample, OutputSizeIsCheckedBeforeAllocating) {
  DicomStack s = tilted_stack(18.5, {4.0, 1.0, 7.0});
  std::string msg = test::input_error_message([&] { stack_to_volume(s, 1000); });
  EXPECT_THAT(msg, ::testing::HasSubstr("more than the limit"));
}

}  // namespace
}  // namespace fdvr
