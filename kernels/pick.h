// Pick-to-focus: the camera depth of the first significant opacity along one pixel's ray, found with the same
// ray setup, sampling and classification as the renderer (full focus, CPU).
#pragma once

#include "cpu_sampler.h"
#include "raycast.h"

namespace fdvr {

// Returns the camera depth Lp (mm along the view axis) where the accumulated opacity along the pixel's ray
// first reaches `threshold`, or a negative value when the ray never gets that opaque.
inline float first_hit_depth(const RenderParams& p, const CpuSampler& vol, const TransferTableView& tf, float px,
                             float py, float threshold = 0.3f) {
  RenderParams q = p;
  q.jitter = false;
  int ix = int(px), iy = int(py);  // the pixel whose centre is nearest below-left of the point
  Ray ray = setup_ray(q, ix, iy, false);
  if (!(ray.t1 > ray.t0)) return -1.f;
  float acc = 0.f;
  const float step = q.step_mm;
  RayCounters cnt;
  for (int s = 0; s < q.max_steps; ++s) {
    float t = ray.t0 + (float(s) + 0.5f) * step;
    if (t > ray.t1) break;
    Sample smp = sample_at<CpuSampler, false, false>(q, vol, tf, ray.origin_i + ray.dir_i * t, step, cnt);
    acc += (1.f - acc) * smp.a;
    if (acc >= threshold) return t * ray.cos_theta;
  }
  return -1.f;
}

}  // namespace fdvr
