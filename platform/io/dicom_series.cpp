// DICOM series folders through GDCM: gdcm::Scanner reads the few tags needed to sort files into series and
// check them (cheap, no pixel data), then gdcm::ImageReader decodes each slice of the chosen series.
// Slice order and geometry come from ImagePositionPatient / ImageOrientationPatient only, never from file
// names or InstanceNumber; the stack is then made an even grid by dicom_resample.
//
// GDCM runs in a child process (platform/os/isolated_child.h). Fuzzing showed that Debian's GDCM, built with
// assert() on, aborts the whole program on some malformed files, and allocates whatever a corrupt element
// length claims. So both GDCM passes happen in a forked child that streams back the tag values and the
// decoded slices; everything else (series choice, checks, geometry, resampling) runs here on those values.
// A file that kills the scan is skipped with a warning naming it and the scan goes on after it; a slice of the
// chosen series that kills the decoder refuses the series (a missing slice would change the anatomy).
#include "platform/error.h"
#include "platform/io/loaders.h"

#if FOCUSDVR_HAVE_DICOM

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <spdlog/spdlog.h>

#include <gdcmImage.h>
#include <gdcmImageReader.h>
#include <gdcmReader.h>
#include <gdcmSequenceOfItems.h>
#include <gdcmScanner.h>
#include <gdcmTag.h>
#include <gdcmTrace.h>

#include "platform/io/dicom_resample.h"
#include "platform/io/value_mapping.h"
#include "platform/os/isolated_child.h"

