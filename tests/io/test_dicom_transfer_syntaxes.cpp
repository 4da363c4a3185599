// Compressed transfer syntaxes: three consecutive slices of the shared series recompressed by GDCM's gdcmconv (RLE,
// JPEG lossless, JPEG-LS lossless, JPEG 2000 lossless), loaded by our loader, give exactly the voxels of the same
// three slices uncompressed. The transfer syntax each file really has is checked first (gdcmconv must have
// compressed it).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "platform/io/volume_io.h"
#include "test_dicom_util.h"
#include "test_io_util.h"

namespace fdvr {
namespace {

namespace fs = std::filesystem;

struct Syntax {
  const char* option;  // gdcmconv's
  const char* uid;
  const char* name;
};

void PrintTo(const Syntax& s, std::ostream* os) { *os << s.name; }

class CompressedSeries : public ::testing::TestWithParam<Syntax> {};

std::string gdcmconv() {
  for (const char* p : {"/usr/bin/gdcmconv", "/usr/local/bin/gdcmconv"})
    if (::access(p, X_OK) == 0) return p;
  return {};
}

// TransferSyntaxUID (0002,0010) from the file meta header (explicit VR little endian by definition).
std::string meta_transfer_syntax(const std::string& file) {
  std::ifstream f(file, std::ios::binary);
  std::string head(4096, '\0');
  f.read(&head[0], std::streamsize(head.size()));
  const std::string tag("\x02\x00\x10\x00UI", 6);
  const auto at = head.find(tag);
  if (at == std::string::npos) return {};
  const std::size_t len = std::size_t(static_cast<unsigned char>(head[at + 6])) |
                          std::size_t(static_cast<unsigned char>(head[at + 7])) << 8;
  std::string uid = head.substr(at + 8, len);
  while (!uid.empty() && (uid.back() == '\0' || uid.back() == ' ')) uid.pop_back();
  return uid;
}

TEST_P(CompressedSeries, DecodesToTheSameVoxelsAsUncompressed) {
  const auto files = test::series_files();
  if (files.size() != 28) GTEST_SKIP() << "shared DICOM series absent";
  if (gdcmconv().empty()) GTEST_SKIP() << "gdcmconv not installed (Debian package libgdcm-tools)";
  test::TempDir tmp;
  fs::create_directories(tmp.file("plain"));
  fs::create_directories(tmp.file("packed"));
  for (int i = 10; i < 13; ++i) {
    const std::string name = std::to_string(i) + ".dcm";
    fs::copy_file(files[std::size_t(i)], tmp.file("plain/" + name));
    const std::string cmd = gdcmconv() + " " + GetParam().option + " " + files[std::size_t(i)] + " " +
                            tmp.file("packed/" + name);
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    EXPECT_EQ(meta_transfer_syntax(tmp.file("packed/" + name)), GetParam().uid) << GetParam().name;
    EXPECT_LT(fs::file_size(tmp.file("packed/" + name)), fs::file_size(files[std::size_t(i)]));  // really packed
  }
  const Volume plain = load_volume(tmp.file("plain"));
  const Volume packed = load_volume(tmp.file("packed"));
  ASSERT_EQ(packed.voxel_count(), plain.voxel_count());
  EXPECT_TRUE(packed.voxels == plain.voxels) << GetParam().name;
  // A lone compressed file too.
  EXPECT_TRUE(load_volume(tmp.file("packed/11.dcm")).voxels == load_volume(tmp.file("plain/11.dcm")).voxels);
}

INSTANTIATE_TEST_SUITE_P(Dicom, CompressedSeries,
                         ::testing::Values(Syntax{"--rle", "1.2.840.10008.1.2.5", "RLE"},
                                           Syntax{"--jpeg", "1.2.840.10008.1.2.4.70", "JPEG lossless SV1"},
                                           Syntax{"--jpegls", "1.2.840.10008.1.2.4.80", "JPEG-LS lossless"},
                                           Syntax{"--j2k", "1.2.840.10008.1.2.4.90", "JPEG 2000 lossless"}),
                         [](const auto& info) {
                           std::string n = info.param.option + 2;
                           return n;
                         });

}  // namespace
}  // namespace fdvr
