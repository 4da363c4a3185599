// Bad DICOM folders, made from copies of the shared series edited with GDCM.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "platform/io/volume_io.h"
#include "test_dicom_util.h"
#include "test_io_util.h"

namespace fdvr {
namespace {

using test::input_error_message;
using ::testing::HasSubstr;

#define SKIP_WITHOUT_SERIES()                                                    \
  if (test::series_files().size() != 28) GTEST_SKIP() << "shared DICOM series absent"

std::vector<std::string> plain_names() {
  std::vector<std::string> names;
  for (int i = 1; i <= 28; ++i) names.push_back((i < 10 ? "0" : "") + std::to_string(i) + ".dcm");
  return names;
}

TEST(DicomBadInput, MissingFolder) {
  test::TempDir tmp;
  std::string path = tmp.file("no-such-series");
  std::string msg = input_error_message([&] { load_volume(path); });
  EXPECT_THAT(msg, HasSubstr(path));
  EXPECT_THAT(msg, HasSubstr("no such file or folder"));
}

TEST(DicomBadInput, EmptyFolder) {
  test::TempDir tmp;
  std::string msg = input_error_message([&] { load_volume(tmp.path().string()); });
  EXPECT_THAT(msg, HasSubstr(tmp.path().string()));
  EXPECT_THAT(msg, HasSubstr("empty folder"));
}

TEST(DicomBadInput, FolderWithoutDicom) {
  test::TempDir tmp;
  std::ofstream(tmp.file("a.txt")) << "hello";
  std::ofstream(tmp.file("b.dcm")) << "not dicom at all, despite the name";
  std::string msg = input_error_message([&] { load_volume(tmp.path().string()); });
  EXPECT_THAT(msg, HasSubstr("no DICOM image slices"));
}

TEST(DicomBadInput, TwoSeriesNeedAChoice) {
  SKIP_WITHOUT_SERIES();
  test::TempDir tmp;
  test::copy_series(tmp.path().string(), plain_names());
  const std::string other = "1.2.826.0.1.3680043.2.1125.42";
  for (int i = 15; i <= 28; ++i) test::set_series_uid(tmp.file(std::to_string(i) + ".dcm"), other);
  std::string original = test::read_tag_string(tmp.file("01.dcm"), 0x0020, 0x000e);
  ASSERT_FALSE(original.empty());

  std::string msg = input_error_message([&] { load_volume(tmp.path().string()); });
  EXPECT_THAT(msg, HasSubstr("2 series"));
  EXPECT_THAT(msg, HasSubstr(original + " (14 slices, CT"));
  EXPECT_THAT(msg, HasSubstr(other + " (14 slices, CT"));
  EXPECT_THAT(msg, HasSubstr("volume.series_uid"));  // says how to choose

  LoadOptions o;
  o.series_uid = other;
  Volume v = load_volume(tmp.path().string(), o);  // slices 15..28 only: gaps 7.38 mm along z
  EXPECT_NEAR(v.spacing().z * (v.dims.z - 1), (157.776 - 61.836) * std::cos(18.5 * M_PI / 180), 0.05);

  o.series_uid = "9.9.9";
  EXPECT_THAT(input_error_message([&] { load_volume(tmp.path().string(), o); }), HasSubstr("no series 9.9.9"));
}

TEST(DicomBadInput, InconsistentSliceSize) {
  SKIP_WITHOUT_SERIES();
  test::TempDir tmp;
  test::copy_series(tmp.path().string(), plain_names());
  test::shrink_to(tmp.file("07.dcm"), 256, 256);
  std::string msg = input_error_message([&] { load_volume(tmp.path().string()); });
  EXPECT_THAT(msg, HasSubstr("07.dcm"));
  EXPECT_THAT(msg, HasSubstr("256x256"));
  EXPECT_THAT(msg, HasSubstr("512x512"));
}

TEST(DicomBadInput, InconsistentOrientation) {
  SKIP_WITHOUT_SERIES();
  test::TempDir tmp;
  test::copy_series(tmp.path().string(), plain_names());
  test::set_orientation(tmp.file("12.dcm"), "1\\0\\0\\0\\1\\0");
  std::string msg = input_error_message([&] { load_volume(tmp.path().string()); });
  EXPECT_THAT(msg, HasSubstr("12.dcm"));
  EXPECT_THAT(msg, HasSubstr("ImageOrientationPatient"));
}

TEST(DicomBadInput, DuplicateSlice) {
  SKIP_WITHOUT_SERIES();
  test::TempDir tmp;
  test::copy_series(tmp.path().string(), plain_names());
  std::filesystem::copy_file(tmp.file("05.dcm"), tmp.file("05-copy.dcm"));
  std::string msg = input_error_message([&] { load_volume(tmp.path().string()); });
  EXPECT_THAT(msg, HasSubstr("same position"));
  EXPECT_THAT(msg, HasSubstr("05"));
}

// A file that makes GDCM abort (an assert in FileMetaInformation::ReadCompat, found by fuzzing; the input is
// tests/fuzz/regressions/dicom_series/gdcm-assert-readcompat.bin, whose first 16 bytes are the harness's control
// block) among the slices: the loader survives, skips that one file and loads the series as without it.
TEST(DicomBadInput, AFileThatAbortsGdcmIsSkippedAndTheSeriesLoads) {
  SKIP_WITHOUT_SERIES();
  test::TempDir tmp;
  test::copy_series(tmp.path().string(), plain_names());
  std::ifstream in(std::string(FOCUSDVR_SOURCE_DIR) + "/tests/fuzz/regressions/dicom_series/gdcm-assert-readcompat.bin",
                   std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 16u);
  std::ofstream(tmp.file("14b.dcm"), std::ios::binary) << bytes.substr(16);
  const Volume with = load_volume(tmp.path().string());
  const Volume without = load_volume(test::dicom_series_dir());
  EXPECT_EQ(with.dims.x, without.dims.x);
  EXPECT_EQ(with.dims.y, without.dims.y);
  EXPECT_EQ(with.dims.z, without.dims.z);
  EXPECT_TRUE(with.voxels == without.voxels);
}

// Patient identifiers are read only when asked (the kiosk's privacy.show_patient), and then shown printable only.
TEST(DicomPrivacy, PatientIdentityIsReadOnlyWhenAskedFor) {
  SKIP_WITHOUT_SERIES();
  test::TempDir tmp;
  test::copy_series(tmp.path().string(), plain_names());
  for (const std::string& n : plain_names()) test::set_patient(tmp.file(n), "DOE^JANE\x07", "FDVR-0001", "20240301");
  const Volume plain = load_volume(tmp.path().string());
  EXPECT_TRUE(plain.patient_identity.empty()) << plain.patient_identity;
  LoadOptions o;
  o.read_patient_identity = true;
  const Volume named = load_volume(tmp.path().string(), o);
  EXPECT_EQ(named.patient_identity, "DOE JANE?, ID FDVR-0001, study 2024-03-01");
  EXPECT_TRUE(named.voxels == plain.voxels);
}

// A slice cut short inside its pixel data (an interrupted copy): GDCM reads it, warns and would pad the rest; the
// series is refused naming the file.
TEST(DicomBadInput, TruncatedSliceRefusesTheSeriesNamingTheFile) {
  SKIP_WITHOUT_SERIES();
  test::TempDir tmp;
  test::copy_series(tmp.path().string(), plain_names());
  const auto size = std::filesystem::file_size(tmp.file("05.dcm"));
  std::filesystem::resize_file(tmp.file("05.dcm"), size - 200000);
  std::string msg = input_error_message([&] { load_volume(tmp.path().string()); });
  EXPECT_THAT(msg, HasSubstr("05.dcm"));
  EXPECT_THAT(msg, HasSubstr("truncated"));
}

// Pixel data whose own length is shorter than rows x columns x bytes.
TEST(DicomBadInput, ShortPixelDataRefusesTheSeriesNamingTheFile) {
  SKIP_WITHOUT_SERIES();
  test::TempDir tmp;
  test::copy_series(tmp.path().string(), plain_names());
  test::shorten_pixel_data(tmp.file("07.dcm"), 512 * 512);  // half of 512x512 16-bit pixels
  std::string msg = input_error_message([&] { load_volume(tmp.path().string()); });
  EXPECT_THAT(msg, HasSubstr("07.dcm"));
  EXPECT_THAT(msg, HasSubstr("262144 bytes"));
  EXPECT_THAT(msg, HasSubstr("524288"));
}

// One file given alone: a one-slice volume whose third spacing is the SliceThickness, at the slice's position,
// with the same HU as GDCM reads for that file here.
TEST(DicomSingleFile, ALoneSliceLoads) {
  SKIP_WITHOUT_SERIES();
  const std::string file = test::series_files()[4];
  const Volume v = load_volume(file);
  const test::TestSlice ref = test::read_slice(file);
  EXPECT_EQ(v.format, "DICOM");
  EXPECT_EQ(v.modality, "CT");
  ASSERT_EQ(v.dims.x, 512);
  ASSERT_EQ(v.dims.y, 512);
  ASSERT_EQ(v.dims.z, 1);
  EXPECT_NEAR(v.spacing().z, 4.0, 1e-4);  // SliceThickness of the GE series
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(v.index_to_patient.t[c], ref.position[c], 1e-3);
  ASSERT_EQ(ref.hu.size(), v.voxels.size());
  EXPECT_TRUE(ref.hu == v.voxels);
}

TEST(DicomBadInput, SizeLimit) {
  SKIP_WITHOUT_SERIES();
  LoadOptions o;
  o.max_bytes = 10 << 20;  // 28 slices of 512x512 floats need 28 MiB
  std::string msg = input_error_message([&] { load_volume(test::dicom_series_dir(), o); });
  EXPECT_THAT(msg, HasSubstr("512x512x28"));
}

}  // namespace
}  // namespace fdvr