namespace fdvr {
namespace {

const gdcm::Tag kSeriesUid(0x0020, 0x000e);
const gdcm::Tag kModality(0x0008, 0x0060);
const gdcm::Tag kRows(0x0028, 0x0010);
const gdcm::Tag kCols(0x0028, 0x0011);
const gdcm::Tag kPixelSpacing(0x0028, 0x0030);
const gdcm::Tag kPosition(0x0020, 0x0032);
const gdcm::Tag kOrientation(0x0020, 0x0037);
const gdcm::Tag kSlope(0x0028, 0x1053);
const gdcm::Tag kIntercept(0x0028, 0x1052);
const gdcm::Tag kThickness(0x0018, 0x0050);
const gdcm::Tag kSeriesDescription(0x0008, 0x103e);
const gdcm::Tag kSeriesNumber(0x0020, 0x0011);
const gdcm::Tag kImageType(0x0008, 0x0008);
const gdcm::Tag kNumberOfFrames(0x0028, 0x0008);
// The tags the scan reads, in the order the child sends their values; the identity tags only on request.
const gdcm::Tag kScanTags[] = {kSeriesUid, kModality, kRows, kCols, kPixelSpacing, kPosition, kOrientation,
                               kSlope, kIntercept, kThickness, kSeriesDescription, kSeriesNumber, kImageType,
                               kNumberOfFrames};
// Enhanced CT/MR multi-frame objects: the functional groups that place and scale each frame.
const gdcm::Tag kSharedGroups(0x5200, 0x9229);
const gdcm::Tag kPerFrameGroups(0x5200, 0x9230);
const gdcm::Tag kPlanePositionSeq(0x0020, 0x9113);
const gdcm::Tag kPlaneOrientationSeq(0x0020, 0x9116);
const gdcm::Tag kPixelMeasuresSeq(0x0028, 0x9110);
const gdcm::Tag kValueTransformSeq(0x0028, 0x9145);
constexpr std::size_t kScanTagCount = sizeof(kScanTags) / sizeof(kScanTags[0]);
const gdcm::Tag kIdentityTags[] = {gdcm::Tag(0x0010, 0x0010), gdcm::Tag(0x0010, 0x0020), gdcm::Tag(0x0008, 0x0020)};
constexpr std::size_t kIdentityTagCount = sizeof(kIdentityTags) / sizeof(kIdentityTags[0]);
// A folder whose files crash GDCM this often is refused rather than restarting the scan once per file.
constexpr int kMaxDecoderCrashes = 16;

std::string trimmed(const char* s) {
  std::string t = s ? s : "";
  while (!t.empty() && (t.back() == ' ' || t.back() == '\0')) t.pop_back();
  while (!t.empty() && t.front() == ' ') t.erase(t.begin());
  return t;
}

// A decimal-string (DS) value with backslash-separated parts; empty when missing or not numbers.
std::vector<double> numbers(const char* s) {
  std::vector<double> out;
  std::string text = trimmed(s);
  std::stringstream ss(text);
  std::string part;
  while (std::getline(ss, part, '\\')) {
    char* end = nullptr;
    double x = std::strtod(part.c_str(), &end);
    if (end == part.c_str() || !std::isfinite(x)) return {};
    out.push_back(x);
  }
  return out;
}

std::string name_of(const std::string& file) { return std::filesystem::path(file).filename().string(); }

std::string join_names(const std::vector<std::string>& files, std::size_t max_listed = 8) {
  std::string out;
  for (std::size_t i = 0; i < files.size() && i < max_listed; ++i) out += (i ? ", " : "") + name_of(files[i]);
  if (files.size() > max_listed) out += ", ... (" + std::to_string(files.size()) + " in all)";
  return out;
}

// The per-file facts the scanner found; a file is an image slice only when all of them are present.
struct SliceHeader {
  std::string file, uid, modality, description, number;
  int frame = -1;       // the frame of a multi-frame object this slice is; -1: a classic one-slice file
  int frames = 1;       // NumberOfFrames of the file
  bool mosaic = false;  // ImageType says MOSAIC (Siemens: several slices tiled in one image)
  std::vector<std::string> identity;  // PatientName, PatientID, StudyDate when asked for
  int rows = 0, cols = 0;
  std::vector<double> spacing, position, orientation;
  double slope = 1.0, intercept = 0.0, thickness = 0.0;
};

// The scanned tag values of one file (kScanTags order; empty when absent).
using TagValues = std::vector<std::string>;

bool read_header(const std::string& f, const TagValues& v, SliceHeader& h) {
  h.file = f;
  h.uid = trimmed(v[0].c_str());
  h.modality = trimmed(v[1].c_str());
  h.rows = std::atoi(trimmed(v[2].c_str()).c_str());
  h.cols = std::atoi(trimmed(v[3].c_str()).c_str());
  h.spacing = numbers(v[4].c_str());
  h.position = numbers(v[5].c_str());
  h.orientation = numbers(v[6].c_str());
  auto slope = numbers(v[7].c_str()), intercept = numbers(v[8].c_str());
  auto thickness = numbers(v[9].c_str());
  if (!slope.empty()) h.slope = slope[0];
  if (!intercept.empty()) h.intercept = intercept[0];
  if (!thickness.empty()) h.thickness = thickness[0];
  h.description = trimmed(v[10].c_str());
  h.number = trimmed(v[11].c_str());
  h.mosaic = trimmed(v[12].c_str()).find("MOSAIC") != std::string::npos;
  h.frames = std::max(1, std::atoi(trimmed(v[13].c_str()).c_str()));
  for (std::size_t i = kScanTagCount; i < v.size(); ++i) h.identity.push_back(trimmed(v[i].c_str()));
  return !h.uid.empty() && h.rows > 0 && h.cols > 0 && h.spacing.size() == 2 && h.position.size() == 3 &&
         h.orientation.size() == 6;
}

// "DOE JOHN, ID 12345, study 2024-03-01" from PatientName (components split by ^), PatientID, StudyDate.
std::string identity_label(const std::vector<std::string>& id) {
  auto at = [&](std::size_t i) { return i < id.size() ? id[i] : std::string(); };
  std::string name = at(0);
  for (char& c : name)
    if (c == '^') c = ' ';
  while (!name.empty() && name.back() == ' ') name.pop_back();
  std::string date = at(2);
  if (date.size() == 8) date = date.substr(0, 4) + "-" + date.substr(4, 2) + "-" + date.substr(6, 2);
  std::string out = name.empty() ? "(no name)" : name;
  if (!at(1).empty()) out += ", ID " + at(1);
  if (!date.empty()) out += ", study " + date;
  // Only printable characters reach the screen (a hostile header must not draw control codes on the HUD).
  for (char& c : out)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  return out;
}

std::string fmt_values(const std::vector<double>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? "\\" : "") + std::to_string(v[i]);
  return s;
}

bool close(const std::vector<double>& a, const std::vector<double>& b, double tol) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::fabs(a[i] - b[i]) > tol) return false;
  return true;
}

// Every slice must share the first one's raster and orientation, or the stack is not one volume.
void check_consistent(const std::vector<SliceHeader>& series, const std::string& folder) {
  const SliceHeader& first = series.front();
  for (const SliceHeader& h : series) {
    auto differs = [&](const std::string& what, const std::string& a, const std::string& b) {
      throw InputError(folder + ": slice " + name_of(h.file) + " has " + what + " " + b + " but " +
                       name_of(first.file) + " has " + a + "; a series must share one raster and orientation");
    };
    if (h.rows != first.rows || h.cols != first.cols)
      differs("size (columns x rows)", std::to_string(first.cols) + "x" + std::to_string(first.rows),
              std::to_string(h.cols) + "x" + std::to_string(h.rows));
    if (!close(h.spacing, first.spacing, 1e-4 * std::max(1.0, first.spacing[0])))
      differs("PixelSpacing", fmt_values(first.spacing), fmt_values(h.spacing));
    if (!close(h.orientation, first.orientation, 1e-4))
      differs("ImageOrientationPatient", fmt_values(first.orientation), fmt_values(h.orientation));
  }
}

