// The built-in phantoms: HU of the tissues, the stenosis and the filling defect where they are said to be.
#include <gtest/gtest.h>

#include <cmath>

#include "app/scene/phantoms.h"
#include "kernels/cpu_sampler.h"

namespace fdvr {
namespace {

float hu_at(const Volume& v, Vec3 patient) {
  Affine inv;
  EXPECT_TRUE(invert(v.index_to_patient, inv));
  CpuSampler s{v.voxels.data(), v.dims.x, v.dims.y, v.dims.z};
  return s.sample(inv.point(patient));
}

// Lumen radius along a direction: distance from `centre` until the value drops below the contrast threshold.
float lumen_extent(const Volume& v, Vec3 centre, Vec3 dir) {
  for (float r = 0.f; r < 20.f; r += 0.1f)
    if (hu_at(v, centre + dir * r) < 250.f) return r;
  return 20.f;
}

TEST(Phantoms, AngiographyTissuesAreInHounsfieldUnits) {
  Volume v = make_phantom("ct-angiography", 128);
  EXPECT_EQ(v.units, "HU");
  EXPECT_NEAR(hu_at(v, {0, -95, 0}), -1000.f, 1.f);   // air in front of the body
  EXPECT_NEAR(hu_at(v, {30, -30, 50}), 40.f, 1.f);    // soft tissue
  EXPECT_NEAR(hu_at(v, {0, 10, 0}), 400.f, 1.f);      // contrast in the aorta
  EXPECT_GT(hu_at(v, {0, 45 + 13.5f, 0}), 700.f);     // cortical shell of the spine
}

TEST(Phantoms, StenosisNarrowsTheLumenBySeventyPercent) {
  Volume v = make_phantom("ct-angiography", 256);
  Landmark st = phantom_landmarks("ct-angiography")[0];
  ASSERT_EQ(st.name, "stenosis");
  // Across the branch (which runs along x there): lumen radius up and down (z) at the stenosis and 18 mm away.
  float narrow = lumen_extent(v, st.position, {0, 0, 1}) + lumen_extent(v, st.position, {0, 0, -1});
  Vec3 healthy_centre = st.position + Vec3{18.f, 0.f, 0.2f};
  float healthy = lumen_extent(v, healthy_centre, {0, 0, 1}) + lumen_extent(v, healthy_centre, {0, 0, -1});
  EXPECT_NEAR(1.f - narrow / healthy, 0.7f, 0.12f) << "diameters " << narrow << " vs " << healthy;
}

TEST(Phantoms, ThrombusIsAFillingDefectInsideTheLumen) {
  Volume v = make_phantom("ct-angiography", 256);
  Landmark th = phantom_landmarks("ct-angiography")[1];
  ASSERT_EQ(th.name, "thrombus");
  EXPECT_LT(hu_at(v, th.position), 100.f) << "no contrast inside the defect";
  EXPECT_GT(hu_at(v, th.position), 0.f);
}

TEST(Phantoms, AnalyticPhantomsHaveExactValues) {
  Volume slab = make_phantom("slab", 32);
  EXPECT_EQ(slab.dims.z, 4);
  for (float x : slab.voxels) ASSERT_EQ(x, 1.f);
  Volume sphere = make_phantom("sphere", 64);
  EXPECT_NEAR(hu_at(sphere, {0, 0, 0}), 1.f, 1e-6f);
  EXPECT_NEAR(hu_at(sphere, {0, 0, 99}), 0.f, 1e-6f);
  EXPECT_NEAR(hu_at(sphere, {kSphereRadiusFraction * kPhantomExtentMm, 0, 0}), 0.5f, 0.1f);  // the surface
}

TEST(Phantoms, UnknownNamesAndSizesAreErrors) {
  EXPECT_THROW(make_phantom("liver", 32), std::exception);
  EXPECT_THROW(make_phantom("cube", 0), std::exception);
}

}  // namespace
}  // namespace fdvr
