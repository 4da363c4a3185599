#include "test_dicom_util.h"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <gtest/gtest.h>
#include <sstream>

#include <gdcmAttribute.h>
#include <gdcmImageReader.h>
#include <gdcmReader.h>
#include <gdcmWriter.h>

#include "test_io_util.h"

namespace fdvr::test {
namespace fs = std::filesystem;

std::vector<std::string> series_files() {
  std::vector<std::string> files;
  std::error_code ec;
  for (fs::directory_iterator it(dicom_series_dir(), ec), end; !ec && it != end; it.increment(ec))
    if (it->path().extension() == ".dcm") files.push_back(it->path().string());
  std::sort(files.begin(), files.end());
  return files;
}

void copy_series(const std::string& dir, const std::vector<std::string>& new_names) {
  auto files = series_files();
  ASSERT_EQ(files.size(), new_names.size());
  for (std::size_t i = 0; i < files.size(); ++i) {
    fs::copy_file(files[i], fs::path(dir) / new_names[i]);
    fs::permissions(fs::path(dir) / new_names[i], fs::perms::owner_write, fs::perm_options::add);
  }
}

namespace {

template <typename Edit>
void rewrite(const std::string& file, Edit edit) {
  gdcm::Reader reader;
  reader.SetFileName(file.c_str());
  ASSERT_TRUE(reader.Read()) << file;
  edit(reader.GetFile().GetDataSet());
  gdcm::Writer writer;
  writer.SetFile(reader.GetFile());
  writer.SetFileName(file.c_str());
  ASSERT_TRUE(writer.Write()) << file;
}

void put_string(gdcm::DataSet& ds, const gdcm::Tag& tag, const gdcm::VR& vr, std::string value, char pad) {
  if (value.size() % 2) value.push_back(pad);
  gdcm::DataElement de(tag);
  de.SetVR(vr);
  de.SetByteValue(value.c_str(), static_cast<uint32_t>(value.size()));
  ds.Replace(de);
}

std::vector<double> numbers(const std::string& s) {
  std::vector<double> out;
  std::stringstream ss(s);
  std::string part;
  while (std::getline(ss, part, '\\')) out.push_back(std::stod(part));
  return out;
}

}  // namespace

void set_series_uid(const std::string& file, const std::string& uid) {
  rewrite(file, [&](gdcm::DataSet& ds) { put_string(ds, gdcm::Tag(0x0020, 0x000e), gdcm::VR::UI, uid, '\0'); });
}

void set_modality(const std::string& file, const std::string& modality) {
  rewrite(file, [&](gdcm::DataSet& ds) { put_string(ds, gdcm::Tag(0x0008, 0x0060), gdcm::VR::CS, modality, ' '); });
}

void shorten_pixel_data(const std::string& file, std::size_t bytes) {
  rewrite(file, [&](gdcm::DataSet& ds) {
    gdcm::DataElement de = ds.GetDataElement(gdcm::Tag(0x7fe0, 0x0010));
    const gdcm::ByteValue* bv = de.GetByteValue();
    ASSERT_TRUE(bv != nullptr && bv->GetLength() >= bytes);
    std::string kept(bv->GetPointer(), bytes);
    de.SetByteValue(kept.data(), static_cast<uint32_t>(kept.size()));
    ds.Replace(de);
  });
}

void set_patient(const std::string& file, const std::string& name, const std::string& id, const std::string& date) {
  rewrite(file, [&](gdcm::DataSet& ds) {
    put_string(ds, gdcm::Tag(0x0010, 0x0010), gdcm::VR::PN, name, ' ');
    put_string(ds, gdcm::Tag(0x0010, 0x0020), gdcm::VR::LO, id, ' ');
    put_string(ds, gdcm::Tag(0x0008, 0x0020), gdcm::VR::DA, date, ' ');
  });
}

void set_orientation(const std::string& file, const std::string& iop) {
  rewrite(file, [&](gdcm::DataSet& ds) { put_string(ds, gdcm::Tag(0x0020, 0x0037), gdcm::VR::DS, iop, ' '); });
}

void shrink_to(const std::string& file, int cols, int rows) {
  rewrite(file, [&](gdcm::DataSet& ds) {
    gdcm::Attribute<0x0028, 0x0010> r{static_cast<unsigned short>(rows)};
    gdcm::Attribute<0x0028, 0x0011> c{static_cast<unsigned short>(cols)};
    ds.Replace(r.GetAsDataElement());
    ds.Replace(c.GetAsDataElement());
    const gdcm::DataElement& pixels = ds.GetDataElement(gdcm::Tag(0x7fe0, 0x0010));
    const gdcm::ByteValue* bv = pixels.GetByteValue();
    std::vector<char> cut(bv->GetPointer(), bv->GetPointer() + std::size_t(cols) * rows * 2);
    gdcm::DataElement de(gdcm::Tag(0x7fe0, 0x0010));
    de.SetVR(gdcm::VR::OW);
    de.SetByteValue(cut.data(), static_cast<uint32_t>(cut.size()));
    ds.Replace(de);
  });
}

std::string read_tag_string(const std::string& file, unsigned short group, unsigned short element) {
  gdcm::Reader reader;
  reader.SetFileName(file.c_str());
  if (!reader.Read()) return "";
  const gdcm::DataSet& ds = reader.GetFile().GetDataSet();
  gdcm::Tag tag(group, element);
  if (!ds.FindDataElement(tag) || !ds.GetDataElement(tag).GetByteValue()) return "";
  const gdcm::ByteValue* bv = ds.GetDataElement(tag).GetByteValue();
  std::string s(bv->GetPointer(), bv->GetLength());
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.pop_back();
  return s;
}

TestSlice read_slice(const std::string& file) {
  TestSlice s;
  auto ipp = numbers(read_tag_string(file, 0x0020, 0x0032));
  auto iop = numbers(read_tag_string(file, 0x0020, 0x0037));
  auto ps = numbers(read_tag_string(file, 0x0028, 0x0030));
  double slope = std::stod(read_tag_string(file, 0x0028, 0x1053));
  double intercept = std::stod(read_tag_string(file, 0x0028, 0x1052));
  for (int a = 0; a < 3; ++a) s.position[a] = ipp[a], s.row_dir[a] = iop[a], s.col_dir[a] = iop[a + 3];
  s.spacing[0] = ps[0], s.spacing[1] = ps[1];
  gdcm::ImageReader reader;
  reader.SetFileName(file.c_str());
  EXPECT_TRUE(reader.Read());
  const gdcm::Image& image = reader.GetImage();
  s.cols = int(image.GetDimensions()[0]);
  s.rows = int(image.GetDimensions()[1]);
  EXPECT_EQ(image.GetPixelFormat().GetScalarType(), gdcm::PixelFormat::INT16);
  std::vector<int16_t> raw(image.GetBufferLength() / 2);
  image.GetBuffer(reinterpret_cast<char*>(raw.data()));
  s.hu.resize(raw.size());
  for (std::size_t i = 0; i < raw.size(); ++i) s.hu[i] = float(slope * raw[i] + intercept);
  return s;
}

}  // namespace fdvr::test