template <typename T>
void to_float(const char* buffer, std::size_t n, double slope, double intercept, std::vector<float>& out) {
  out.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    T x;
    std::memcpy(&x, buffer + i * sizeof(T), sizeof(T));
    out[i] = static_cast<float>(slope * static_cast<double>(x) + intercept);
  }
}

// One file decoded (all its frames): the decoder child keeps the last one, so the frames of a multi-frame object
// are decoded once, not once per frame.
struct DecodedFile {
  std::string file;
  std::vector<char> buffer;
  gdcm::PixelFormat pf;
  unsigned dims[3] = {0, 0, 1};
};

const DecodedFile& decode_file(const SliceHeader& h) {
  static DecodedFile last;  // the decoder child is single-threaded
  if (last.file == h.file) return last;
  last = DecodedFile();
  gdcm::ImageReader reader;
  reader.SetFileName(h.file.c_str());
  // GDCM reads a file cut short inside its pixel data without failing: it warns "Incomplete Pixel Data" and
  // GetBuffer then returns the declared length, the missing part made up. Its warnings are caught here (this runs
  // in the decoder child, alone) so that such a slice refuses the series instead of being silently filled.
  // Its errors too: for an Enhanced multi-frame object GDCM reports that it cannot compute a z spacing, which this
  // loader does not use (the frames are placed from their functional groups).
  std::ostringstream warnings, errors;
  gdcm::Trace::SetWarningStream(warnings);
  gdcm::Trace::SetErrorStream(errors);
  const bool read = reader.Read();
  gdcm::Trace::SetWarningStream(std::cerr);
  gdcm::Trace::SetErrorStream(std::cerr);
  if (!read) throw InputError(h.file + ": GDCM cannot decode the image (corrupt or unsupported encoding)");
  if (warnings.str().find("Incomplete Pixel Data") != std::string::npos)
    throw InputError(h.file + ": truncated slice: the file ends inside its pixel data (shorter than " +
                     std::to_string(h.cols) + "x" + std::to_string(h.rows) + " pixels); the series is refused");
  const gdcm::Image& image = reader.GetImage();
  const unsigned int* dims = image.GetDimensions();
  const unsigned frames = image.GetNumberOfDimensions() == 3 ? dims[2] : 1;
  if (h.frame < 0 && frames > 1)
    throw InputError(h.file + ": a multi-frame image (" + std::to_string(frames) + " frames) without per-frame "
                     "positions (no Enhanced CT/MR functional groups): it cannot be placed in patient space");
  if (h.frame >= 0 && int(frames) != h.frames)
    throw InputError(h.file + ": the pixel data holds " + std::to_string(frames) + " frames but NumberOfFrames is " +
                     std::to_string(h.frames));
  if (int(dims[0]) != h.cols || int(dims[1]) != h.rows)
    throw InputError(h.file + ": pixel data is " + std::to_string(dims[0]) + "x" + std::to_string(dims[1]) +
                     " but the header says " + std::to_string(h.cols) + "x" + std::to_string(h.rows));
  const gdcm::PixelFormat& pf = image.GetPixelFormat();
  if (pf.GetSamplesPerPixel() != 1)
    throw InputError(h.file + ": colour images are not supported (" + std::to_string(pf.GetSamplesPerPixel()) +
                     " samples per pixel)");
  const std::size_t n = static_cast<std::size_t>(h.cols) * h.rows * frames;
  // Pixel data whose own length is shorter than the raster (GDCM's raw codec then pads the buffer).
  if (const gdcm::ByteValue* bv = image.GetDataElement().GetByteValue()) {
    const std::size_t need_bytes = n * ((pf.GetBitsAllocated() + 7) / 8);
    if (bv->GetLength() < need_bytes)
      throw InputError(h.file + ": short slice: its pixel data holds " + std::to_string(bv->GetLength()) +
                       " bytes, but " + std::to_string(h.cols) + "x" + std::to_string(h.rows) +
                       (frames > 1 ? "x" + std::to_string(frames) : std::string()) + " pixels of " +
                       std::to_string(pf.GetBitsAllocated()) + " bits need " + std::to_string(need_bytes) +
                       "; the series is refused");
  }
  last.buffer.resize(image.GetBufferLength());
  if (!image.GetBuffer(last.buffer.data())) throw InputError(h.file + ": cannot decode the pixel data");
  last.pf = pf;
  last.dims[0] = dims[0], last.dims[1] = dims[1], last.dims[2] = frames;
  last.file = h.file;
  return last;
}

