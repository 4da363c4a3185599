// NIfTI loading: the shared scans' geometry, the oblique scan against its own header bytes, geometry
// precedence (sform > qform > pixdim), datatypes and value mappings on hand-made files.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <zlib.h>

#include "platform/io/volume_io.h"
#include "test_io_util.h"
#include "test_nifti_util.h"

namespace fdvr {
namespace {

using test::shared_data;
using test::TempDir;
using ::testing::HasSubstr;

struct ScanFacts {
  const char* file;
  int nx, ny, nz;
  float sx, sy, sz;  // mm, from the data README (rounded there, so compared to 0.01 mm)
};

class SharedNifti : public ::testing::TestWithParam<ScanFacts> {};

TEST_P(SharedNifti, DimsSpacingAndRawUnits) {
  const ScanFacts& f = GetParam();
  std::string rel = std::string("nifti/") + f.file;
  if (!test::shared_data_present(rel)) GTEST_SKIP() << "shared scan " << rel << " absent";
  Volume v = load_volume(shared_data(rel));
  EXPECT_EQ(v.dims.x, f.nx);
  EXPECT_EQ(v.dims.y, f.ny);
  EXPECT_EQ(v.dims.z, f.nz);
  ASSERT_EQ(v.voxels.size(), v.voxel_count());
  Vec3 s = v.spacing();
  EXPECT_NEAR(s.x, f.sx, 0.01);
  EXPECT_NEAR(s.y, f.sy, 0.01);
  EXPECT_NEAR(s.z, f.sz, 0.01);
  EXPECT_EQ(v.units, "raw");  // NIfTI has no intensity unit: never guessed as HU
  float lo, hi;
  value_range(v, lo, hi);
  EXPECT_LT(lo, hi);
}

INSTANTIATE_TEST_SUITE_P(Scans, SharedNifti,
                         ::testing::Values(ScanFacts{"ct-angio-avm.nii.gz", 256, 242, 154, 0.72f, 0.72f, 1.0f},
                                           ScanFacts{"ct-head-pitch.nii.gz", 175, 248, 58, 0.8125f, 0.8125f, 2.397f},
                                           ScanFacts{"engine.nii.gz", 256, 256, 128, 1.f, 1.f, 1.f},
                                           ScanFacts{"bonsai.nii.gz", 256, 256, 256, 1.f, 1.f, 1.f}));

// The header bytes of a .nii.gz, read with zlib here, independently of niftilib.
std::vector<unsigned char> gz_header_bytes(const std::string& path) {
  std::vector<unsigned char> b(348);
  gzFile f = gzopen(path.c_str(), "rb");
  EXPECT_NE(f, nullptr);
  if (!f) return {};
  EXPECT_EQ(gzread(f, b.data(), 348), 348);
  gzclose(f);
  return b;
}
template <typename T>
T field(const std::vector<unsigned char>& b, std::size_t offset) {
  T x;
  std::memcpy(&x, b.data() + offset, sizeof x);  // the scans are little-endian, as this machine
  return x;
}

TEST(NiftiLoader, ObliqueScanMatchesItsHeaderBytesInLps) {
  const std::string rel = "nifti/ct-head-pitch.nii.gz";
  if (!test::shared_data_present(rel)) GTEST_SKIP() << "shared scan " << rel << " absent";
  auto b = gz_header_bytes(shared_data(rel));
  ASSERT_EQ(b.size(), 348u);
  ASSERT_EQ(field<std::int16_t>(b, 254), 2) << "sform_code of the README";
  float srow[3][4];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) srow[r][c] = field<float>(b, 280 + 16 * r + 4 * c);

  // The qform, from the quaternion by the NIfTI-1 formula, must describe the same grid (the file says
  // qform = sform): this checks the reference itself.
  double qb = field<float>(b, 256), qc = field<float>(b, 260), qd = field<float>(b, 264);
  double qa = std::sqrt(std::max(0.0, 1.0 - qb * qb - qc * qc - qd * qd));
  double R[3][3] = {{qa * qa + qb * qb - qc * qc - qd * qd, 2 * (qb * qc - qa * qd), 2 * (qb * qd + qa * qc)},
                    {2 * (qb * qc + qa * qd), qa * qa + qc * qc - qb * qb - qd * qd, 2 * (qc * qd - qa * qb)},
                    {2 * (qb * qd - qa * qc), 2 * (qc * qd + qa * qb), qa * qa + qd * qd - qc * qc - qb * qb}};
  double qfac = field<float>(b, 76) < 0 ? -1.0 : 1.0;
  double pix[3] = {field<float>(b, 80), field<float>(b, 84), field<float>(b, 88) * qfac};
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(R[r][c] * pix[c], srow[r][c], 1e-3) << r << "," << c;
    EXPECT_NEAR(field<float>(b, 268 + 4 * r), srow[r][3], 1e-3);
  }

