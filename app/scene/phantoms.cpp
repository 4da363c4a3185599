#include "phantoms.h"

#include <algorithm>
#include <cmath>

#include "platform/error.h"

namespace fdvr {

namespace {

// HU of the tissues in the angiography phantom.
constexpr float kAir = -1000.f, kSoftTissue = 40.f, kVesselWall = 130.f, kContrast = 400.f, kThrombus = 45.f;
constexpr float kCorticalBone = 1000.f, kCancellousBone = 120.f, kWallMm = 1.5f;

struct VesselNode {
  Vec3 p;   // patient mm
  float r;  // lumen radius mm
};
using Vessel = std::vector<VesselNode>;

// Fraction of a voxel inside a surface at signed distance sd (negative inside): a one-voxel linear ramp,
// so the phantom has partial-volume edges like a real scan instead of staircase aliasing.
float coverage(float sd, float voxel_mm) { return std::clamp(0.5f - sd / voxel_mm, 0.f, 1.f); }

// Signed distance to a cone segment between two nodes (radius linear along it), and the lumen radius there.
float cone_distance(Vec3 x, const VesselNode& a, const VesselNode& b) {
  Vec3 ab = b.p - a.p;
  float len2 = dot(ab, ab);
  float s = len2 > 0.f ? std::clamp(dot(x - a.p, ab) / len2, 0.f, 1.f) : 0.f;
  Vec3 c = a.p + ab * s;
  return length(x - c) - lerpf(a.r, b.r, s);
}

const Vec3 kStenosis{-45.f, 10.f, 18.f};
constexpr float kThrombusRadius = 4.5f;
const Vec3 kThrombusCentre{29.0f, 12.6f, -76.3f};  // 4 mm off the left iliac axis: a mural defect

std::vector<Vessel> angiography_vessels() {
  std::vector<Vessel> v;
  v.push_back({{{0, 10, -62}, 9.f}, {{0, 10, 20}, 10.f}, {{0, 12, 70}, 11.f}, {{0, 16, 80}, 10.f}});  // aorta
  // Right renal-like branch with a ~70% diameter stenosis in its middle (radius 4 -> 1.2 mm).
  v.push_back({{{-8, 10, 20}, 4.f}, {{-36, 10, 19}, 4.f}, {{-45, 10, 18}, 1.2f}, {{-54, 10, 17}, 4.f},
               {{-78, 14, 12}, 3.5f}});
  v.push_back({{{8, 10, 20}, 4.f}, {{45, 10, 18}, 4.f}, {{78, 14, 12}, 3.5f}});  // left renal-like, normal
  // Iliac-like branches; the left one carries a thrombus (filling defect) at kThrombusCentre.
  v.push_back({{{0, 10, -60}, 7.f}, {{-20, 12, -72}, 6.f}, {{-40, 14, -95}, 5.5f}});
  v.push_back({{{0, 10, -60}, 7.f}, {{20, 12, -72}, 6.f}, {{40, 14, -95}, 5.5f}});
  // Arch branches towards the neck.
  v.push_back({{{-4, 16, 80}, 4.f}, {{-22, 6, 88}, 4.f}, {{-30, 0, 98}, 3.5f}});
  v.push_back({{{4, 16, 80}, 4.f}, {{22, 6, 88}, 4.f}, {{30, 0, 98}, 3.5f}});
  // An anterior (near) and a posterior-lateral (far) vessel, to show depth of field across depths.
  v.push_back({{{-55, -46, -20}, 3.f}, {{-20, -50, -24}, 3.f}, {{30, -48, -18}, 3.f}, {{55, -44, -22}, 3.f}});
  v.push_back({{{-66, 34, 40}, 3.f}, {{-64, 36, -10}, 3.f}, {{-62, 34, -60}, 3.f}});
  return v;
}

Volume grid(int nx, int ny, int nz, const std::string& name, const std::string& units) {
  if (nx < 1 || ny < 1 || nz < 1) throw InputError("phantom " + name + ": size must be positive");
  Volume v;
  v.dims = {nx, ny, nz};
  v.units = units;
  v.source = "phantom:" + name;
  v.format = "phantom";
  float sp = kPhantomExtentMm / float(std::max(nx, std::max(ny, nz)));
  v.index_to_patient.A = Mat3{{{sp, 0, 0}, {0, sp, 0}, {0, 0, sp}}};
  v.index_to_patient.t = {-0.5f * sp * float(nx - 1), -0.5f * sp * float(ny - 1), -0.5f * sp * float(nz - 1)};
  allocate_voxels(v);
  return v;
}

Volume angiography(int n) {
  Volume v = grid(n, n, n, "ct-angiography", "HU");
  const float sp = v.spacing().x;
  const std::vector<Vessel> vessels = angiography_vessels();
  struct Seg {
    VesselNode a, b;
    Vec3 lo, hi;
  };
  std::vector<Seg> segs;
  for (const Vessel& ve : vessels)
    for (size_t i = 0; i + 1 < ve.size(); ++i) {
      float pad = std::max(ve[i].r, ve[i + 1].r) + kWallMm + 2.f * sp;
      Seg s{ve[i], ve[i + 1], {}, {}};
      for (int a = 0; a < 3; ++a) {
        s.lo[a] = std::min(ve[i].p[a], ve[i + 1].p[a]) - pad;
        s.hi[a] = std::max(ve[i].p[a], ve[i + 1].p[a]) + pad;
      }
      segs.push_back(s);
    }
#pragma omp parallel for schedule(dynamic, 1)
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        Vec3 x = v.index_to_patient.point({float(i), float(j), float(k)});
        // Body: an elliptic cylinder along z (semi-axes 92 x 72 mm).
        float body = std::sqrt((x.x / 92.f) * (x.x / 92.f) + (x.y / 72.f) * (x.y / 72.f));
        float val = lerpf(kAir, kSoftTissue, coverage((body - 1.f) * 72.f, sp));
        // Spine: a cortical shell around cancellous bone, posterior.
        float spine = length(Vec3{x.x, x.y - 45.f, 0.f});
        val = lerpf(val, kCorticalBone, coverage(spine - 15.f, sp));
        val = lerpf(val, kCancellousBone, coverage(spine - 12.f, sp));
        float lumen = 1e9f, outer = 1e9f;
        for (const Seg& s : segs) {
          if (x.x < s.lo.x || x.y < s.lo.y || x.z < s.lo.z || x.x > s.hi.x || x.y > s.hi.y || x.z > s.hi.z) continue;
          float d = cone_distance(x, s.a, s.b);
          lumen = std::min(lumen, d);
          outer = std::min(outer, d - kWallMm);
        }
        if (outer < 1e8f) {
          val = lerpf(val, kVesselWall, coverage(outer, sp));
          val = lerpf(val, kContrast, coverage(lumen, sp));
          // The thrombus: a ball attached to the wall, filling part of the lumen (contrast does not reach it).
          float thr = length(x - kThrombusCentre) - kThrombusRadius;
          val = lerpf(val, kThrombus, coverage(std::max(thr, lumen), sp));
        }
        v.voxels[v.index(i, j, k)] = val;
      }
  return v;
}

// One straight contrast-filled vessel running obliquely through soft tissue, from anterior (near a camera in
// front), the patient's right and low (kObliqueVesselA) to posterior, left and high (kObliqueVesselB), with
// calcified rings along it so sharpness can be measured along its length: a tilted plane of focus can follow it.
const Vec3 kObliqueVesselA{-70.f, -60.f, -20.f}, kObliqueVesselB{70.f, 60.f, 20.f};
constexpr float kObliqueLumenMm = 4.f, kRingPeriodMm = 9.f, kRingWidthMm = 2.5f;

Volume oblique_vessel(int n) {
  Volume v = grid(n, n, n, "oblique-vessel", "HU");
  const float sp = v.spacing().x;
  const Vec3 ab = kObliqueVesselB - kObliqueVesselA;
  const float len = length(ab);
  const Vec3 dir = ab / len;
#pragma omp parallel for schedule(dynamic, 1)
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        Vec3 x = v.index_to_patient.point({float(i), float(j), float(k)});
        float body = std::sqrt((x.x / 95.f) * (x.x / 95.f) + (x.y / 90.f) * (x.y / 90.f));
        float val = lerpf(kAir, kSoftTissue, coverage((body - 1.f) * 90.f, sp));
        const float s = std::clamp(dot(x - kObliqueVesselA, dir), 0.f, len);
        const float r = length(x - (kObliqueVesselA + dir * s));
        val = lerpf(val, kVesselWall, coverage(r - kObliqueLumenMm - kWallMm, sp));
        val = lerpf(val, kContrast, coverage(r - kObliqueLumenMm, sp));
        // Rings of calcification in the wall every kRingPeriodMm: distance to the nearest ring's mid-plane.
        const float phase = std::fmod(s, kRingPeriodMm) - 0.5f * kRingPeriodMm;
        const float ring = std::max(std::fabs(phase) - 0.5f * kRingWidthMm,
                                    std::fabs(r - kObliqueLumenMm - 0.5f * kWallMm) - kWallMm);
        val = lerpf(val, kCorticalBone, coverage(ring, sp));
        v.voxels[v.index(i, j, k)] = val;
      }
  return v;
}

}  // namespace