// Decodes one slice (any transfer syntax GDCM supports; one frame of a multi-frame object) and maps it to values.
std::vector<float> read_pixels(const SliceHeader& h, const ValueMapping& m) {
  const DecodedFile& d = decode_file(h);
  const std::size_t n = static_cast<std::size_t>(h.cols) * h.rows;
  const std::size_t frame = h.frame < 0 ? 0 : std::size_t(h.frame);
  auto need = [&](std::size_t bytes) {
    if (d.buffer.size() < (frame + 1) * n * bytes)
      throw InputError(h.file + ": pixel data is shorter than " + std::to_string(h.cols) + "x" +
                       std::to_string(h.rows) + " pixels (truncated file?)");
    return d.buffer.data() + frame * n * bytes;
  };
  std::vector<float> out;
  switch (d.pf.GetScalarType()) {
    case gdcm::PixelFormat::UINT8: to_float<std::uint8_t>(need(1), n, m.slope, m.intercept, out); break;
    case gdcm::PixelFormat::INT8: to_float<std::int8_t>(need(1), n, m.slope, m.intercept, out); break;
    case gdcm::PixelFormat::UINT12:
    case gdcm::PixelFormat::UINT16: to_float<std::uint16_t>(need(2), n, m.slope, m.intercept, out); break;
    case gdcm::PixelFormat::INT12:
    case gdcm::PixelFormat::INT16: to_float<std::int16_t>(need(2), n, m.slope, m.intercept, out); break;
    case gdcm::PixelFormat::UINT32: to_float<std::uint32_t>(need(4), n, m.slope, m.intercept, out); break;
    case gdcm::PixelFormat::INT32: to_float<std::int32_t>(need(4), n, m.slope, m.intercept, out); break;
    case gdcm::PixelFormat::FLOAT32: to_float<float>(need(4), n, m.slope, m.intercept, out); break;
    case gdcm::PixelFormat::FLOAT64: to_float<double>(need(8), n, m.slope, m.intercept, out); break;
    default:
      throw InputError(h.file + ": unsupported pixel format " + std::string(d.pf.GetScalarTypeAsString()));
  }
  return out;
}

// ---- Enhanced multi-frame: the frames' geometry from the functional groups (in the scan child) ----

std::string element_text(const gdcm::DataSet& ds, const gdcm::Tag& t) {
  if (!ds.FindDataElement(t)) return {};
  const gdcm::ByteValue* bv = ds.GetDataElement(t).GetByteValue();
  return bv ? std::string(bv->GetPointer(), bv->GetLength()) : std::string();
}

// The value `tag` in the first item of the sequence `seq` of `ds`; "" when absent.
std::string group_value(const gdcm::DataSet& ds, const gdcm::Tag& seq, const gdcm::Tag& tag) {
  if (!ds.FindDataElement(seq)) return {};
  gdcm::SmartPointer<gdcm::SequenceOfItems> sq = ds.GetDataElement(seq).GetValueAsSQ();
  if (!sq || sq->GetNumberOfItems() < 1) return {};
  return element_text(sq->GetItem(1).GetNestedDataSet(), tag);
}

// Per frame, the scan values (kScanTags order) with the frame's position, orientation, spacing, thickness and
// rescale from its per-frame groups, else the shared groups, else the top level. Empty when the object has no
// per-frame groups.
std::vector<TagValues> frame_values(const std::string& file, const TagValues& top) {
  gdcm::Reader reader;
  reader.SetFileName(file.c_str());
  if (!reader.ReadUpToTag(gdcm::Tag(0x7fe0, 0x0010))) return {};
  const gdcm::DataSet& ds = reader.GetFile().GetDataSet();
  if (!ds.FindDataElement(kPerFrameGroups)) return {};
  gdcm::SmartPointer<gdcm::SequenceOfItems> per = ds.GetDataElement(kPerFrameGroups).GetValueAsSQ();
  gdcm::SmartPointer<gdcm::SequenceOfItems> shared_sq;
  if (ds.FindDataElement(kSharedGroups)) shared_sq = ds.GetDataElement(kSharedGroups).GetValueAsSQ();
  if (!per) return {};
  const gdcm::DataSet empty;
  const gdcm::DataSet& shared = shared_sq && shared_sq->GetNumberOfItems() > 0 ? shared_sq->GetItem(1).GetNestedDataSet()
                                                                              : empty;
  std::vector<TagValues> out;
  for (gdcm::SequenceOfItems::SizeType k = 1; k <= per->GetNumberOfItems(); ++k) {
    const gdcm::DataSet& f = per->GetItem(k).GetNestedDataSet();
    TagValues v(top.begin(), top.begin() + long(kScanTagCount));
    auto pick = [&](std::size_t at, const gdcm::Tag& seq, const gdcm::Tag& tag) {
      std::string x = group_value(f, seq, tag);
      if (x.empty()) x = group_value(shared, seq, tag);
      if (!x.empty()) v[at] = x;
    };
    pick(5, kPlanePositionSeq, kPosition);
    pick(6, kPlaneOrientationSeq, kOrientation);
    pick(4, kPixelMeasuresSeq, kPixelSpacing);
    pick(9, kPixelMeasuresSeq, kThickness);
    pick(7, kValueTransformSeq, kSlope);
    pick(8, kValueTransformSeq, kIntercept);
    out.push_back(std::move(v));
  }
  return out;
}