  Volume v = load_volume(shared_data(rel));
  const Affine& a = v.index_to_patient;
  for (int r = 0; r < 3; ++r) {
    float sign = r < 2 ? -1.f : 1.f;  // RAS -> LPS
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(a.A.m[r][c], sign * srow[r][c], 1e-5) << r << "," << c;
    EXPECT_NEAR(a.t[r], sign * srow[r][3], 1e-4) << r;
  }
  // Really oblique: the j and k axes mix patient y and z.
  EXPECT_GT(std::fabs(a.A.m[1][2]), 0.5f);
  EXPECT_GT(std::fabs(a.A.m[2][1]), 0.2f);
}

// A small int16 file whose header a test adjusts.
struct SmallFile {
  nifti_1_header h = test::make_header(4, 3, 2, NIFTI_TYPE_INT16, 16);
  std::vector<std::int16_t> data = std::vector<std::int16_t>(24);
  SmallFile() {
    for (int i = 0; i < 24; ++i) data[i] = static_cast<std::int16_t>(i * 10 - 50);
  }
};

TEST(NiftiLoader, SformWinsOverQform) {
  TempDir tmp;
  SmallFile f;
  f.h.qform_code = 1;
  f.h.quatern_b = 0, f.h.quatern_c = 0, f.h.quatern_d = 1;  // 180 degrees about z
  f.h.sform_code = 1;
  float s[3][4] = {{2, 0, 0, 10}, {0, 3, 0, 20}, {0, 0, 4, 30}};
  std::memcpy(f.h.srow_x, s[0], 16), std::memcpy(f.h.srow_y, s[1], 16), std::memcpy(f.h.srow_z, s[2], 16);
  test::write_nii(tmp.file("s.nii"), f.h, f.data);
  Volume v = load_volume(tmp.file("s.nii"));
  EXPECT_FLOAT_EQ(v.index_to_patient.A.m[0][0], -2.f);
  EXPECT_FLOAT_EQ(v.index_to_patient.A.m[1][1], -3.f);
  EXPECT_FLOAT_EQ(v.index_to_patient.A.m[2][2], 4.f);
  EXPECT_FLOAT_EQ(v.index_to_patient.t.x, -10.f);
  EXPECT_FLOAT_EQ(v.index_to_patient.t.y, -20.f);
  EXPECT_FLOAT_EQ(v.index_to_patient.t.z, 30.f);
}

TEST(NiftiLoader, QformUsedWithoutSform) {
  TempDir tmp;
  SmallFile f;
  f.h.qform_code = 1;
  f.h.quatern_d = 1;  // 180 degrees about z: x -> -x, y -> -y in RAS, so LPS axes are +x, +y
  f.h.pixdim[1] = 0.5f, f.h.pixdim[2] = 0.75f, f.h.pixdim[3] = 2.f;
  f.h.qoffset_x = 1, f.h.qoffset_y = 2, f.h.qoffset_z = 3;
  test::write_nii(tmp.file("q.nii"), f.h, f.data);
  Volume v = load_volume(tmp.file("q.nii"));
  const auto& m = v.index_to_patient.A.m;
  EXPECT_NEAR(m[0][0], 0.5f, 1e-6);
  EXPECT_NEAR(m[1][1], 0.75f, 1e-6);
  EXPECT_NEAR(m[2][2], 2.f, 1e-6);
  EXPECT_NEAR(m[0][1], 0.f, 1e-6);
  EXPECT_NEAR(v.index_to_patient.t.x, -1.f, 1e-6);
  EXPECT_NEAR(v.index_to_patient.t.y, -2.f, 1e-6);
  EXPECT_NEAR(v.index_to_patient.t.z, 3.f, 1e-6);
}

TEST(NiftiLoader, PixdimWithoutAnyTransform) {
  TempDir tmp;
  SmallFile f;
  f.h.pixdim[1] = 0.5f, f.h.pixdim[2] = 0.75f, f.h.pixdim[3] = 2.f;
  test::write_nii(tmp.file("p.nii"), f.h, f.data);
  Volume v = load_volume(tmp.file("p.nii"));
  Vec3 s = v.spacing();
  EXPECT_FLOAT_EQ(s.x, 0.5f);
  EXPECT_FLOAT_EQ(s.y, 0.75f);
  EXPECT_FLOAT_EQ(s.z, 2.f);
}

