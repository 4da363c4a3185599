// The per-pixel ray caster, written once and compiled for the CPU backend and the CUDA backend.
// A `Sampler` provides `float sample(Vec3 index_pos) const` (trilinear, clamp to edge): the CPU sampler reads an
// array, the CUDA sampler a 3D texture. Template flags switch features off at compile time so a scene runs the
// smallest variant that renders it (design sections 1-6).
#pragma once

#include "common.h"
#include "empty_space.h"
#include "fbcc.h"
#include "focal_plane.h"
#include "lens.h"
#include "permutation.h"
#include "prefilter.h"
#include "render_params.h"
#include "transfer_function.h"

namespace fdvr {

struct RayCounters {
  uint64_t steps = 0, fetches = 0, kernel_fetches = 0;
};

struct Ray {
  Vec3 origin_i, dir_i;  // in voxel index space; parameter t is patient mm along the unit patient-space ray
  float cos_theta = 1.f; // dot(unit ray, view axis): camera depth Lp = t * cos_theta
  float t0 = 0.f, t1 = -1.f;
};

// Intersects [t0, t1] with the box lo..hi (index space).
FDVR_HD FDVR_INLINE void clip_to_box(Ray& r, Vec3 lo, Vec3 hi) {
  for (int a = 0; a < 3; ++a) {
    float o = r.origin_i[a], d = r.dir_i[a];
    if (fabsf(d) < 1e-20f) {  // parallel to the slab: inside or not at all
      if (o < lo[a] || o > hi[a]) r.t1 = -1.f, r.t0 = 0.f;
      continue;
    }
    float inv = 1.f / d;
    float ta = (lo[a] - o) * inv, tb = (hi[a] - o) * inv;
    if (ta > tb) { float s = ta; ta = tb; tb = s; }
    r.t0 = maxf(r.t0, ta);
    r.t1 = minf(r.t1, tb);
  }
}

FDVR_HD FDVR_INLINE Ray setup_ray(const RenderParams& p, int px, int py, bool with_blur_margin) {
  const Camera& c = p.camera;
  Vec3 d = c.forward + c.right * ((float(px) + 0.5f - 0.5f * float(c.width)) * c.pixel_pitch) +
           c.up * ((0.5f * float(c.height) - float(py) - 0.5f) * c.pixel_pitch);
  float inv_len = 1.f / length(d);
  d = d * inv_len;
  Ray r;
  r.cos_theta = inv_len;
  r.origin_i = p.patient_to_index.point(c.position);
  r.dir_i = p.patient_to_index.vector(d);
  r.t0 = 0.f;
  r.t1 = 3.0e38f;
  float m = with_blur_margin ? p.blur_margin_index : 0.f;
  clip_to_box(r, p.crop_lo - Vec3{m, m, m}, p.crop_hi + Vec3{m, m, m});
  for (int i = 0; i < p.clip_plane_count; ++i) {
    const ClipPlane& cp = p.clip_planes[i];
    float dist = dot(cp.normal, r.origin_i) - cp.offset, dn = dot(cp.normal, r.dir_i);
    if (fabsf(dn) < 1e-20f) {
      if (dist < 0.f) r.t1 = -1.f;
    } else if (dn > 0.f) {
      r.t0 = maxf(r.t0, -dist / dn);
    } else {
      r.t1 = minf(r.t1, -dist / dn);
    }
  }
  return r;
}

FDVR_HD FDVR_INLINE bool inside_visible(const RenderParams& p, Vec3 x) {
  if (x.x < p.crop_lo.x || x.y < p.crop_lo.y || x.z < p.crop_lo.z || x.x > p.crop_hi.x || x.y > p.crop_hi.y ||
      x.z > p.crop_hi.z)
    return false;
  for (int i = 0; i < p.clip_plane_count; ++i)
    if (dot(p.clip_planes[i].normal, x) < p.clip_planes[i].offset) return false;
  return true;
}

// A classified sample: colour (not premultiplied), per-step opacity, TFBB level.
struct Sample {
  Vec3 c;
  float a;
  int blur;
};

// One table entry; on the GPU as a single 16-byte read-only load (the tables are float4 buffers there), which a
// struct of four floats does not compile to.
FDVR_HD FDVR_INLINE Vec4 load_entry(const Vec4* table, int i) {
#ifdef __CUDA_ARCH__
  const float4 e = __ldg(reinterpret_cast<const float4*>(table) + i);
  return {e.x, e.y, e.z, e.w};
#else
  return table[i];
#endif
}

FDVR_HD FDVR_INLINE Sample classify(const TransferTableView& tf, float v, float ds) {
  float f = (v - tf.v0) * tf.inv_dv;
  f = clampf(f, 0.f, float(tf.size - 1));
  int i = int(f);
  if (i > tf.size - 2) i = tf.size - 2;
  float w = f - float(i);
  Sample s;
  s.blur = tf.blur[w < 0.5f ? i : i + 1];
  // In the clear range (transfer_function.h) both entries have zero extinction: opacity exactly 0, no table read.
  // Most samples of a sparse TF are there.
  if (f < tf.clear_below || f >= tf.clear_above) {
    s.c = {0.f, 0.f, 0.f};
    s.a = 0.f;
    return s;
  }
  if (ds == tf.nominal_ds) {
    // The common full-length step: colour and opacity from the frame's own table, two loads in all, unless this
    // pair of entries is marked for the exponential (transfer_function.h, rgba_nominal).
    const Vec4 e0 = load_entry(tf.rgba_nominal, i), e1 = load_entry(tf.rgba_nominal, i + 1);
    if (!(e0.w < 0.f)) {
      s.c = {lerpf(e0.x, e1.x, w), lerpf(e0.y, e1.y, w), lerpf(e0.z, e1.z, w)};
      s.a = lerpf(e0.w, nominal_alpha(e1.w), w);
      return s;
    }
  }
  const Vec4 e0 = load_entry(tf.rgb_sigma, i), e1 = load_entry(tf.rgb_sigma, i + 1);
  s.c = {lerpf(e0.x, e1.x, w), lerpf(e0.y, e1.y, w), lerpf(e0.z, e1.z, w)};
  float sigma = lerpf(e0.w, e1.w, w);
  s.a = -expm1f(-sigma * ds);  // 1 - exp(-sigma ds): in [0, 1] for any sigma * ds, however stiff
  return s;
}

template <class Sampler>
FDVR_HD FDVR_INLINE Vec3 shade(const RenderParams& p, const Sampler& vol, Vec3 x, Vec3 c, Vec3 view_dir_i) {
  // Central differences in index space; the patient-space gradient is A^T g (A = patient_to_index).
  Vec3 g{vol.sample(x + Vec3{1, 0, 0}) - vol.sample(x - Vec3{1, 0, 0}),
         vol.sample(x + Vec3{0, 1, 0}) - vol.sample(x - Vec3{0, 1, 0}),
         vol.sample(x + Vec3{0, 0, 1}) - vol.sample(x - Vec3{0, 0, 1})};
  const Mat3& A = p.patient_to_index.A;
  Vec3 gp{A.m[0][0] * g.x + A.m[1][0] * g.y + A.m[2][0] * g.z, A.m[0][1] * g.x + A.m[1][1] * g.y + A.m[2][1] * g.z,
          A.m[0][2] * g.x + A.m[1][2] * g.y + A.m[2][2] * g.z};
  float gl = length(gp);
  if (!(gl > 1e-6f)) return c;  // homogeneous: no surface to light
  Vec3 n = gp / gl;
  (void)view_dir_i;
  float ndl = fabsf(dot(n, p.camera.forward));  // headlight, two-sided
  float spec = powf(ndl, p.shade.shininess);
  float k = p.shade.ambient + p.shade.diffuse * ndl;
  return {minf(c.x * k + p.shade.specular * spec, 1.f), minf(c.y * k + p.shade.specular * spec, 1.f),
          minf(c.z * k + p.shade.specular * spec, 1.f)};
}

FDVR_HD FDVR_INLINE Sample empty_sample(const RenderParams& p) {
  return {{p.empty_rgba.x, p.empty_rgba.y, p.empty_rgba.z}, 0.f, 1};
}

// What the value v fetched at x becomes: classified, shaded where asked.
template <class Sampler, bool Shade>
FDVR_HD FDVR_INLINE Sample finish_sample(const RenderParams& p, const Sampler& vol, const TransferTableView& tf,
                                         Vec3 x, float v, float ds) {
  Sample s = classify(tf, v, ds);
  // A transparent sample is empty space wherever it lies: it carries the edge-highlighting colour, so blurred
  // edges against air inside the volume are tinted like those at the volume's border (design section 4).
  if (!(s.a > 0.f)) {
    s.c = {p.empty_rgba.x, p.empty_rgba.y, p.empty_rgba.z};
    return s;
  }
  if constexpr (Shade) s.c = shade(p, vol, x, s.c, Vec3{});
  return s;
}

template <class Sampler, bool Shade, bool CountStats, bool KnownInside = false>
FDVR_HD FDVR_INLINE Sample sample_at(const RenderParams& p, const Sampler& vol, const TransferTableView& tf, Vec3 x,
                                     float ds, RayCounters& cnt) {
  if (!KnownInside && !inside_visible(p, x)) return empty_sample(p);
  if constexpr (CountStats) ++cnt.fetches;
  return finish_sample<Sampler, Shade>(p, vol, tf, x, vol.sample(x), ds);
}

// Offset from the sample point A' to kernel element e (0..n^2-1) of an n x n kernel (eq. 3.4): element (i, j) =
// (e / n, e % n) lies on the ray of pixel (x + i - (n-1)/2, y + j - (n-1)/2) where it crosses the plane through A'
// parallel to the image plane. `pr`/`pu` are one pixel of offset along the image's right/up axes at A's depth.
// The central reflection E' of C' = A' + offset is A' - offset.
// inv_n = 1 / float(n), which the callers keep per window (a correctly rounded reciprocal is a handful of GPU
// instructions on every blurred step otherwise).
FDVR_HD FDVR_INLINE Vec3 kernel_offset(int e, int n, float inv_n, Vec3 pr, Vec3 pu) {
  float half = 0.5f * float(n - 1);
  // e / n through a float reciprocal: exact for e < 64^2 (the quotient's fraction is >= 1/(2n) from an
  // integer, far above float error) and much cheaper than an integer division on the GPU.
  int i = int((float(e) + 0.5f) * inv_n);
  int j = e - i * n;
  return pr * (float(i) - half) + pu * (half - float(j));
}

// Bricks a DoF kernel can reach over a stretch of ray whose ends have kernel sizes n_a and n_b, the far end at
// camera depth Lp_far. n over the stretch is largest at one of its ends (the CoC falls towards the focus band and
// grows beyond it), and a kernel point's offset per axis is at most (n - 1) * axis_reach * Lp (axis_reach: half the
// largest |right_a| + |up_a| of one pixel at unit depth, in voxels), largest at the far end; a point within r voxels
// per axis of a position in brick b lies in a brick at most ceil(r / kBrickSize) from b.
FDVR_HD FDVR_INLINE int dof_reach_bricks(int n_a, int n_b, float Lp_far, float axis_reach) {
  const int n = n_a > n_b ? n_a : n_b;
  if (n <= 1) return 0;
  return int(ceilf(float(n - 1) * axis_reach * Lp_far * (1.f / kBrickSize)));
}

// The same bound for the prefiltered estimator, whose one fetch reads further than the kernel's points
// (prefilter_reach_voxels, in every axis); kernel_voxels is sqrt(|right| |up|) of one pixel at unit depth, in voxels.
FDVR_HD FDVR_INLINE int prefilter_reach_bricks(int n_a, int n_b, float Lp_far, float kernel_voxels, float support) {
  const int n = n_a > n_b ? n_a : n_b;
  if (n <= 1) return 0;
  return int(ceilf(prefilter_reach_voxels(prefilter_footprint(n, kernel_voxels * Lp_far), support) *
                   (1.f / kBrickSize)));
}

template <class Sampler, KernelSampling K, bool Dof, bool Tfbb, bool Shade, bool CountStats>
FDVR_HD Vec4 cast_ray(const RenderParams& p, const Sampler& vol, const TransferTableView& tf,
                      const SamplingTables& tabs, const SkipGridView& skip, int px, int py, RayCounters& cnt) {
  constexpr bool kBlur = K != KernelSampling::None;
  Ray ray = setup_ray(p, px, py, kBlur && Dof);
  // This ray's blur level by depth, its tilted focus (focal_plane.h) and the lens folded in once.
  const DepthBlur depth_blur = DepthBlur::make(p.lens, focus_depth_scale(p.lens, p.camera, px, py), p.lens.band_scale);
  Vec4 acc{0.f, 0.f, 0.f, 0.f};
  uint32_t pixel = uint32_t(py) * uint32_t(p.camera.width) + uint32_t(px);
  if (ray.t1 > ray.t0) {
    const float step = p.step_mm, h = 0.5f * step;
    // Each step stands for the segment [tc - h, tc + h] clipped to the ray's interval, and is sampled at the
    // clipped segment's midpoint with its exact length ds: the lengths add up to t1 - t0 exactly, so a
    // homogeneous medium composites to exp(-sigma L) at any step. Centres are index * step (plus a fixed
    // per-pixel jitter), never a running sum, so long rays do not drift and neighbouring rays share depth shells.
    float jitter = p.jitter ? float(hash_u32(pixel ^ hash_u32(p.seed * 0x632be5abu)) >> 8) * (1.f / 16777216.f) : 0.f;
    float kf = ceilf((ray.t0 - h) / step - jitter);
    // Crop to the TF-visible box: steps before it or after it would all be transparent. Segments are still
    // clipped to the ray's own interval, so the samples that remain are exactly those of the uncropped ray.
    float t_end = ray.t1;
    // DoF rays march through the blur margin, but the centre sample must see the volume's own interval, exactly
    // as a full-focus ray does: its segment is clipped to the unwidened interval, so an in-focus step of a DoF
    // ray composites the same sample with the same length as full focus.
    float in_t0 = ray.t0, in_t1 = ray.t1;
    if constexpr (kBlur && Dof) {
      Ray inner = setup_ray(p, px, py, false);
      in_t0 = inner.t0;
      in_t1 = inner.t1;
    }
    float t_visible_until = -1.f;  // the ray is in a visible brick until this parameter
    if (skip.distance) {
      Ray vis = ray;
      clip_to_box(vis, skip.visible_lo, skip.visible_hi);
      if (!(vis.t1 > vis.t0)) {
        float rest = 1.f - acc.w;
        return {rest * p.background.x, rest * p.background.y, rest * p.background.z, rest * p.background.w};
      }
      kf = maxf(kf, floorf(vis.t0 / step - jitter + 0.5f));  // the segment that holds vis.t0
      t_end = vis.t1;
    }
    Mwc rng = make_ray_rng(pixel, p.frame, p.seed);
    KernelWindow window;
    CoherentWindow coherent;
    uint32_t tile_seed = 0;
    if constexpr (K == KernelSampling::StochasticCoherent)
      tile_seed = coherent_tile_seed(px, py, p.camera.width, p.camera.height, p.frame, p.seed);
    Vec3 kr{}, ku{};  // index-space image-plane axes scaled by the pixel pitch
    float axis_reach = 0.f;  // see dof_reach_bricks
    constexpr bool kPrefiltered = K == KernelSampling::Prefiltered;
    float kernel_voxels = 0.f;  // prefiltered: kernel point spacing in voxels at unit depth (prefilter_reach_bricks)
    if constexpr (kBlur) {
      kr = p.patient_to_index.vector(p.camera.right) * p.camera.pixel_pitch;
      ku = p.patient_to_index.vector(p.camera.up) * p.camera.pixel_pitch;
      axis_reach = 0.5f * maxf(maxf(fabsf(kr.x) + fabsf(ku.x), fabsf(kr.y) + fabsf(ku.y)), fabsf(kr.z) + fabsf(ku.z));
      if constexpr (kPrefiltered) kernel_voxels = sqrtf(length(kr) * length(ku));
    }
    // Bricks the blur can reach over a stretch whose ends have blur levels n_a and n_b (see dof_reach_bricks).
    auto reach_bricks = [&](int n_a, int n_b, float Lp_far) {
      if constexpr (kPrefiltered) return prefilter_reach_bricks(n_a, n_b, Lp_far, kernel_voxels, vol.prefilter_support());
      else return dof_reach_bricks(n_a, n_b, Lp_far, axis_reach);
    };
    // In an empty brick that a DoF kernel can still reach from a visible one ("shell"), every sample first looks up
    // its own brick: one whose brick is empty has opacity exactly 0 and the empty-space colour, so it needs no
    // fetch and no TF lookup, and the image does not change.
    bool shell = false;
    auto fetchable = [&](Vec3 xs) { return !(shell && brick_distance(skip, xs) > 0) && inside_visible(p, xs); };
    auto sample_or_empty = [&](Vec3 xs, float dss) -> Sample {
      if (!fetchable(xs)) return empty_sample(p);
      return sample_at<Sampler, Shade, CountStats, /*KnownInside=*/true>(p, vol, tf, xs, dss, cnt);  // tested just now
    };
    // The two points of a centrally reflected step, exactly as two sample_or_empty calls would take them, but
    // both fetches are issued before either is classified: a GPU thread then waits out one texture latency per
    // step instead of two in a row.
    auto sample_pair = [&](Vec3 xa, Vec3 xb, float dss, Sample& sa, Sample& sb) {
      const bool fa = fetchable(xa), fb = fetchable(xb);
      float va = 0.f, vb = 0.f;
      if (fa) va = vol.sample(xa);
      if (fb) vb = vol.sample(xb);
      if constexpr (CountStats) cnt.fetches += uint64_t(fa) + uint64_t(fb);
      sa = fa ? finish_sample<Sampler, Shade>(p, vol, tf, xa, va, dss) : empty_sample(p);
      sb = fb ? finish_sample<Sampler, Shade>(p, vol, tf, xb, vb, dss) : empty_sample(p);
    };
    // Segment boundaries come from the index alone, b(s) = (kf + s + jitter - 1/2) * step, so neighbouring
    // segments share their boundary float exactly and the lengths telescope to t1 - t0 even 10^4 steps out.
    const float shift = jitter - 0.5f;
    // DoF alone knows the blur level from the depth before fetching anything.
    constexpr bool kDepthOnly = kBlur && Dof && !Tfbb;
    // The prefiltered estimator strides through blurred stretches, m segments of the grid a read (PrefilterStride);
    // every other method takes one segment a step.
    PrefilterStride stride;
    bool striding = false;
    if constexpr (kPrefiltered && kDepthOnly) {
      striding = p.prefilter_max_stride > 1 && vol.prefilter_levels() > 0;
      stride = PrefilterStride::make(depth_blur, step * ray.cos_theta, shift, kernel_voxels, length(ray.dir_i) * step,
                                     p.prefilter_max_stride);
      if (striding) kf = float(stride.start_of(int(kf)));  // the march begins at a stride's start
    }
    for (int s = 0, m = 1; s < p.max_steps; s += m) {
      if constexpr (kPrefiltered && kDepthOnly) m = striding ? stride.segments_from(int(kf) + s) : 1;
      const float ga = (kf + float(s) + shift) * step, gb = (kf + float(s + m) + shift) * step;
      const float ta = maxf(ga, ray.t0), tb = minf(gb, ray.t1);
      if (ta >= t_end) break;
      if (!(tb > ta)) continue;
      // A segment the ray's ends do not clip is m whole steps: its float length gb - ga differs from that only by
      // the rounding of its two boundaries (so it almost never equals it), and taking the steps themselves lets
      // a one-segment step use the frame's per-step opacity table instead of an exponential. The lengths still
      // add up to t1 - t0 to within the rounding of the two outermost boundaries.
      const float ds = (ta == ga && tb == gb) ? step * float(m) : tb - ta, t = 0.5f * (ta + tb);
      Vec3 x = ray.origin_i + ray.dir_i * t;
      int n_depth = 1;
      if constexpr (kBlur && Dof) n_depth = depth_blur.level(t * ray.cos_theta);
      // The centre's own segment: clipped to the unwidened interval on DoF rays (see in_t0 above).
      float ca = ta, cb = tb;
      if constexpr (kBlur && Dof) {
        ca = maxf(ta, in_t0);
        cb = minf(tb, in_t1);
      }
      const bool centre_clipped = cb > ca && (ca != ta || cb != tb);
      // Inside a visible brick nothing can be skipped until the ray leaves it: look the grid up once per brick.
      if (skip.distance && t >= t_visible_until) {
        int d = brick_distance(skip, x);
        // A straddling segment's clipped centre may sit in another brick than x: it must be empty too.
        if (centre_clipped && brick_distance(skip, ray.origin_i + ray.dir_i * (0.5f * (ca + cb))) == 0) d = 0;
        if (d > 0) {
          // The brick is empty. Jump past it when no step until then can sample anything visible: without blur
          // always; with DoF when the nearest visible brick lies beyond the kernel's reach at every depth up to the
          // exit (dof_reach_bricks). The jump goes on through every brick within Chebyshev distance k of this one
          // while d - k still exceeds the reach: those are all empty and too far from anything visible.
          const float t_exit = brick_exit(x, ray.origin_i, ray.dir_i, t);
          int reach = 0;
          if constexpr (kBlur && Dof)
            reach = reach_bricks(n_depth, depth_blur.level(t_exit * ray.cos_theta), t_exit * ray.cos_theta);
          if (d > reach) {
            float t_jump = t_exit;
            int k = d - 1 - reach;
            if (k > 0) {
              float t_far = brick_exit(x, ray.origin_i, ray.dir_i, t, k);
              if constexpr (kBlur && Dof) {
                // The reach may be larger at the far end of the longer jump: shrink k to what holds there too (a
                // shorter jump's reach is at most the larger of the two ends already checked).
                const int reach_far =
                    reach_bricks(n_depth, depth_blur.level(t_far * ray.cos_theta), t_far * ray.cos_theta);
                const int k_far = d - 1 - reach_far;
                if (k_far < k) {
                  k = k_far;
                  t_far = k > 0 ? brick_exit(x, ray.origin_i, ray.dir_i, t, k) : t_exit;
                }
              }
              t_jump = maxf(t_far, t_exit);
            }
            // Resume at the segment that holds t_jump (a striding march at the start of the stride that holds it,
            // so it takes the strides of a march that never jumped); the loop adds m.
            int next = int(ceilf(t_jump / step - jitter - kf));
            if constexpr (kPrefiltered && kDepthOnly)
              if (striding) next = stride.start_of(int(kf) + next) - int(kf);
            s = (next > s + m ? next : s + m) - m;
            continue;
          }
          // Within the kernel's reach: march the brick without looking the grid up again at every step.
          shell = true;
          t_visible_until = t_exit;
        } else {
          shell = false;
          if (!centre_clipped) t_visible_until = brick_exit(x, ray.origin_i, ray.dir_i, t);
        }
      }
      if constexpr (CountStats) ++cnt.steps;
      auto centre_sample = [&]() -> Sample {
        if (!(cb > ca)) return empty_sample(p);
        const Vec3 xc = ray.origin_i + ray.dir_i * (0.5f * (ca + cb));
        if (shell && brick_distance(skip, xc) != 0) return empty_sample(p);
        // Without blur the ray's interval lies inside the crop box and clip planes (setup_ray), so the centre
        // needs no inside test; blurred rays also march through the margin outside.
        return sample_at<Sampler, Shade, CountStats, !kBlur>(p, vol, tf, xc, centre_clipped ? cb - ca : ds, cnt);
      };
      // A blurred DoF-only step needs no centre sample.
      Sample centre = empty_sample(p);
      if (!kDepthOnly || n_depth == 1) centre = centre_sample();
      Sample out = centre;
      int coded_level = 1;  // the blur level FBCC codes: 1 without blur
      if constexpr (kBlur) {
        float Lp = t * ray.cos_theta;
        int n = 1;
        if constexpr (Dof && Tfbb) n = combined_blur_level(centre.blur, n_depth);
        else if constexpr (Dof) n = n_depth;
        else n = centre.blur > p.lens.n_max ? p.lens.n_max : centre.blur;
        coded_level = n;
        if (n > 1) {
          Vec3 pr = kr * Lp, pu = ku * Lp;  // one pixel of lateral offset at this depth
          if constexpr (K == KernelSampling::FullKernel) {
            Vec3 csum{0, 0, 0};
            float asum = 0.f;
            const float inv_n = 1.f / float(n);
            for (int j = 0; j < n; ++j)
              for (int i = 0; i < n; ++i) {
                Vec3 xk = x + kernel_offset(i * n + j, n, inv_n, pr, pu);
                if constexpr (CountStats) ++cnt.kernel_fetches;
                Sample sk = sample_or_empty(xk, ds);
                csum = csum + sk.c;
                asum += sk.a;
              }
            float inv = 1.f / float(n * n);
            out.c = csum * inv;
            out.a = asum * inv;
          } else if constexpr (kPrefiltered) {
            // One fetch from the classified pyramid stands for the kernel's mean (prefilter.h). It is read in every
            // brick the ray marches, shell or not: its footprint reaches the visible bricks nearby.
            const float footprint = prefilter_footprint(n, kernel_voxels * Lp);
            const float lod = vol.prefilter_levels() > 0 ? log2f(footprint) : 0.f;
            Sample f = empty_sample(p);
            // Farther outside the crop box than the read's reach (the DoF margin), the pyramid holds only zeros.
            const float r = prefilter_reach_voxels(footprint, vol.prefilter_support());
            const bool near_visible = x.x > p.crop_lo.x - r && x.y > p.crop_lo.y - r && x.z > p.crop_lo.z - r &&
                                      x.x < p.crop_hi.x + r && x.y < p.crop_hi.y + r && x.z < p.crop_hi.z + r;
            if (lod > 0.f && near_visible) {
              if constexpr (CountStats) ++cnt.fetches, ++cnt.kernel_fetches;
              const Vec4 m = vol.sample_prefiltered(x, lod - 1.f);
              const float a = clampf(m.w, 0.f, 1.f);  // a mean of opacities; the GPU's half floats may round past 1
              // A clipped segment: the segment-length law of the mean opacity, 1 - (1 - a)^(ds / step).
              f.a = ds == step ? a : -expm1f(log1pf(-a) * (ds / step));
              f.c = {m.x + p.empty_rgba.x, m.y + p.empty_rgba.y, m.z + p.empty_rgba.z};
              if constexpr (Shade) {
                if (f.a > 0.f) f.c = shade(p, vol, x, f.c, Vec3{});
              }
            }
            if (lod < 1.f) {
              // Under two voxels of footprint: the sharp centre blended with level 1, as a mip read between
              // levels 0 and 1 would be.
              if constexpr (kDepthOnly) centre = centre_sample();
              const float w = maxf(lod, 0.f);
              f.c = centre.c * (1.f - w) + f.c * w;
              f.a = lerpf(centre.a, f.a, w);
            }
            out.c = f.c;
            out.a = f.a;
          } else {
            int e;
            float inv_n;
            if constexpr (K == KernelSampling::Random) {
              e = int(rng.next() % uint32_t(n * n));
              inv_n = 1.f / float(n);
            } else if constexpr (K == KernelSampling::StochasticCoherent) {
              e = coherent.next(n, int(kf) + s, tile_seed, tabs);
              inv_n = coherent.inv_n;
            } else {
              e = window.next(n, rng, tabs);
              inv_n = window.inv_n;
            }
            Vec3 off = kernel_offset(e, n, inv_n, pr, pu);
            if constexpr (CountStats) ++cnt.kernel_fetches;
            if constexpr (K == KernelSampling::StochasticNoReflection) {
              const Sample s1 = sample_or_empty(x + off, ds);
              out.c = s1.c;
              out.a = s1.a;
            } else {
              // Central reflection: the point reflection of the kernel point through A'; RGBA averaged.
              if constexpr (CountStats) ++cnt.kernel_fetches;
              Sample s1, s2;
              sample_pair(x + off, x - off, ds, s1, s2);
              out.c = (s1.c + s2.c) * 0.5f;
              out.a = 0.5f * (s1.a + s2.a);
            }
          }
        } else {
          window.close();
        }
      }
      // A transparent step adds exactly nothing (its weight is 0): it is neither chroma coded nor composited, so
      // most steps of a sparse scene skip FBCC, and the image is the same.
      if (!(out.a > 0.f)) continue;
      if (p.fbcc.on()) out.c = p.fbcc.code(out.c, coded_level);
      float w = (1.f - acc.w) * out.a;
      acc.x += w * out.c.x;
      acc.y += w * out.c.y;
      acc.z += w * out.c.z;
      acc.w += w;
      if (acc.w >= p.early_termination) break;
    }
  }
  float rest = 1.f - acc.w;
  return {acc.x + rest * p.background.x, acc.y + rest * p.background.y, acc.z + rest * p.background.z,
          acc.w + rest * p.background.w};
}

// The machine's ceiling for the bench: the same rays and steps, nothing but trilinear fetches.
template <class Sampler>
FDVR_HD float cast_ray_fetch_only(const RenderParams& p, const Sampler& vol, int px, int py, uint64_t& steps) {
  Ray ray = setup_ray(p, px, py, false);
  float sum = 0.f;
  if (ray.t1 > ray.t0) {
    float kf = ceilf(ray.t0 / p.step_mm);
    for (int s = 0; s < p.max_steps; ++s) {
      float t = (kf + float(s)) * p.step_mm;
      if (t > ray.t1) break;
      sum += vol.sample(ray.origin_i + ray.dir_i * t);
      ++steps;
    }
  }
  return sum;
}

}  // namespace fdvr
