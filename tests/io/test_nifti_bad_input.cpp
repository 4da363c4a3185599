// Bad NIfTI input: each case must be an InputError whose message names the file and the problem, before
// anything is allocated from a corrupt header.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <zlib.h>

#include "platform/io/volume_io.h"
#include "test_io_util.h"
#include "test_nifti_util.h"

namespace fdvr {
namespace {

using test::input_error_message;
using test::TempDir;
using ::testing::HasSubstr;

Volume ramp_volume() {
  Volume v;
  v.dims = {16, 8, 4};
  v.voxels.resize(v.voxel_count());
  for (std::size_t i = 0; i < v.voxels.size(); ++i) v.voxels[i] = float(i) * 0.25f - 100.f;
  v.source = "ramp";
  return v;
}

void truncate_file(const std::string& path, double keep) {
  auto size = std::filesystem::file_size(path);
  std::filesystem::resize_file(path, static_cast<std::uintmax_t>(size * keep));
}

TEST(NiftiBadInput, MissingFile) {
  TempDir tmp;
  std::string path = tmp.file("absent.nii.gz");
  std::string msg = input_error_message([&] { load_volume(path); });
  EXPECT_THAT(msg, HasSubstr(path));
  EXPECT_THAT(msg, HasSubstr("no such file"));
}

TEST(NiftiBadInput, TruncatedNiiSaysHowShort) {
  TempDir tmp;
  std::string path = tmp.file("cut.nii");
  export_nifti(ramp_volume(), path);
  truncate_file(path, 0.5);
  std::string msg = input_error_message([&] { load_volume(path); });
  EXPECT_THAT(msg, HasSubstr(path));
  EXPECT_THAT(msg, HasSubstr("truncated"));
  EXPECT_THAT(msg, HasSubstr(std::to_string(352 + 16 * 8 * 4 * 4)));  // the size the header needs
}

TEST(NiftiBadInput, TruncatedNiiGz) {
  TempDir tmp;
  std::string path = tmp.file("cut.nii.gz");
  Volume v = ramp_volume();
  v.dims = {64, 64, 16};  // enough data that half the gzip stream lies inside the voxels
  v.voxels.resize(v.voxel_count());
  for (std::size_t i = 0; i < v.voxels.size(); ++i) v.voxels[i] = float((i * 7919) % 1000);
  export_nifti(v, path);
  truncate_file(path, 0.5);
  std::string msg = input_error_message([&] { load_volume(path); });
  EXPECT_THAT(msg, HasSubstr(path));
  EXPECT_THAT(msg, HasSubstr("truncated or corrupt"));
}

// A small .nii.gz whose header promises a large grid: refused from the file's size before anything is read
// or allocated (deflate expands at most ~1032:1), with the sizes in the message.
TEST(NiftiBadInput, GzipTooSmallForItsHeaderIsRefusedBeforeAllocating) {
  TempDir tmp;
  const std::string path = tmp.file("promise.nii.gz");
  auto h = test::make_header(1024, 1024, 512, NIFTI_TYPE_INT16, 16);  // 1 GiB of voxels, 2 GiB as float
  gzFile gz = gzopen(path.c_str(), "wb");
  ASSERT_NE(gz, nullptr);
  gzwrite(gz, &h, sizeof h);
  const char extension[4] = {0, 0, 0, 0};
  gzwrite(gz, extension, 4);
  std::vector<std::int16_t> some(4096, 7);
  gzwrite(gz, some.data(), unsigned(some.size() * 2));
  gzclose(gz);
  std::string msg = input_error_message([&] { load_volume(path); });
  EXPECT_THAT(msg, HasSubstr(path));
  EXPECT_THAT(msg, HasSubstr(std::to_string(352ULL + 1024ULL * 1024 * 512 * 2)));
  EXPECT_THAT(msg, HasSubstr("gzip file can hold"));
}

TEST(NiftiBadInput, HeaderOnlyTooShort) {
  TempDir tmp;
  std::string path = tmp.file("short.nii");
  std::ofstream(path, std::ios::binary) << "n+1 not really";
  std::string msg = input_error_message([&] { load_volume(path); });
  EXPECT_THAT(msg, HasSubstr(path));
  EXPECT_THAT(msg, HasSubstr("cannot read a NIfTI-1 header"));
}

TEST(NiftiBadInput, GarbageIsNotNifti) {
  TempDir tmp;
  std::string path = tmp.file("garbage.nii");
  std::vector<char> junk(1000);
  for (std::size_t i = 0; i < junk.size(); ++i) junk[i] = static_cast<char>((i * 37 + 11) & 0xff);
  std::ofstream(path, std::ios::binary).write(junk.data(), static_cast<std::streamsize>(junk.size()));
  std::string msg = input_error_message([&] { load_volume(path); });
  EXPECT_THAT(msg, HasSubstr(path));
  EXPECT_THAT(msg, HasSubstr("not a NIfTI-1 file"));
}

TEST(NiftiBadInput, ZeroDimension) {
  TempDir tmp;
  auto h = test::make_header(4, 0, 2, NIFTI_TYPE_INT16, 16);
  test::write_nii(tmp.file("zero.nii"), h, std::vector<std::int16_t>(8));
  std::string msg = input_error_message([&] { load_volume(tmp.file("zero.nii")); });
  EXPECT_THAT(msg, HasSubstr("zero.nii"));
  EXPECT_THAT(msg, HasSubstr("invalid dimensions 4x0x2"));
}

TEST(NiftiBadInput, NegativeDimension) {
  TempDir tmp;
  auto h = test::make_header(4, 3, -2, NIFTI_TYPE_INT16, 16);
  test::write_nii(tmp.file("neg.nii"), h, std::vector<std::int16_t>(24));
  EXPECT_THAT(input_error_message([&] { load_volume(tmp.file("neg.nii")); }), HasSubstr("invalid dimensions 4x3x-2"));
}

TEST(NiftiBadInput, AbsurdDimensionsRefusedBeforeAllocating) {
  TempDir tmp;
  auto h = test::make_header(32767, 32767, 32767, NIFTI_TYPE_FLOAT32, 32);  // 140 TB as float; file holds none
  test::write_nii(tmp.file("huge.nii"), h, nullptr, 0);
  std::string msg = input_error_message([&] { load_volume(tmp.file("huge.nii")); });
  EXPECT_THAT(msg, HasSubstr("32767x32767x32767"));
  EXPECT_THAT(msg, HasSubstr("more than the limit"));
}

TEST(NiftiBadInput, SizeLimitFromOptions) {
  TempDir tmp;
  auto h = test::make_header(64, 64, 64, NIFTI_TYPE_UINT8, 8);
  test::write_nii(tmp.file("big.nii"), h, std::vector<std::uint8_t>(64 * 64 * 64));
  LoadOptions o;
  o.max_bytes = 1 << 20;  // 1 MiB: the float copy needs exactly 1 MiB, so it fits; 64x64x65 would not
  EXPECT_NO_THROW(load_volume(tmp.file("big.nii"), o));
  o.max_bytes = (1 << 20) - 1;
  EXPECT_THAT(input_error_message([&] { load_volume(tmp.file("big.nii"), o); }), HasSubstr("64x64x64"));
}

TEST(NiftiBadInput, UnsupportedDatatype) {
  TempDir tmp;
  auto h = test::make_header(2, 2, 1, NIFTI_TYPE_RGB24, 24);
  test::write_nii(tmp.file("rgb.nii"), h, std::vector<std::uint8_t>(12));
  std::string msg = input_error_message([&] { load_volume(tmp.file("rgb.nii")); });
  EXPECT_THAT(msg, HasSubstr("rgb.nii"));
  EXPECT_THAT(msg, HasSubstr("unsupported NIfTI datatype"));
}

TEST(NiftiBadInput, SingularGeometry) {
  TempDir tmp;
  auto h = test::make_header(2, 2, 2, NIFTI_TYPE_UINT8, 8);
  h.sform_code = 1;  // all-zero srow rows: every voxel at one point
  test::write_nii(tmp.file("flat.nii"), h, std::vector<std::uint8_t>(8));
  EXPECT_THAT(input_error_message([&] { load_volume(tmp.file("flat.nii")); }), HasSubstr("singular"));
}

TEST(NiftiBadInput, UnknownMappingAndFormat) {
  TempDir tmp;
  auto h = test::make_header(2, 2, 2, NIFTI_TYPE_UINT8, 8);
  test::write_nii(tmp.file("ok.nii"), h, std::vector<std::uint8_t>(8));
  LoadOptions o;
  o.mapping = "magic";
  EXPECT_THAT(input_error_message([&] { load_volume(tmp.file("ok.nii"), o); }), HasSubstr("unknown value mapping 'magic'"));
  std::ofstream(tmp.file("scan.mha")) << "x";
  EXPECT_THAT(input_error_message([&] { load_volume(tmp.file("scan.mha")); }), HasSubstr("unknown volume format"));
}

}  // namespace
}  // namespace fdvr
