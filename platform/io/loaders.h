// The format-specific loaders behind load_volume (load_volume.cpp dispatches by path).
#pragma once

#include <string>

#include "platform/io/volume_io.h"

namespace fdvr {

// A .nii, .nii.gz or .hdr/.img NIfTI-1 file. Geometry: sform when sform_code > 0, else qform, else pixdim;
// RAS is converted to LPS.
Volume load_nifti(const std::string& path, const LoadOptions& options);

// A folder of DICOM slices of one series, resampled onto an even grid when the stack is tilted or unevenly spaced.
Volume load_dicom_series(const std::string& folder, const LoadOptions& options);

}  // namespace fdvr
