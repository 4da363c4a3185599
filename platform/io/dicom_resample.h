// Turns a DICOM slice stack into a Volume on an even grid. Kept free of GDCM so its geometry can be tested
// with synthetic stacks.
//
// A CT series is a set of planes: every slice shares the in-plane axes (row direction u, column direction v),
// and slice k lies in the plane through its ImagePositionPatient p_k with normal n = u x v. Slices are ordered
// by p_k . n. Two things make the stack not a plain grid:
//  - gantry tilt: the positions move along the table (z), not along n, so each slice is shifted in-plane
//    against the previous one (the stack is sheared);
//  - uneven gaps (p_{k+1} - p_k) . n.
// An evenly spaced, unsheared stack becomes the volume as it is. Anything else is resampled onto the
// tilt-corrected grid (as dcm2niix's _Tilt_Eq_ output): axes u, v, n; in-plane pixels aligned with the first
// slice's pixels and extended to cover every slice's footprint; spacing along n = the smallest gap (not finer
// than the in-plane pixels). Each output voxel is interpolated linearly along n between the two slices whose
// planes bracket it, each sampled bilinearly at the voxel's own patient position projected on its plane.
// Voxels outside the stack get the lowest value of the series (air).
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "kernels/volume.h"

namespace fdvr {

using Point3d = std::array<double, 3>;

struct DicomSlice {
  Point3d position{};          // ImagePositionPatient (LPS mm): centre of the first pixel
  std::vector<float> values;   // cols x rows, already mapped (e.g. to HU); column index fastest
  std::string file;            // for messages
};

struct DicomStack {
  int cols = 0, rows = 0;
  Point3d row_dir{1, 0, 0};    // ImageOrientationPatient[0..2]: direction of increasing column index
  Point3d col_dir{0, 1, 0};    // ImageOrientationPatient[3..5]: direction of increasing row index
  double col_spacing = 1.0;    // PixelSpacing[1]: mm between columns (along row_dir)
  double row_spacing = 1.0;    // PixelSpacing[0]: mm between rows (along col_dir)
  double slice_thickness = 0;  // used only for a single slice
  std::vector<DicomSlice> slices;
  std::string source;
};

struct StackGeometry {
  bool sheared = false;        // positions step off the normal
  bool uneven = false;         // gaps differ
  double min_gap = 0, max_gap = 0;
  double max_in_plane_offset = 0;  // mm, largest in-plane shift of a slice against the first
};

// Sorts the slices along the normal; throws InputError when two slices share a position.
StackGeometry sort_and_measure(DicomStack& stack);

// Sorts, then builds the volume (resampling when needed). Checks the output size against max_bytes first.
Volume stack_to_volume(DicomStack& stack, std::size_t max_bytes);

}  // namespace fdvr
