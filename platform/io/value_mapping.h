// What the loaders share: how stored values become volume values (LoadOptions::mapping), and the size
// check every loader makes before it allocates anything.
#pragma once

#include <cstddef>
#include <string>

#include "platform/io/volume_io.h"

namespace fdvr {

// value = slope * stored + intercept, in `units`.
struct ValueMapping {
  double slope = 1.0;
  double intercept = 0.0;
  std::string units = "raw";
};

// file_slope/file_intercept: the file's own rescale (NIfTI scl_*, DICOM RescaleSlope/Intercept);
// file_is_hu: whether the file's rescale is known to give Hounsfield units (DICOM CT).
// Throws InputError for an unknown mapping name or a non-finite linear mapping.
ValueMapping resolve_mapping(const LoadOptions& options, double file_slope, double file_intercept, bool file_is_hu,
                             const std::string& source);

// Throws InputError naming `source` unless every dimension is in [1, 1<<20) and the float copy fits in
// max_bytes. Call it before allocating.
void check_grid_size(long long nx, long long ny, long long nz, std::size_t max_bytes, const std::string& source);

// Replaces NaN/Inf voxels and logs how many there were.
void sanitize_and_report(Volume& v);

}  // namespace fdvr