std::vector<std::string> phantom_names() { return {"ct-angiography", "slab", "cube", "sphere", "oblique-vessel"}; }

std::vector<Landmark> phantom_landmarks(const std::string& name) {
  if (name == "ct-angiography") return {{"stenosis", kStenosis, 4.f}, {"thrombus", kThrombusCentre, kThrombusRadius}};
  if (name == "oblique-vessel")
    return {{"vessel-start", kObliqueVesselA, kObliqueLumenMm}, {"vessel-end", kObliqueVesselB, kObliqueLumenMm}};
  return {};
}

Volume make_phantom(const std::string& name, int n) {
  if (n < 1 || n > 2048) throw InputError("phantom " + name + ": size " + std::to_string(n) + " is outside [1, 2048]");
  if (name == "ct-angiography") return angiography(n);
  if (name == "oblique-vessel") return oblique_vessel(n);
  if (name == "slab") {
    Volume v = grid(n, n, std::max(1, n / 8), name, "raw");
    std::fill(v.voxels.begin(), v.voxels.end(), 1.f);
    return v;
  }
  if (name == "cube") {
    Volume v = grid(n, n, n, name, "raw");
    std::fill(v.voxels.begin(), v.voxels.end(), 1.f);
    return v;
  }
  if (name == "sphere") {
    Volume v = grid(n, n, n, name, "raw");
    const float sp = v.spacing().x, r = kSphereRadiusFraction * kPhantomExtentMm;
    for (int k = 0; k < n; ++k)
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i)
          v.voxels[v.index(i, j, k)] = coverage(length(v.index_to_patient.point({float(i), float(j), float(k)})) - r, sp);
    return v;
  }
  std::string known;
  for (const auto& p : phantom_names()) known += (known.empty() ? "" : ", ") + p;
  throw InputError("unknown phantom \"" + name + "\" (known: " + known + ")");
}

}  // namespace fdvr
