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

// The patient-space point under pixel position (px, py) at the first significant opacity (see first_hit_depth):
// what "focus along" picks. Returns false when the ray stays transparent.
inline bool first_hit_point(const RenderParams& p, const CpuSampler& vol, const TransferTableView& tf, float px,
                            float py, Vec3* out, float threshold = 0.3f) {
  const float depth = first_hit_depth(p, vol, tf, px, py, threshold);
  if (!(depth > 0.f)) return false;
  const Camera& c = p.camera;
  const int ix = int(px), iy = int(py);  // the ray first_hit_depth followed
  const Vec3 d = c.forward + c.right * ((float(ix) + 0.5f - 0.5f * float(c.width)) * c.pixel_pitch) +
                 c.up * ((0.5f * float(c.height) - float(iy) - 0.5f) * c.pixel_pitch);
  *out = c.position + d * depth;  // d has unit depth: depth along the view axis scales it exactly
  return true;
}

}  // namespace fdvr
