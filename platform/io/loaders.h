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

// One DICOM file given alone: a lone slice (its SliceThickness is the third spacing) or a multi-frame object.
Volume load_dicom_file(const std::string& file, const LoadOptions& options);

// Whether a file starts like DICOM (the "DICM" magic after the 128-byte preamble, or a bare dataset).
bool looks_like_dicom(const std::string& file);

// Whether the file's DICOM file meta group (0002,xxxx) lies wholly inside the file. Debian's GDCM is built
// with assert() on, and it aborts the whole program on a file that ends inside that group (found by
// fuzzing), so load_dicom_series skips such files before GDCM sees them. `why` says what is wrong.
bool dicom_meta_header_complete(const std::string& file, std::string& why);

}  // namespace fdvr
