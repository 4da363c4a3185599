// A scalar volume on a (possibly sheared) grid in patient space. Host-side; the backends upload it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "common.h"

namespace fdvr {

// Patient coordinates are DICOM LPS millimetres (x to the patient's left, y to posterior, z to head).
// NIfTI's RAS is converted on load and back on export, so every loader and tool agrees.
struct Volume {
  Int3 dims;                 // voxels along i, j, k; i varies fastest in `voxels`
  Affine index_to_patient;   // voxel centre (i, j, k) -> patient mm; columns are spacing * direction
  std::vector<float> voxels; // values in `units`; NaN/Inf are replaced at load (see sanitize_voxels)
  std::string units = "HU";  // "HU" (Hounsfield units) or "raw" (no physical mapping known)
  std::string source;        // file, folder or phantom name, for messages and --describe-volume
  // What kind of source it came from, so messages can name it: "DICOM", "NIfTI" or "phantom" (empty: unknown).
  std::string format;
  std::string modality;      // DICOM Modality (CT, MR, PT, ...); empty for other formats
  std::string series_uid;    // DICOM SeriesInstanceUID of the loaded series; empty for other formats
  // Who the scan is of ("name, ID, study date"), only when the loader was asked to read it
  // (LoadOptions::read_patient_identity, the kiosk's privacy.show_patient); empty otherwise: never read.
  std::string patient_identity;

  std::size_t voxel_count() const {
    return static_cast<std::size_t>(dims.x) * static_cast<std::size_t>(dims.y) * static_cast<std::size_t>(dims.z);
  }
  std::size_t index(int i, int j, int k) const {
    return (static_cast<std::size_t>(k) * static_cast<std::size_t>(dims.y) + static_cast<std::size_t>(j)) *
               static_cast<std::size_t>(dims.x) + static_cast<std::size_t>(i);
  }
  float at(int i, int j, int k) const { return voxels[index(i, j, k)]; }
  Vec3 spacing() const {
    return {length(index_to_patient.A.column(0)), length(index_to_patient.A.column(1)),
            length(index_to_patient.A.column(2))};
  }
};

// Sizes v.voxels to voxel_count() copies of fill, on huge pages where the system has them (host_buffer.h): every
// loader allocates a volume through this.
void allocate_voxels(Volume& v, float fill = 0.f);

// The voxels as 16-bit codes over [lo, hi]: code = round((value - lo) * 65535 / (hi - lo)), clamped; voxel order
// unchanged. What the GPU's texture holds (read back normalized, value = lo + code / 65535 * (hi - lo)). In
// parallel and on huge pages: it runs at every volume upload.
void quantize_u16(const Volume& v, float lo, float hi, std::vector<uint16_t>& out);

// Replaces NaN and +-Inf voxels (by the lowest finite value, i.e. "air") and returns how many there were.
std::size_t sanitize_voxels(Volume& v);

// Smallest and largest finite voxel values.
void value_range(const Volume& v, float& lo, float& hi);

// The volume averaged over factor^3 blocks (edge blocks over the voxels they have): what a GPU renders when the full
// volume does not fit its memory. Reduced voxel j is centred on original index factor * j + (factor - 1) / 2, so a
// sample at original index p reads the reduced volume at (p + 0.5) / factor - 0.5.
Volume downsample(const Volume& v, int factor);

// Inverse of an affine map; returns false when it is singular.
bool invert(const Affine& a, Affine& inverse);

}  // namespace fdvr
