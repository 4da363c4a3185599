// Built-in digital phantoms: the embedded default (no data files needed) and analytic volumes whose ray
// integrals have closed forms.
#pragma once

#include <string>
#include <vector>

#include "kernels/volume.h"

namespace fdvr {

struct Landmark {
  std::string name;  // e.g. "stenosis", "thrombus"
  Vec3 position;     // patient mm (LPS)
  float radius_mm;   // size of the finding
};

// Names: "ct-angiography" (HU: soft tissue, spine, contrast-filled vessel tree with vessel walls, one ~70%
// stenosis and one thrombus-like filling defect), "slab" (N x N x N/8, value 1), "cube" (N^3, value 1),
// "sphere" (value 1 inside a ball of radius 0.4 * extent, 0 outside, one-voxel partial-volume edge),
// "oblique-vessel" (HU: one straight contrast-filled vessel with calcified rings, running obliquely in depth
// through soft tissue; its landmarks are the centre line's two ends).
// All span 200 mm along each axis, centred on the patient origin. Throws InputError for an unknown name.
Volume make_phantom(const std::string& name, int size);
std::vector<std::string> phantom_names();
// Where the ct-angiography phantom's findings are, and the oblique vessel's ends (for study cases and tests).
std::vector<Landmark> phantom_landmarks(const std::string& name);

constexpr float kPhantomExtentMm = 200.f;
constexpr float kSphereRadiusFraction = 0.4f;

}  // namespace fdvr
