#include "platform/io/value_mapping.h"

#include <cmath>
#include <spdlog/spdlog.h>

#include "platform/error.h"

namespace fdvr {

ValueMapping resolve_mapping(const LoadOptions& options, double file_slope, double file_intercept, bool file_is_hu,
                             const std::string& source) {
  ValueMapping m;
  if (options.mapping == "auto" || options.mapping == "hu") {
    // A slope of 0 (or a corrupt non-finite one) means "no rescale" in NIfTI; DICOM never writes 0.
    if (std::isfinite(file_slope) && file_slope != 0.0 && std::isfinite(file_intercept)) {
      m.slope = file_slope;
      m.intercept = file_intercept;
    }
    m.units = (options.mapping == "hu" || file_is_hu) ? "HU" : "raw";
  } else if (options.mapping == "linear") {
    if (!std::isfinite(options.raw_slope) || !std::isfinite(options.raw_intercept) || options.raw_slope == 0.0)
      throw InputError(source + ": linear value mapping needs a finite, non-zero slope and a finite intercept");
    m.slope = options.raw_slope;
    m.intercept = options.raw_intercept;
    m.units = options.units;
  } else {
    throw InputError(source + ": unknown value mapping '" + options.mapping + "' (expected auto, hu or linear)");
  }
  return m;
}

void check_grid_size(long long nx, long long ny, long long nz, std::size_t max_bytes, const std::string& source) {
  const long long limit = 1LL << 20;  // no scanner makes a million voxels along one axis: a corrupt header
  auto dims = std::to_string(nx) + "x" + std::to_string(ny) + "x" + std::to_string(nz);
  if (nx < 1 || ny < 1 || nz < 1)
    throw InputError(source + ": invalid dimensions " + dims + " (every dimension must be at least 1)");
  if (nx >= limit || ny >= limit || nz >= limit)
    throw InputError(source + ": absurd dimensions " + dims);
  // Each factor is below 2^20, so the product fits in 64 bits.
  unsigned long long bytes = static_cast<unsigned long long>(nx) * ny * nz * sizeof(float);
  if (bytes > max_bytes)
    throw InputError(source + ": volume " + dims + " needs " + std::to_string(bytes >> 20) +
                     " MiB as float, more than the limit of " + std::to_string(max_bytes >> 20) + " MiB");
}

void sanitize_and_report(Volume& v) {
  std::size_t bad = sanitize_voxels(v);
  if (bad > 0)
    spdlog::warn("{}: replaced {} NaN/Inf voxel(s) by the lowest finite value", v.source, bad);
}

}  // namespace fdvr