TEST(NiftiLoader, SclSlopeInterUnderAutoAndHu) {
  TempDir tmp;
  SmallFile f;
  f.h.scl_slope = 2.f;
  f.h.scl_inter = -1024.f;
  test::write_nii(tmp.file("r.nii"), f.h, f.data);
  Volume v = load_volume(tmp.file("r.nii"));
  EXPECT_EQ(v.units, "raw");
  for (int i = 0; i < 24; ++i) EXPECT_FLOAT_EQ(v.voxels[i], 2.f * f.data[i] - 1024.f);
  LoadOptions hu;
  hu.mapping = "hu";
  Volume w = load_volume(tmp.file("r.nii"), hu);
  EXPECT_EQ(w.units, "HU");
  EXPECT_EQ(w.voxels, v.voxels);
}

TEST(NiftiLoader, SlopeZeroMeansNoRescale) {
  TempDir tmp;
  SmallFile f;
  f.h.scl_slope = 0.f;
  f.h.scl_inter = 500.f;  // ignored along with the zero slope, as the NIfTI-1 standard says
  test::write_nii(tmp.file("z.nii"), f.h, f.data);
  Volume v = load_volume(tmp.file("z.nii"));
  for (int i = 0; i < 24; ++i) EXPECT_FLOAT_EQ(v.voxels[i], f.data[i]);
}

TEST(NiftiLoader, LinearMappingIgnoresFileRescale) {
  TempDir tmp;
  SmallFile f;
  f.h.scl_slope = 2.f;
  test::write_nii(tmp.file("l.nii"), f.h, f.data);
  LoadOptions o;
  o.mapping = "linear";
  o.raw_slope = 0.5;
  o.raw_intercept = 7;
  o.units = "HU";
  Volume v = load_volume(tmp.file("l.nii"), o);
  EXPECT_EQ(v.units, "HU");
  for (int i = 0; i < 24; ++i) EXPECT_FLOAT_EQ(v.voxels[i], 0.5f * f.data[i] + 7.f);
}

template <typename T>
void check_datatype(short datatype, std::vector<T> values) {
  TempDir tmp;
  auto h = test::make_header(static_cast<int>(values.size()), 1, 1, datatype, sizeof(T) * 8);
  test::write_nii(tmp.file("d.nii"), h, values);
  Volume v = load_volume(tmp.file("d.nii"));
  ASSERT_EQ(v.voxels.size(), values.size());
  for (std::size_t i = 0; i < values.size(); ++i) EXPECT_FLOAT_EQ(v.voxels[i], float(values[i])) << datatype;
}

TEST(NiftiLoader, EveryScalarDatatypeBecomesFloat) {
  check_datatype<std::uint8_t>(NIFTI_TYPE_UINT8, {0, 1, 200, 255});
  check_datatype<std::int8_t>(NIFTI_TYPE_INT8, {-128, -1, 0, 127});
  check_datatype<std::int16_t>(NIFTI_TYPE_INT16, {-32768, -1024, 0, 3071});
  check_datatype<std::uint16_t>(NIFTI_TYPE_UINT16, {0, 1, 40000, 65535});
  check_datatype<std::int32_t>(NIFTI_TYPE_INT32, {-100000, 0, 100000, 7});
  check_datatype<std::uint32_t>(NIFTI_TYPE_UINT32, {0, 3000000u, 5, 6});
  check_datatype<float>(NIFTI_TYPE_FLOAT32, {-1.5f, 0.f, 2.25f, 1e6f});
  check_datatype<double>(NIFTI_TYPE_FLOAT64, {-1.5, 0.0, 2.25, -1e6});
  check_datatype<std::int64_t>(NIFTI_TYPE_INT64, {-5, 0, 1 << 20, 9});
}

TEST(NiftiLoader, NanAndInfVoxelsAreReplacedAndCounted) {
  TempDir tmp;
  std::vector<float> values = {5.f, NAN, -3.f, INFINITY, 8.f, -INFINITY};
  auto h = test::make_header(6, 1, 1, NIFTI_TYPE_FLOAT32, 32);
  test::write_nii(tmp.file("nan.nii"), h, values);
  test::LogCapture log;
  Volume v = load_volume(tmp.file("nan.nii"));
  for (float x : v.voxels) EXPECT_TRUE(std::isfinite(x));
  EXPECT_EQ(v.voxels, (std::vector<float>{5.f, -3.f, -3.f, -3.f, 8.f, -3.f}));  // the lowest finite value
  EXPECT_THAT(log.text(), HasSubstr("3 NaN/Inf"));
}

}  // namespace
}  // namespace fdvr