std::uint16_t le16(const unsigned char* p) { return std::uint16_t(p[0] | p[1] << 8); }
std::uint32_t le32(const unsigned char* p) { return le16(p) | std::uint32_t(le16(p + 2)) << 16; }

std::vector<std::string> regular_files(const std::string& folder) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) throw InputError(folder + ": no such folder");
  std::vector<std::string> files;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec))
    if (it->is_regular_file(ec)) files.push_back(it->path().string());
  if (ec) throw InputError(folder + ": cannot list the folder (" + ec.message() + ")");
  std::sort(files.begin(), files.end());  // only for stable messages; order never decides geometry
  return files;
}

// Message kinds between the GDCM child and the loader.
constexpr char kBegin = 'B';     // index: the child starts on this file / slice
constexpr char kTags = 'T';      // index, kScanTagCount strings: a DICOM file's tag values
constexpr char kNotDicom = 'N';  // index: GDCM does not read it as DICOM
constexpr char kUnreadable = 'U';  // index, reason: GDCM threw on it
constexpr char kPixels = 'P';    // index, floats: a decoded slice, already mapped
constexpr char kFrames = 'F';    // index, frame count, kScanTagCount strings per frame: a multi-frame's geometry

struct ScanResult {
  std::vector<TagValues> tags;  // per file; empty = not a DICOM image file
  std::vector<std::vector<TagValues>> frames;  // per file: per-frame values of an enhanced multi-frame object
  std::vector<std::string> not_dicom;
  std::vector<std::pair<std::string, std::string>> unreadable;  // file, why
};

// The shares of a load's progress: scanning the headers, decoding the slices (resampling is the rest).
constexpr double kScanShare = 0.25, kDecodeShare = 0.7;

// Scans `files` with GDCM in a child, one file at a time so that a file that kills GDCM is known: it is
// recorded as unreadable and a new child goes on with the next file.
ScanResult scan_isolated(const std::string& folder, const std::vector<std::string>& files, double timeout_s,
                         bool identity, const std::function<void(double)>& progress) {
  const std::size_t tag_count = kScanTagCount + (identity ? kIdentityTagCount : 0);
  ScanResult r;
  r.tags.resize(files.size());
  r.frames.resize(files.size());
  std::size_t start = 0;
  int crashes = 0;
  IsolationLimits limits;
  limits.idle_timeout_s = timeout_s;
  while (start < files.size()) {
    std::size_t current = start;
    auto work = [&](ChildChannel& out) {
      for (std::size_t i = start; i < files.size(); ++i) {
        out.send(kBegin, Bytes().put(std::uint64_t(i)).view());
        try {
          gdcm::Scanner scanner;
          for (const gdcm::Tag& tag : kScanTags) scanner.AddTag(tag);
          if (identity)
            for (const gdcm::Tag& tag : kIdentityTags) scanner.AddTag(tag);
          const char* file = files[i].c_str();
          if (!scanner.Scan({files[i]}) || !scanner.IsKey(file)) {
            out.send(kNotDicom, Bytes().put(std::uint64_t(i)).view());
            continue;
          }
          Bytes b;
          b.put(std::uint64_t(i));
          auto put = [&](const gdcm::Tag& tag) {
            const char* v = scanner.GetValue(file, tag);
            b.put_string(v ? v : "");
          };
          for (const gdcm::Tag& tag : kScanTags) put(tag);
          if (identity)
            for (const gdcm::Tag& tag : kIdentityTags) put(tag);
          out.send(kTags, b.view());
          const char* nf = scanner.GetValue(file, kNumberOfFrames);
          if (nf && std::atoi(nf) > 1) {
            TagValues top;
            for (const gdcm::Tag& tag : kScanTags) {
              const char* v = scanner.GetValue(file, tag);
              top.push_back(v ? v : "");
            }
            const std::vector<TagValues> fv = frame_values(files[i], top);
            if (!fv.empty()) {
              Bytes fb;
              fb.put(std::uint64_t(i)).put(std::uint64_t(fv.size()));
              for (const TagValues& v : fv)
                for (const std::string& x : v) fb.put_string(x);
              out.send(kFrames, fb.view());
            }
          }
        } catch (const std::bad_alloc&) {
          out.send(kUnreadable, Bytes().put(std::uint64_t(i)).put_string("GDCM ran out of memory reading it "
                                                                          "(a corrupt element length?)").view());
        } catch (const std::exception& e) {
          out.send(kUnreadable, Bytes().put(std::uint64_t(i)).put_string(std::string("GDCM failed: ") + e.what()).view());
        }
      }
    };
    auto on_message = [&](char kind, std::string_view payload) {
      BytesReader in(payload);
      const auto i = std::size_t(in.get<std::uint64_t>());
      if (i >= files.size()) throw std::runtime_error("DICOM scan: file index out of range");
      if (kind == kBegin) {
        current = i;
        if (progress) progress(kScanShare * double(i) / double(files.size()));
      } else if (kind == kNotDicom) r.not_dicom.push_back(files[i]);
      else if (kind == kUnreadable) r.unreadable.push_back({files[i], in.get_string()});
      else if (kind == kTags) {
        TagValues v(tag_count);
        for (std::string& x : v) x = in.get_string();
        r.tags[i] = std::move(v);
      } else if (kind == kFrames) {
        const auto n = std::size_t(in.get<std::uint64_t>());
        std::vector<TagValues> fv(n, TagValues(kScanTagCount));
        for (TagValues& v : fv)
          for (std::string& x : v) x = in.get_string();
        r.frames[i] = std::move(fv);
      }
    };
    const ChildOutcome outcome = run_isolated(work, on_message, limits);
    if (outcome.finished) break;
    if (!outcome.error.empty()) throw InputError(folder + ": scanning the DICOM files failed: " + outcome.error);
    r.unreadable.push_back({files[current], "GDCM " + outcome.death + " reading it"});
    if (++crashes >= kMaxDecoderCrashes)
      throw InputError(folder + ": GDCM crashed on " + std::to_string(crashes) + " of its files (the last: " +
                       name_of(files[current]) + ", " + outcome.death + "); the folder is refused");
    start = current + 1;
  }
  return r;
}

