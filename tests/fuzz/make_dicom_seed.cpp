// Builds seed inputs for the dicom_series harness from one real slice: the slice cropped to a small square
// around its centre (so each fuzz run decodes and resamples a few thousand pixels, not a quarter million),
// behind the harness's 16-byte control blocks for a few series shapes (see harness_io.cpp).
//   make_dicom_seed SLICE.dcm OUT_FOLDER [SIZE]
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gdcmAttribute.h>
#include <gdcmDataElement.h>
#include <gdcmReader.h>
#include <gdcmWriter.h>

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s SLICE.dcm OUT_FOLDER [SIZE]\n", argv[0]);
    return 2;
  }
  const unsigned size = argc > 3 ? unsigned(std::atoi(argv[3])) : 24;
  gdcm::Reader reader;
  reader.SetFileName(argv[1]);
  if (!reader.Read()) {
    std::fprintf(stderr, "%s: GDCM cannot read it\n", argv[1]);
    return 1;
  }
  gdcm::DataSet& ds = reader.GetFile().GetDataSet();
  gdcm::Attribute<0x0028, 0x0010> rows;
  gdcm::Attribute<0x0028, 0x0011> cols;
  gdcm::Attribute<0x0028, 0x0100> bits;
  rows.SetFromDataSet(ds);
  cols.SetFromDataSet(ds);
  bits.SetFromDataSet(ds);
  const gdcm::Tag pixel_tag(0x7fe0, 0x0010);
  const gdcm::ByteValue* pixels = ds.GetDataElement(pixel_tag).GetByteValue();
  const unsigned bpp = bits.GetValue() / 8;
  if (!pixels || bpp == 0 || rows.GetValue() < size || cols.GetValue() < size ||
      pixels->GetLength() < unsigned(rows.GetValue()) * cols.GetValue() * bpp) {
    std::fprintf(stderr, "%s: needs uncompressed pixel data of at least %ux%u\n", argv[1], size, size);
    return 1;
  }
  std::vector<char> crop(size * size * bpp);
  const unsigned r0 = (rows.GetValue() - size) / 2, c0 = (cols.GetValue() - size) / 2;
  for (unsigned r = 0; r < size; ++r)
    for (unsigned c = 0; c < size * bpp; ++c)
      crop[(r * size) * bpp + c] = pixels->GetPointer()[((r0 + r) * cols.GetValue() + c0) * bpp + c];
  rows.SetValue(static_cast<unsigned short>(size));
  cols.SetValue(static_cast<unsigned short>(size));
  ds.Replace(rows.GetAsDataElement());
  ds.Replace(cols.GetAsDataElement());
  gdcm::DataElement pixel_element = ds.GetDataElement(pixel_tag);
  pixel_element.SetByteValue(crop.data(), static_cast<std::uint32_t>(crop.size()));
  ds.Replace(pixel_element);
  gdcm::Writer writer;
  std::ostringstream out;
  writer.SetStream(out);
  writer.SetFile(reader.GetFile());
  if (!writer.Write()) {
    std::fprintf(stderr, "cannot write the cropped slice\n");
    return 1;
  }
  const std::string slice = out.str();
  // Control blocks: count-1, step x y z (1/4 mm), z jitter x4 (1/10 mm), flags, slope, intercept, tilt, pad.
  const std::vector<std::vector<unsigned char>> shapes = {
      {0, 0, 0, 4, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0},                 // one slice
      {2, 0, 0, 4, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0},                 // three even slices, 1 mm
      {3, 0, 0, 8, 0, 0, 20, 0, 3, 144, 128, 0, 0, 0, 0, 0},            // four, uneven gaps, rescale
      {3, 0, 2, 8, 0, 0, 0, 0, 4, 0, 0, 13, 0, 0, 0, 0},                // four, gantry tilt (sheared)
      {1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0},                 // two at the same position
  };
  for (std::size_t i = 0; i < shapes.size(); ++i) {
    std::string path = std::string(argv[2]) + "/seed" + std::to_string(i) + ".bin";
    std::ofstream f(path, std::ios::binary);
    f.write(reinterpret_cast<const char*>(shapes[i].data()), 16);
    f.write(slice.data(), static_cast<std::streamsize>(slice.size()));
    if (!f) return 1;
  }
  std::printf("%zu seeds of %zu bytes in %s\n", shapes.size(), slice.size() + 16, argv[2]);
  return 0;
}
