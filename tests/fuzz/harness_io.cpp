// Volume loader harnesses: everything goes through load_volume, the entry point of every program.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <unistd.h>
#include <sstream>
#include <string>

#include <zlib.h>

#include "harnesses.h"
#include "fuzz_util.h"
#include "platform/error.h"
#include "platform/io/volume_io.h"

#if FOCUSDVR_FUZZ_HAVE_DICOM
#include <gdcmDataElement.h>
#include <gdcmFile.h>
#include <gdcmReader.h>
#include <gdcmSmartPointer.h>
#include <gdcmTag.h>
#include <gdcmVR.h>
#include <gdcmWriter.h>
#endif

namespace fdvr::fuzz {
namespace {

// Small enough that a header promising a huge grid is refused by the size check instead of exhausting
// the fuzzer's memory limit; the check itself is what is under test.
LoadOptions fuzz_load_options() {
  LoadOptions o;
  o.max_bytes = std::size_t(64) << 20;
  // GDCM takes seconds on some fuzzed files (under ASan): such a file counts as one that stops the decoder
  // (dicom_series.cpp), which keeps an input of 4 such slices well inside the fuzzer's per-input timeout.
  o.decoder_timeout_s = 4;
  return o;
}

void load_expecting_input_errors(const std::string& path) {
  try {
    Volume v = load_volume(path, fuzz_load_options());
    // What a loaded volume promises every consumer: the grid matches the voxels and no value is NaN/Inf.
    if (v.voxels.size() != v.voxel_count()) std::abort();
    for (float x : v.voxels)
      if (!std::isfinite(x)) std::abort();
  } catch (const InputError& e) {
    note_rejected(e.what());
  }
}

}  // namespace

void nifti(const std::uint8_t* data, std::size_t size) {
  load_expecting_input_errors(write_scratch_file("input.nii", data, size));
}

// The input is the decompressed content: gzip it here so the fuzzer mutates the header and voxels, not
// the deflate stream (which zlib rejects almost always). The first byte chooses a cut of the compressed
// file, which is how a copy interrupted mid-transfer looks.
void nifti_gz(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return;
  unsigned cut = data[0];
  ++data, --size;
  std::string path = scratch_dir() + "/input.nii.gz";
  gzFile gz = gzopen(path.c_str(), "wb1");
  if (!gz) std::abort();
  if (size > 0) gzwrite(gz, data, static_cast<unsigned>(size));
  gzclose(gz);
  if (cut >= 0xf0) {  // keep (cut - 0xef) / 17 of the file
    FILE* f = std::fopen(path.c_str(), "rb+");
    std::fseek(f, 0, SEEK_END);
    long length = std::ftell(f);
    std::fclose(f);
    if (truncate(path.c_str(), length * long(cut - 0xef) / 17) != 0) std::abort();
  }
  load_expecting_input_errors(path);
}

#if FOCUSDVR_FUZZ_HAVE_DICOM
namespace {

void replace_string(gdcm::DataSet& ds, std::uint16_t group, std::uint16_t element, gdcm::VR vr, std::string value) {
  if (value.size() % 2) value += ' ';  // DICOM values have even length
  gdcm::DataElement de(gdcm::Tag(group, element));
  de.SetVR(vr);
  de.SetByteValue(value.data(), static_cast<std::uint32_t>(value.size()));
  ds.Replace(de);
}

std::string ds_triplet(double x, double y, double z) {
  char buf[96];  // %.10g: DS values hold at most 16 characters; absurd magnitudes still fit
  std::snprintf(buf, sizeof buf, "%.10g\\%.10g\\%.10g", x, y, z);
  return buf;
}

}  // namespace

// Input: a 16-byte control block, then one DICOM file. The file is replicated into a series of 1 to 4
// slices whose positions, spacing, tilt, orientation and rescale come from the control block, so the
// fuzzer explores sorting, uneven gaps, duplicate positions, gantry tilt (in-plane shifts) and odd
// rescales with a file GDCM can read. The file is first loaded alone, unchanged; only a file the loader
// accepts is replicated.
//   byte 0      slice count - 1 (mod 4)
//   bytes 1-3   int8 step between slices along x, y, z (quarter mm)
//   bytes 4-7   int8 extra offset along z per slice (tenth mm): uneven gaps, duplicates, reversals
//   byte 8      flags: 1 slope from byte 9, 2 intercept from byte 10, 4 orientation tilted by byte 11,
//               8 a non-DICOM file beside the slices, 16 the last slice in another series
//   bytes 9-11  slope (byte-128)/16, intercept byte*8-1024, tilt angle byte*360/256 degrees
//   byte 8 also: 32 keep the file's own ImagePositionPatient (so its text is fuzzed too)
//   byte 12     scale of the steps and offsets: times 2^(byte % 64), up to absurd distances
//   bytes 13-15 unused (room for the fuzzer)
void dicom_series(const std::uint8_t* data, std::size_t size) {
  ByteReader in(data, size);
  std::string control = in.take_bytes(16);
  control.resize(16, '\0');
  auto u8 = [&](int i) { return static_cast<std::uint8_t>(control[i]); };
  auto s8 = [&](int i) { return static_cast<std::int8_t>(control[i]); };
  std::string folder = fresh_scratch_subdir("series");
  std::string file(reinterpret_cast<const char*>(in.rest()), in.remaining());

  // First the file alone, through the loader: that is the real path for any file. Only a file the loader
  // accepted is replicated: the harness's own full GDCM read would otherwise trip over what the loader
  // rightly refuses (GDCM asserts on truncated meta headers, allocates what a corrupt length claims).
  std::string raw = write_scratch_file("series/raw.dcm", file.data(), file.size());
  try {
    load_volume(folder, fuzz_load_options());
  } catch (const InputError& e) {
    note_rejected(e.what());
    return;
  }
  std::remove(raw.c_str());
  gdcm::Reader reader;
  std::istringstream stream(file);
  reader.SetStream(stream);
  if (!reader.Read()) return;
  const int slices = 1 + u8(0) % 4;
  const std::uint8_t flags = u8(8);
  for (int k = 0; k < slices; ++k) {
    // gdcm::File is reference counted: the writer takes a reference, so the copy must live on the heap.
    gdcm::SmartPointer<gdcm::File> copy = new gdcm::File(reader.GetFile());
    gdcm::DataSet& ds = copy->GetDataSet();
    const double scale = std::ldexp(1.0, u8(12) % 64);
    double x = 0.25 * s8(1) * k * scale, y = 0.25 * s8(2) * k * scale;
    double z = (0.25 * s8(3) * k + 0.1 * s8(4 + k)) * scale;
    if (!(flags & 32)) replace_string(ds, 0x0020, 0x0032, gdcm::VR::DS, ds_triplet(x, y, z));
    if (flags & 4) {
      double a = u8(11) * 2.0 * M_PI / 256.0;
      replace_string(ds, 0x0020, 0x0037, gdcm::VR::DS,
                     ds_triplet(1, 0, 0) + "\\" + ds_triplet(0, std::cos(a), std::sin(a)));
    }
    if (flags & 1) replace_string(ds, 0x0028, 0x1053, gdcm::VR::DS, std::to_string((u8(9) - 128) / 16.0));
    if (flags & 2) replace_string(ds, 0x0028, 0x1052, gdcm::VR::DS, std::to_string(u8(10) * 8.0 - 1024.0));
    if ((flags & 16) && k == slices - 1 && slices > 1)
      replace_string(ds, 0x0020, 0x000e, gdcm::VR::UI, "1.2.826.0.1.3680043.2.1125.99");
    gdcm::Writer writer;
    std::string name = folder + "/slice" + std::to_string(k) + ".dcm";
    writer.SetFileName(name.c_str());
    writer.SetFile(*copy);
    writer.SetCheckFileMetaInformation(false);  // keep the (fuzzed) meta header as it is
    if (!writer.Write()) std::remove(name.c_str());
  }
  if (flags & 8) write_scratch_file("series/README.txt", "not dicom\n", 10);
  load_expecting_input_errors(folder);
}
#endif

}  // namespace fdvr::fuzz