// Decodes the chosen slices with GDCM in a child and maps them to volume values.
void decode_isolated(const std::string& folder, const std::vector<SliceHeader>& slices,
                     const std::vector<ValueMapping>& mappings, DicomStack& stack, double timeout_s,
                     const std::function<void(double)>& progress) {
  std::size_t current = 0;
  std::size_t largest = 0;
  for (const SliceHeader& h : slices) largest = std::max(largest, std::size_t(h.cols) * std::size_t(h.rows));
  IsolationLimits limits;
  limits.idle_timeout_s = timeout_s;
  limits.extra_address_space = (std::size_t(1) << 30) + 64 * largest;  // decoder buffers of a few slices
  auto work = [&](ChildChannel& out) {
    for (std::size_t k = 0; k < slices.size(); ++k) {
      out.send(kBegin, Bytes().put(std::uint64_t(k)).view());
      const std::vector<float> values = read_pixels(slices[k], mappings[k]);
      out.send(kPixels, Bytes().put(std::uint64_t(k)).put_array(values.data(), values.size()).view());
    }
  };
  auto on_message = [&](char kind, std::string_view payload) {
    BytesReader in(payload);
    const auto k = std::size_t(in.get<std::uint64_t>());
    if (k >= slices.size()) throw std::runtime_error("DICOM decode: slice index out of range");
    current = k;
    if (kind == kPixels) {
      stack.slices[k].values = in.get_array<float>();
      if (progress) progress(kScanShare + kDecodeShare * double(k + 1) / double(slices.size()));
    }
  };
  const ChildOutcome outcome = run_isolated(work, on_message, limits);
  if (outcome.finished) return;
  if (!outcome.error.empty()) throw InputError(outcome.error);
  throw InputError(folder + ": slice " + name_of(slices[current].file) + ": GDCM " + outcome.death +
                   " while decoding its pixel data; the series is refused (a missing slice would change the anatomy)");
}

}  // namespace

bool dicom_meta_header_complete(const std::string& file, std::string& why) {
  // Walks the group-0002 elements as GDCM does (explicit VR when the VR bytes are letters, else implicit),
  // from after the "DICM" preamble or, without one, from the start. GDCM then reads one more tag.
  std::ifstream f(file, std::ios::binary);
  std::vector<unsigned char> b(std::size_t(1) << 16);
  f.read(reinterpret_cast<char*>(b.data()), std::streamsize(b.size()));
  const std::size_t n = std::size_t(f.gcount());
  std::size_t at = n >= 132 && std::memcmp(&b[128], "DICM", 4) == 0 ? 132 : 0;
  if (at == 0 && (n < 4 || le16(&b[0]) != 0x0002)) return true;  // no meta group: nothing GDCM asserts on
  for (;;) {
    if (at + 4 > n) return why = "the file ends inside its file meta header", false;
    if (le16(&b[at]) != 0x0002) return true;
    const bool explicit_vr = at + 6 <= n && std::isupper(b[at + 4]) && std::isupper(b[at + 5]);
    const std::string vr = explicit_vr ? std::string(reinterpret_cast<const char*>(&b[at + 4]), 2) : "";
    const bool long_vr = vr == "OB" || vr == "OW" || vr == "OF" || vr == "OD" || vr == "OL" || vr == "OV" ||
                         vr == "SQ" || vr == "UT" || vr == "UN" || vr == "UC" || vr == "UR" || vr == "SV" ||
                         vr == "UV";
    const std::size_t head = explicit_vr ? (long_vr ? 12 : 8) : 8;
    if (at + head > n) return why = "the file ends inside its file meta header", false;
    const std::uint64_t length = !explicit_vr ? le32(&b[at + 4]) : long_vr ? le32(&b[at + 8]) : le16(&b[at + 6]);
    if (vr == "SQ" || length == 0xffffffffu) return why = "a sequence or undefined length in the file meta header", false;
    if (at + head + length > n) return why = "the file meta header is truncated or longer than 64 KiB", false;
    at += head + std::size_t(length);
  }
}

