// Chooses the loader from the path: a folder is a DICOM series, a .nii/.nii.gz/.hdr file is NIfTI, any other file
// that starts like DICOM is one DICOM file (a lone slice or a multi-frame object).
#include <cctype>
#include <filesystem>

#include "platform/error.h"
#include "platform/io/loaders.h"

namespace fdvr {
namespace {

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

}  // namespace

namespace {

Volume load_by_format(const std::string& path, const LoadOptions& options) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (path.empty()) throw InputError("no volume given (empty path)");
  auto status = fs::status(path, ec);
  if (ec || !fs::exists(status)) throw InputError(path + ": no such file or folder");
  if (fs::is_directory(status)) return load_dicom_series(path, options);
  std::string lower = path;
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ends_with(lower, ".nii") || ends_with(lower, ".nii.gz") || ends_with(lower, ".hdr") ||
      ends_with(lower, ".hdr.gz"))
    return load_nifti(path, options);
  if (looks_like_dicom(path)) return load_dicom_file(path, options);
  throw InputError(path + ": unknown volume format (expected a .nii or .nii.gz file, a DICOM file, or a folder of "
                   "DICOM slices)");
}

}  // namespace

Volume load_volume(const std::string& path, const LoadOptions& options) {
  if (options.progress) options.progress(0.0);
  Volume v = load_by_format(path, options);
  if (options.progress) options.progress(1.0);
  return v;
}

}  // namespace fdvr
