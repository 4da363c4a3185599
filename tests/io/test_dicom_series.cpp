// The shared GE head series (18.5 degree gantry tilt, gaps of about 1.1 to 7 mm): Hounsfield units, slice
// order from the positions alone, and the resampled grid checked against slices read here with GDCM.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>

#include "platform/io/volume_io.h"
#include "test_dicom_util.h"
#include "test_io_util.h"

namespace fdvr {
namespace {

using ::testing::HasSubstr;

const Volume& series_volume() {
  static const Volume v = load_volume(test::dicom_series_dir());
  return v;
}

#define SKIP_WITHOUT_SERIES()                                                    \
  if (test::series_files().size() != 28) GTEST_SKIP() << "shared DICOM series absent"

double dot3(const double* a, Vec3 b) { return a[0] * b.x + a[1] * b.y + a[2] * b.z; }

// Bilinear value of a slice at patient point p projected on its plane; false outside its pixel centres.
bool slice_value(const test::TestSlice& s, Vec3 p, float& out) {
  Vec3 d = {float(p.x - s.position[0]), float(p.y - s.position[1]), float(p.z - s.position[2])};
  double x = dot3(s.row_dir, d) / s.spacing[1], y = dot3(s.col_dir, d) / s.spacing[0];
  if (x < 0 || y < 0 || x > s.cols - 1 || y > s.rows - 1) return false;
  int x0 = std::min(int(x), s.cols - 2), y0 = std::min(int(y), s.rows - 2);
  double fx = x - x0, fy = y - y0;
  auto at = [&](int c, int r) { return double(s.hu[std::size_t(r) * s.cols + c]); };
  out = float((at(x0, y0) * (1 - fx) + at(x0 + 1, y0) * fx) * (1 - fy) +
              (at(x0, y0 + 1) * (1 - fx) + at(x0 + 1, y0 + 1) * fx) * fy);
  return true;
}

// The progress a load reports (the kiosk's bar while a series opens): from 0 to 1, never backwards, and a step for
// every file scanned and every slice decoded, so the bar moves while a long series loads.
TEST(DicomSeries, ProgressRisesFromZeroToOneWithAStepPerFileAndSlice) {
  SKIP_WITHOUT_SERIES();
  std::vector<double> seen;
  LoadOptions o;
  o.progress = [&](double f) { seen.push_back(f); };
  const Volume v = load_volume(test::dicom_series_dir(), o);
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.front(), 0.0);
  EXPECT_EQ(seen.back(), 1.0);
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
  std::vector<double> distinct = seen;
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  EXPECT_GE(distinct.size(), std::size_t(28 + 28));  // 28 files scanned, 28 slices decoded
  EXPECT_TRUE(v.voxels == series_volume().voxels) << "asking for progress changed the volume";
}

TEST(DicomSeries, HounsfieldUnitsAirAndBone) {
  SKIP_WITHOUT_SERIES();
  const Volume& v = series_volume();
  EXPECT_EQ(v.units, "HU");
  float lo, hi;
  value_range(v, lo, hi);
  EXPECT_GT(hi, 1000.f) << "skull bone";
  std::size_t air = std::count_if(v.voxels.begin(), v.voxels.end(), [](float x) { return x > -1100 && x < -900; });
  EXPECT_GT(air, v.voxel_count() / 10) << "air around the head";
  std::size_t brain = std::count_if(v.voxels.begin(), v.voxels.end(), [](float x) { return x > 20 && x < 60; });
  EXPECT_GT(brain, v.voxel_count() / 50) << "soft tissue";
}

TEST(DicomSeries, GridIsTiltCorrectedAlongTheSliceNormal) {
  SKIP_WITHOUT_SERIES();
  const Volume& v = series_volume();
  test::TestSlice first = test::read_slice(test::dicom_series_dir() + "/01.dcm");
  // In-plane axes are the slices' own; the third is their normal (row x col), pointing to later slices.
  Vec3 u = normalize(v.index_to_patient.A.column(0)), w = normalize(v.index_to_patient.A.column(1));
  Vec3 n = normalize(v.index_to_patient.A.column(2));
  Vec3 row = {float(first.row_dir[0]), float(first.row_dir[1]), float(first.row_dir[2])};
  Vec3 col = {float(first.col_dir[0]), float(first.col_dir[1]), float(first.col_dir[2])};
  EXPECT_NEAR(dot(u, row), 1.0, 1e-5);
  EXPECT_NEAR(dot(w, col), 1.0, 1e-5);
  EXPECT_NEAR(dot(n, normalize(cross(row, col))), 1.0, 1e-5);
  Vec3 s = v.spacing();
  EXPECT_NEAR(s.x, 0.4882812, 1e-5);
  EXPECT_NEAR(s.y, 0.4882812, 1e-5);
  // Smallest gap: 1.14 mm along z between slices 14 and 15, i.e. 1.14 * cos(18.5 deg) = 1.081 along n.
  EXPECT_LE(s.z, 1.0811 + 1e-3);
  EXPECT_GT(s.z, 1.0);
  // The stack spans slice 1 to slice 28: 151.94 mm along z = 144.09 mm along n.
  EXPECT_NEAR(s.z * (v.dims.z - 1), 151.94 * std::cos(18.5 * M_PI / 180), 0.05);
}

TEST(DicomSeries, FirstAndLastPlanesAreTheSlicesWithLowestAndHighestPosition) {
  SKIP_WITHOUT_SERIES();
  const Volume& v = series_volume();
  // 01.dcm and 28.dcm are lowest and highest along the normal (positions checked in the data README);
  // InstanceNumber and names play no part in the loader, and the shuffle test shows it.
  test::TestSlice first = test::read_slice(test::dicom_series_dir() + "/01.dcm");
  test::TestSlice last = test::read_slice(test::dicom_series_dir() + "/28.dcm");
  for (int plane : {0, v.dims.z - 1}) {
    const test::TestSlice& ref = plane == 0 ? first : last;
    std::size_t compared = 0;
    double worst = 0;
    for (int j = 0; j < v.dims.y; j += 3)
      for (int i = 0; i < v.dims.x; i += 3) {
        float expected;
        Vec3 p = v.index_to_patient.point({float(i), float(j), float(plane)});
        if (!slice_value(ref, p, expected)) continue;
        worst = std::max(worst, double(std::fabs(v.at(i, j, plane) - expected)));
        ++compared;
      }
    EXPECT_GT(compared, std::size_t(512 / 3) * (512 / 3) * 9 / 10) << "plane " << plane;
    // The same bilinear sample up to rounding: float32 voxel positions (~1e-5 mm) times edge gradients of
    // up to a few thousand HU/mm give a few hundredths of a HU.
    EXPECT_LT(worst, 0.5) << "plane " << plane;
  }
}

TEST(DicomSeries, PlanePositionsIncreaseStrictlyAlongTheNormal) {
  SKIP_WITHOUT_SERIES();
  const Volume& v = series_volume();
  Vec3 n = normalize(v.index_to_patient.A.column(2));
  double previous = -1e30;
  for (int k = 0; k < v.dims.z; ++k) {
    double d = dot(v.index_to_patient.point({0.f, 0.f, float(k)}), n);
    ASSERT_GT(d, previous + 0.5) << k;
    previous = d;
  }
}

TEST(DicomSeries, ShuffledFileNamesGiveTheIdenticalVolume) {
  SKIP_WITHOUT_SERIES();
  test::TempDir tmp;
  std::vector<std::string> names;
  for (int i = 0; i < 28; ++i) names.push_back("img" + std::to_string(1000 + i) + ".dcm");
  std::shuffle(names.begin(), names.end(), std::mt19937(2024));
  test::copy_series(tmp.path().string(), names);
  Volume shuffled = load_volume(tmp.path().string());
  const Volume& v = series_volume();
  ASSERT_EQ(shuffled.voxels.size(), v.voxels.size());
  EXPECT_TRUE(shuffled.voxels == v.voxels);
  for (int r = 0; r < 3; ++r) {
    EXPECT_EQ(shuffled.index_to_patient.t[r], v.index_to_patient.t[r]);
    for (int c = 0; c < 3; ++c) EXPECT_EQ(shuffled.index_to_patient.A.m[r][c], v.index_to_patient.A.m[r][c]);
  }
}

TEST(DicomSeries, NonDicomFilesAreIgnoredByName) {
  SKIP_WITHOUT_SERIES();
  test::TempDir tmp;
  std::vector<std::string> names;
  for (int i = 1; i <= 28; ++i) names.push_back(std::to_string(i) + ".dcm");
  test::copy_series(tmp.path().string(), names);
  std::ofstream(tmp.file("notes.txt")) << "scanned on Tuesday\n";
  test::LogCapture log;
  Volume v = load_volume(tmp.path().string());
  EXPECT_THAT(log.text(), HasSubstr("notes.txt"));
  EXPECT_TRUE(v.voxels == series_volume().voxels);
}

}  // namespace
}  // namespace fdvr