namespace {

// The series of `folder` (a folder, or one file given alone) from the candidate files.
Volume load_dicom_files(const std::string& folder, const std::vector<std::string>& all_files,
                        const LoadOptions& options) {
  std::vector<std::string> files, broken;
  for (const auto& f : all_files) {
    std::string why;
    if (dicom_meta_header_complete(f, why)) files.push_back(f);
    else broken.push_back(f), spdlog::warn("{}: ignoring {}: {}", folder, name_of(f), why);
  }
  if (files.empty())
    throw InputError(folder + ": no readable DICOM file among its " + std::to_string(all_files.size()) +
                     " file(s) (" + join_names(broken) + ": incomplete file meta header)");

  const ScanResult scanned = scan_isolated(folder, files, options.decoder_timeout_s, options.read_patient_identity,
                                           options.progress);
  for (const auto& [f, why] : scanned.unreadable) spdlog::warn("{}: ignoring {}: {}", folder, name_of(f), why);
  std::map<std::string, std::vector<SliceHeader>> series;
  std::vector<std::string> not_dicom = scanned.not_dicom, not_slices;
  for (std::size_t i = 0; i < files.size(); ++i) {
    if (scanned.tags[i].empty()) continue;
    if (!scanned.frames[i].empty()) {
      // An enhanced multi-frame object: one slice per frame, placed by its functional groups.
      bool ok = true;
      std::vector<SliceHeader> frames;
      for (std::size_t k = 0; k < scanned.frames[i].size() && ok; ++k) {
        TagValues v = scanned.frames[i][k];
        v.insert(v.end(), scanned.tags[i].begin() + long(kScanTagCount), scanned.tags[i].end());  // identity
        SliceHeader h;
        ok = read_header(files[i], v, h);
        h.frame = int(k);
        frames.push_back(std::move(h));
      }
      if (!ok) not_slices.push_back(files[i]);
      else
        for (SliceHeader& h : frames) series[h.uid].push_back(std::move(h));
      continue;
    }
    SliceHeader h;
    if (!read_header(files[i], scanned.tags[i], h)) not_slices.push_back(files[i]);
    else series[h.uid].push_back(std::move(h));
  }
  if (!not_dicom.empty())
    spdlog::warn("{}: ignoring {} file(s) that are not DICOM: {}", folder, not_dicom.size(), join_names(not_dicom));
  if (!not_slices.empty())
    spdlog::warn("{}: ignoring {} DICOM file(s) without image-slice geometry (SeriesInstanceUID, Rows, Columns, "
                 "PixelSpacing, ImagePositionPatient, ImageOrientationPatient): {}",
                 folder, not_slices.size(), join_names(not_slices));
  if (series.empty())
    throw InputError(folder + ": no DICOM image slices among its " + std::to_string(files.size()) + " file(s)" +
                     (scanned.unreadable.empty() ? std::string()
                                                 : " (" + std::to_string(scanned.unreadable.size()) +
                                                       " unreadable: " + scanned.unreadable.front().second + ")"));

  auto list_series = [&] {
    std::string s;
    for (const auto& [uid, slices] : series) {
      const SliceHeader& h = slices.front();
      s += "\n  " + uid + " (" + std::to_string(slices.size()) + " slices";
      if (!h.modality.empty()) s += ", " + h.modality;
      if (!h.number.empty()) s += ", series " + h.number;
      if (!h.description.empty()) s += ", \"" + h.description + "\"";
      s += ")";
    }
    return s;
  };
  const std::string how_to_choose =
      "\nChoose one with volume.series_uid = \"UID\" in the scene, --set volume.series_uid=UID on the command "
      "line, or --series-uid UID with --describe-volume / --export-volume.";
  const std::vector<SliceHeader>* chosen = nullptr;
  if (!options.series_uid.empty()) {
    auto it = series.find(options.series_uid);
    if (it == series.end())
      throw InputError(folder + ": no series " + options.series_uid + "; it holds:" + list_series() + how_to_choose);
    chosen = &it->second;
  } else if (series.size() > 1) {
    throw InputError(folder + ": " + std::to_string(series.size()) +
                     " series in one folder; choose one by its SeriesInstanceUID:" + list_series() + how_to_choose);
  } else {
    chosen = &series.begin()->second;
  }
  const std::vector<SliceHeader>& slices = *chosen;
  for (const SliceHeader& h : slices)
    if (h.mosaic)
      throw InputError(folder + ": " + name_of(h.file) + " is a Siemens mosaic (ImageType MOSAIC: several slices tiled "
                       "in one image); focusdvr does not split mosaics. Convert the series first, e.g. with dcm2niix, "
                       "and open the NIfTI file");
  check_consistent(slices, folder);

  const SliceHeader& first = slices.front();
  DicomStack stack;
  stack.source = folder;
  stack.cols = first.cols;
  stack.rows = first.rows;
  stack.row_spacing = first.spacing[0];
  stack.col_spacing = first.spacing[1];
  stack.slice_thickness = first.thickness;
  auto unit3 = [&](std::size_t at) {
    Point3d d{first.orientation[at], first.orientation[at + 1], first.orientation[at + 2]};
    double l = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (!(l > 0.5)) throw InputError(folder + ": invalid ImageOrientationPatient " + fmt_values(first.orientation));
    return Point3d{d[0] / l, d[1] / l, d[2] / l};
  };
  stack.row_dir = unit3(0);
  stack.col_dir = unit3(3);
  double cosine = stack.row_dir[0] * stack.col_dir[0] + stack.row_dir[1] * stack.col_dir[1] +
                  stack.row_dir[2] * stack.col_dir[2];
  if (std::fabs(cosine) > 1e-3)
    throw InputError(folder + ": ImageOrientationPatient " + fmt_values(first.orientation) +
                     " has non-perpendicular row and column directions");
  if (!(stack.row_spacing > 0 && stack.col_spacing > 0))
    throw InputError(folder + ": invalid PixelSpacing " + fmt_values(first.spacing));
  // The slices alone must fit before any pixel is decoded (resampling checks its own grid again).
  check_grid_size(first.cols, first.rows, static_cast<long long>(slices.size()), options.max_bytes, folder);

  const bool is_ct = first.modality.empty() || first.modality == "CT";
  std::string units;
  std::vector<ValueMapping> mappings;
  for (const SliceHeader& h : slices) {
    mappings.push_back(resolve_mapping(options, h.slope, h.intercept, is_ct, folder));
    units = mappings.back().units;
    DicomSlice s;
    s.file = name_of(h.file) + (h.frame >= 0 ? " frame " + std::to_string(h.frame + 1) : std::string());
    s.position = {h.position[0], h.position[1], h.position[2]};
    stack.slices.push_back(std::move(s));
  }
  decode_isolated(folder, slices, mappings, stack, options.decoder_timeout_s, options.progress);
  Volume v = stack_to_volume(stack, options.max_bytes);
  v.units = units;
  v.format = "DICOM";
  v.modality = first.modality;
  v.series_uid = first.uid;
  if (options.read_patient_identity) v.patient_identity = identity_label(first.identity);
  sanitize_and_report(v);
  return v;
}

}  // namespace

