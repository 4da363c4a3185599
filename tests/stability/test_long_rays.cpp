// Long rays: 10^4 steps starting a metre from the camera. Sample centres are index * step (not a running
// float sum), so neither the step count nor the sample positions drift.
#include <gtest/gtest.h>

#include <cmath>

#include "kernels/transfer_function.h"
#include "stability_util.h"

namespace fdvr::stability {
namespace {

TEST(LongRays, TenThousandStepsWithoutDrift) {
  // A 100 mm deep homogeneous box 1000 mm from the camera, 0.01 mm steps: 10^4 steps. Expected: the step count
  // is L / step to within the partial segments at the two faces (a running sum t += 0.01 at t ~ 1000 mm rounds
  // every step to a multiple of the float ulp 6.1e-5, +0.1%: about 10 steps fewer), and alpha is the closed
  // form within the float model's bound.
  Volume v = box_volume({4, 4, 100}, {4, 4, 1});
  TransferTable t = constant_sigma_table(0.01);
  const double s = table_sigma_at(t, 1.f);
  for (float step : {0.01f, 0.0125f}) {
    RenderParams p = camera_params(v, {0, 0, -1050}, {0, 0, 1}, 0.1f, 1, 1, step);
    Rendered r = render_cpu(v, t, p);
    ASSERT_EQ(count_bad_pixels(r.image), 0u);
    const double expected_steps = 100.0 / double(step);
    EXPECT_GE(double(r.stats.steps), expected_steps - 1.0) << step;
    EXPECT_LE(double(r.stats.steps), expected_steps + 2.0) << step;
    EXPECT_NEAR(r.image.pixels[0].w, -std::expm1(-s * 100.0), float_model_tolerance(s, expected_steps + 2, 1100)) << step;
  }
}

TEST(LongRays, SamplePositionsFollowIndexTimesStep) {
  // Values = depth index (0.1 mm voxels); the TF is transparent below 899 and opaque above, with red = value /
  // 1000. The pixel's red is then the depth index of the first sample past 899, ~9000 steps of 0.01 mm into
  // the ray, 1090 mm from the camera. Expected: that sample sits at index * step exactly (computed here in
  // double) to within 0.02 voxel (2e-5 in red); a running sum would be ~1 voxel off.
  const int n = 1001;
  Volume v = box_volume({2, 2, n}, {10, 10, 0.1f}, 0.f);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) v.voxels[v.index(i, j, k)] = float(k);
  TransferTable t;
  t.v0 = 0.f;
  t.v1 = 1000.f;
  for (int i = 0; i <= 1000; ++i) {
    t.rgb_sigma.push_back({float(i) / 1000.f, 0.f, 0.f, i >= 900 ? kMaxSigma : 0.f});
    t.blur.push_back(1);
    t.material.push_back(1);
  }
  const float cam_z = -1050.0037f, step = 0.01f;
  RenderParams p = camera_params(v, {0, 0, cam_z}, {0, 0, 1}, 0.1f, 1, 1, step);
  Rendered r = render_cpu(v, t, p);
  ASSERT_EQ(count_bad_pixels(r.image), 0u);
  // The same lattice in double: entry at the face z = -50.05 mm, centres (kf + s) * step.
  const double h = 0.5 * double(step), t0 = -50.05 - double(cam_z);
  const double kf = std::ceil((t0 - h) / double(step));
  double first = 0.0;
  for (int s = 0;; ++s) {
    const double tc = (kf + s) * double(step);
    const double index = (double(cam_z) + tc + 50.0) / 0.1;
    if (index > 899.0) {
      first = index;
      break;
    }
  }
  // (No step-count check here: empty-space skipping may jump over the transparent part.)
  // The CPU's default full focus is the packet caster, whose direct table returns a bin's colour (bins of
  // 1000 / 4096 in value, 2.4e-4 in red) and keeps a bin that touches a transparent value transparent, so the
  // opacity step may start one bin late: 1.5 bins, still 2.5x finer than the ~1e-3 a drifting running sum would
  // miss by. The per-pixel reference caster interpolates the table: 2e-5.
  EXPECT_NEAR(r.image.pixels[0].x, first / 1000.0, 1.5 / 4096.0 + 2e-5) << "first opaque sample at index " << first;
  p.cpu_reference_path = true;
  Rendered ref = render_cpu(v, t, p);
  EXPECT_NEAR(ref.image.pixels[0].x, first / 1000.0, 2e-5) << "reference caster: first opaque sample at " << first;
}

// Segment lengths must telescope: were each step's segment [tc - h, tc + h] computed from its centre, neighbouring
// segments would not share their boundary float, and the sum of 10^4 lengths would miss L by up to 10^4 ulp(t)
// (at t ~ 1000 mm with 0.01 mm steps: 3.6e-4 and 1.4e-3 in alpha, found by this test). The renderer computes both
// ends of a segment from the step index, so the lengths add up to t1 - t0.
TEST(LongRays, SegmentLengthsTelescopeFarFromTheCamera) {
  Volume v = box_volume({4, 4, 100}, {4, 4, 1});
  TransferTable t = constant_sigma_table(0.01);
  const double s = table_sigma_at(t, 1.f);
  for (float step : {0.01f, 0.0125f}) {
    Rendered r = render_cpu(v, t, camera_params(v, {0, 0, -1050}, {0, 0, 1}, 0.1f, 1, 1, step));
    EXPECT_NEAR(r.image.pixels[0].w, -std::expm1(-s * 100.0), 2e-5) << step;
  }
}

}  // namespace
}  // namespace fdvr::stability
