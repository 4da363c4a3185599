// Volume loading and export: NIfTI-1 files through niftilib, DICOM series folders through GDCM.
// Every failure throws fdvr::InputError naming the file and the problem.
#pragma once

#include <cstddef>
#include <functional>
#include <string>

#include "kernels/volume.h"

namespace fdvr {

struct LoadOptions {
  std::string series_uid;  // DICOM: which series of a folder; empty = the folder must hold exactly one
  // How stored values become the volume's values:
  //  "auto": DICOM RescaleSlope/Intercept -> HU; NIfTI scl_slope/scl_inter -> units "raw" (NIfTI has
  //          no intensity unit, so HU is never guessed);
  //  "hu":   like auto, but the caller asserts the result is HU (units set to "HU");
  //  "linear": value = raw_slope * stored + raw_intercept, ignoring the file's own rescale; units from `units`.
  std::string mapping = "auto";
  double raw_slope = 1.0;
  double raw_intercept = 0.0;
  std::string units = "raw";
  std::size_t max_bytes = std::size_t(8) << 30;  // refuse volumes whose float copy would exceed this
  // DICOM: GDCM reads the files in a child process (see dicom_series.cpp); a file it takes longer than this
  // to scan or decode counts as one that crashed it.
  double decoder_timeout_s = 30;
  // DICOM: also read PatientName, PatientID and StudyDate into Volume::patient_identity. Off by default, so
  // that no patient identifier is read, shown or logged unless a deployment asks for it.
  bool read_patient_identity = false;
  // Called (on the loading thread) with the fraction done, rising from 0 to 1: DICOM per file scanned and per
  // slice decoded, other formats at start and end. May be empty.
  std::function<void(double)> progress;
};

// Loads a .nii / .nii.gz file or a folder of DICOM slices.
Volume load_volume(const std::string& path, const LoadOptions& options = {});

// Writes exactly what the renderer samples (values, grid, geometry) as NIfTI-1 (.nii or .nii.gz),
// float32, RAS sform/qform.
void export_nifti(const Volume& volume, const std::string& path);

// JSON description: dims, spacing, origin, direction cosines, value range, units, source.
std::string describe_volume_json(const Volume& volume);

}  // namespace fdvr