Volume load_dicom_series(const std::string& folder, const LoadOptions& options) {
  std::vector<std::string> files = regular_files(folder);
  if (files.empty()) throw InputError(folder + ": empty folder (no DICOM slices)");
  return load_dicom_files(folder, files, options);
}

Volume load_dicom_file(const std::string& file, const LoadOptions& options) {
  return load_dicom_files(file, {file}, options);
}

bool looks_like_dicom(const std::string& file) {
  std::ifstream f(file, std::ios::binary);
  char b[132] = {};
  f.read(b, sizeof b);
  if (f.gcount() == 132 && std::memcmp(b + 128, "DICM", 4) == 0) return true;
  // No preamble (old ACR-NEMA style or a raw dataset): the first element is group 0002 or 0008.
  const auto group = std::uint16_t(static_cast<unsigned char>(b[0]) | static_cast<unsigned char>(b[1]) << 8);
  return f.gcount() >= 8 && (group == 0x0002 || group == 0x0008);
}

}  // namespace fdvr

#else

#include <cstring>
#include <fstream>

namespace fdvr {
Volume load_dicom_series(const std::string& folder, const LoadOptions&) {
  throw InputError(folder + ": focusdvr was built without DICOM support (FOCUSDVR_DICOM=OFF)");
}
Volume load_dicom_file(const std::string& file, const LoadOptions&) {
  throw InputError(file + ": focusdvr was built without DICOM support (FOCUSDVR_DICOM=OFF)");
}
bool looks_like_dicom(const std::string& file) {
  std::ifstream f(file, std::ios::binary);
  char b[132] = {};
  f.read(b, sizeof b);
  return f.gcount() == 132 && std::memcmp(b + 128, "DICM", 4) == 0;
}
}  // namespace fdvr

#endif
