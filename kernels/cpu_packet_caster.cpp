// The packet caster (cpu_packet.h): one ray per SIMD lane, compiled by Highway for several targets (AVX-512,
// AVX2, SSE4, scalar) and dispatched at run time. A packet is a small block of neighbouring pixels
// (4 x 4 on AVX-512, 4 x 2 on AVX2), so its lanes walk through nearby cells and bricks.
//
// Each lane follows the reference caster (raycast.h cast_ray, full focus) step for step: its own jitter and step
// index, segment lengths clipped to its interval, its own brick lookups and jumps, its own early termination;
// the packet ends when every lane has. What differs is how a sample is fetched and classified:
// - trilinear from the 16-bit copy: one 32-bit gather returns both x-neighbours of a cell corner, so a sample is
//   4 gathers; a lane still in the cell of its last fetch reuses its corners (masked gathers skip it);
// - the transfer table is indexed by the sample's code directly (DirectTable): 4 gathers, no interpolation;
// - the clipped first and last segment of a ray take 1 - exp(-sigma ds) like the reference.
// x86 targets: AVX-512 (AVX3), AVX2, SSE4 and the scalar baseline (SSSE3 would only lengthen the build); on
// Arm, Highway's own set (NEON).
#ifndef HWY_DISABLED_TARGETS
#define HWY_DISABLED_TARGETS HWY_SSSE3
#endif
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels/cpu_packet_caster.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include <cmath>

#include "kernels/cpu_packet.h"
#include "kernels/raycast.h"

HWY_BEFORE_NAMESPACE();
namespace fdvr {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

constexpr size_t kMaxLanes = HWY_MAX_BYTES / sizeof(float);

// Per-lane ray set-up, exactly as cast_ray does it (scalar: once per ray).
struct LaneRays {
  alignas(64) float ox[kMaxLanes], oy[kMaxLanes], oz[kMaxLanes];
  alignas(64) float dx[kMaxLanes], dy[kMaxLanes], dz[kMaxLanes];
  alignas(64) float t0[kMaxLanes], t1[kMaxLanes], tend[kMaxLanes], kf[kMaxLanes], jit[kMaxLanes];
  int32_t pixel[kMaxLanes];  // -1: no pixel (packet past the image edge)
};

static void setup_lane(const PacketFrame& f, int px, int py, LaneRays& L, size_t l) {
  const RenderParams& p = *f.p;
  L.pixel[l] = -1;
  L.ox[l] = L.oy[l] = L.oz[l] = L.dx[l] = L.dy[l] = L.dz[l] = 0.f;
  L.t0[l] = 0.f;
  L.t1[l] = -1.f;
  L.tend[l] = -1.f;  // a lane that never samples: its first step already lies past the end
  L.kf[l] = 0.f;
  L.jit[l] = 0.f;
  if (px >= p.camera.width || py >= p.camera.height) return;
  const uint32_t pixel = uint32_t(py) * uint32_t(p.camera.width) + uint32_t(px);
  L.pixel[l] = int32_t(pixel);
  Ray ray = setup_ray(p, px, py, false);
  if (!(ray.t1 > ray.t0)) return;
  const float step = p.step_mm, h = 0.5f * step;
  const float jitter =
      p.jitter ? float(hash_u32(pixel ^ hash_u32(p.seed * 0x632be5abu)) >> 8) * (1.f / 16777216.f) : 0.f;
  float kf = ceilf((ray.t0 - h) / step - jitter);
  float t_end = ray.t1;
  if (f.skip.distance) {
    Ray vis = ray;
    clip_to_box(vis, f.skip.visible_lo, f.skip.visible_hi);
    if (!(vis.t1 > vis.t0)) return;
    kf = maxf(kf, floorf(vis.t0 / step - jitter + 0.5f));
    t_end = vis.t1;
  }
  L.ox[l] = ray.origin_i.x;
  L.oy[l] = ray.origin_i.y;
  L.oz[l] = ray.origin_i.z;
  L.dx[l] = ray.dir_i.x;
  L.dy[l] = ray.dir_i.y;
  L.dz[l] = ray.dir_i.z;
  L.t0[l] = ray.t0;
  L.t1[l] = ray.t1;
  L.tend[l] = t_end;
  L.kf[l] = kf;
  L.jit[l] = jitter;
}

// Ray parameter where each lane leaves its brick along one axis (raycast's brick_exit, one axis).
template <class D, class V>
HWY_INLINE V AxisExit(D d, V x, V o, V dir) {
  const V b = hn::Floor(hn::Mul(hn::Add(x, hn::Set(d, 0.5f)), hn::Set(d, 1.f / kBrickSize)));
  const V face = hn::Sub(hn::Mul(hn::IfThenElse(hn::Gt(dir, hn::Zero(d)), hn::Add(b, hn::Set(d, 1.f)), b),
                                 hn::Set(d, float(kBrickSize))),
                         hn::Set(d, 0.5f));
  const auto parallel = hn::Lt(hn::Abs(dir), hn::Set(d, 1e-20f));
  const V safe_dir = hn::IfThenElse(parallel, hn::Set(d, 1.f), dir);
  return hn::IfThenElse(parallel, hn::Set(d, 3.0e38f), hn::Div(hn::Sub(face, o), safe_dir));
}

// Brick coordinate of each lane along one axis, clamped to the grid; `outside` gathers how far it was clamped.
template <class D, class V>
HWY_INLINE V AxisBrick(D d, V x, int bricks, V& outside) {
  const V b = hn::Floor(hn::Mul(hn::Add(x, hn::Set(d, 0.5f)), hn::Set(d, 1.f / kBrickSize)));
  const V c = hn::Min(hn::Max(b, hn::Zero(d)), hn::Set(d, float(bricks - 1)));
  outside = hn::Max(outside, hn::Abs(hn::Sub(b, c)));
  return c;
}

// 32-bit loads at byte offsets for the lanes in m; the other lanes keep `old`. AVX-512 and AVX2 have masked
// gathers that load nothing for masked-off lanes (Highway 1.0 has no such op); elsewhere a full gather and a blend.
template <class M, class VI>
HWY_INLINE VI MaskedGatherOffset(M m, VI old, const int32_t* base, VI off) {
#if HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL
  return VI{_mm512_mask_i32gather_epi32(old.raw, m.raw, off.raw, base, 1)};
#elif HWY_TARGET == HWY_AVX2
  const hn::DFromV<VI> di;
  return VI{_mm256_mask_i32gather_epi32(old.raw, base, off.raw, hn::VecFromMask(di, m).raw, 1)};
#else
  const hn::DFromV<VI> di;
  return hn::IfThenElse(m, hn::GatherOffset(di, base, off), old);
#endif
}

static uint64_t TracePacket(const PacketFrame& f, const LaneRays& L) {
  const hn::ScalableTag<float> d;
  const hn::RebindToSigned<decltype(d)> di;
  const hn::RebindToUnsigned<decltype(d)> du;
  using VF = hn::Vec<decltype(d)>;
  using VI = hn::Vec<decltype(di)>;
  const size_t N = hn::Lanes(d);
  const RenderParams& p = *f.p;
  const Volume16& vol = *f.vol;
  const DirectTable& tab = *f.table;

  const VF ox = hn::Load(d, L.ox), oy = hn::Load(d, L.oy), oz = hn::Load(d, L.oz);
  const VF dx = hn::Load(d, L.dx), dy = hn::Load(d, L.dy), dz = hn::Load(d, L.dz);
  const VF t0 = hn::Load(d, L.t0), t1 = hn::Load(d, L.t1), tend = hn::Load(d, L.tend);
  const VF kf = hn::Load(d, L.kf), jit = hn::Load(d, L.jit);
  const VF one = hn::Set(d, 1.f), zero = hn::Zero(d), half = hn::Set(d, 0.5f);
  const VF step = hn::Set(d, p.step_mm), shift = hn::Sub(jit, half);
  const VF max_s = hn::Set(d, float(p.max_steps)), et = hn::Set(d, p.early_termination);
  const VF xmax = hn::Set(d, float(vol.nx - 1)), ymax = hn::Set(d, float(vol.ny - 1)),
           zmax = hn::Set(d, float(vol.nz - 1));
  const VI row = hn::Set(di, int32_t(vol.row)), slice = hn::Set(di, int32_t(vol.slice));
  const VI row2 = hn::Set(di, int32_t(2 * vol.row)), slice2 = hn::Set(di, int32_t(2 * vol.slice));
  const VI lo16 = hn::Set(di, 0xFFFF), last_bin = hn::Set(di, kDirectTableSize - 1);
  const VF code_to_bin = hn::Set(d, 1.f / float(1 << kDirectTableShift));
  // Plain pointers, loaded once: the compiler cannot keep vector members in registers across the stores below.
  const int32_t* const codes = reinterpret_cast<const int32_t*>(vol.codes.data());
  const float* const tab_alpha = tab.alpha.data();
  const float* const tab_sigma = tab.sigma.data();
  const float* const tab_r = tab.r.data();
  const float* const tab_g = tab.g.data();
  const float* const tab_b = tab.b.data();
  const int32_t* const bricks = f.brick_distance;
  const bool skipping = f.skip.distance != nullptr;
  const int nbx = f.skip.bricks.x, nby = f.skip.bricks.y, nbz = f.skip.bricks.z;

  VF s = zero, tvis = hn::Set(d, -1.f);
  VF ar = zero, ag = zero, ab = zero, aa = zero;
  auto alive = hn::Gt(tend, zero);  // lanes with a ray that reaches something to sample
  VI prev_base = hn::Set(di, -1);
  VI g00 = hn::Zero(di), g10 = g00, g01 = g00, g11 = g00;  // per lane: the two x-neighbours of 4 cell corners
  uint64_t steps = 0;
  alignas(64) float sig_l[kMaxLanes], ds_l[kMaxLanes], a_l[kMaxLanes];

  for (;;) {
    const VF sk = hn::Add(kf, s);
    const VF ga = hn::Mul(hn::Add(sk, shift), step), gb = hn::Mul(hn::Add(hn::Add(kf, hn::Add(s, one)), shift), step);
    const VF ta = hn::Max(ga, t0), tb = hn::Min(gb, t1);
    alive = hn::And(hn::AndNot(hn::Ge(ta, tend), alive), hn::Lt(s, max_s));
    if (hn::AllFalse(d, alive)) break;
    auto valid = hn::And(alive, hn::Gt(tb, ta));
    // An unclipped segment is one whole step (raycast.h says why); only the ray's clipped ends keep their length.
    const auto unclipped = hn::And(hn::Eq(ta, ga), hn::Eq(tb, gb));
    const VF ds = hn::IfThenElse(unclipped, step, hn::Sub(tb, ta)), t = hn::Mul(half, hn::Add(ta, tb));
    const VF x = hn::Add(ox, hn::Mul(dx, t)), y = hn::Add(oy, hn::Mul(dy, t)), z = hn::Add(oz, hn::Mul(dz, t));

    // Empty-space skipping: a lane past the end of its last visible brick looks its brick up; in an empty
    // brick it jumps to the brick's exit and takes no sample this round.
    if (skipping) {
      const auto check = hn::And(valid, hn::Ge(t, tvis));
      if (!hn::AllFalse(d, check)) {
        VF outside = zero;
        const VF bx = AxisBrick(d, x, nbx, outside), by = AxisBrick(d, y, nby, outside),
                 bz = AxisBrick(d, z, nbz, outside);
        VI idx = hn::Add(hn::Mul(hn::Add(hn::Mul(hn::ConvertTo(di, bz), hn::Set(di, nby)), hn::ConvertTo(di, by)),
                                 hn::Set(di, nbx)),
                         hn::ConvertTo(di, bx));
        idx = hn::IfThenElseZero(hn::RebindMask(di, check), idx);
        const VF dist = hn::Max(hn::ConvertTo(d, hn::GatherIndex(di, bricks, idx)), outside);
        const auto empty = hn::And(check, hn::Gt(dist, zero));
        const VF texit = hn::Max(hn::Min(hn::Min(AxisExit(d, x, ox, dx), AxisExit(d, y, oy, dy)),
                                         hn::Min(AxisExit(d, z, oz, dz), hn::Set(d, 3.0e38f))),
                                 t);
        const VF s_next = hn::Ceil(hn::Sub(hn::Sub(hn::Div(texit, step), jit), kf));
        s = hn::IfThenElse(hn::And(empty, hn::Gt(s_next, s)), hn::Sub(s_next, one), s);
        tvis = hn::IfThenElse(hn::AndNot(empty, check), texit, tvis);
        valid = hn::AndNot(empty, valid);
      }
    }

    if (!hn::AllFalse(d, valid)) {
      const VF xc = hn::Min(hn::Max(x, zero), xmax), yc = hn::Min(hn::Max(y, zero), ymax),
               zc = hn::Min(hn::Max(z, zero), zmax);
      const VI i0 = hn::ConvertTo(di, xc), j0 = hn::ConvertTo(di, yc), k0 = hn::ConvertTo(di, zc);
      const VF fx = hn::Sub(xc, hn::ConvertTo(d, i0)), fy = hn::Sub(yc, hn::ConvertTo(d, j0)),
               fz = hn::Sub(zc, hn::ConvertTo(d, k0));
      const auto valid_i = hn::RebindMask(di, valid);
      const VI base = hn::IfThenElseZero(valid_i, hn::Add(hn::Add(i0, hn::Mul(j0, row)), hn::Mul(k0, slice)));
      // Cell reuse along each ray: a lane fetches its cell's corners only when it has moved to another cell
      // since its last fetch; the other lanes keep theirs (a masked gather loads nothing for them).
      const auto changed = hn::And(valid_i, hn::Ne(base, prev_base));
      if (!hn::AllFalse(di, changed)) {
        const VI off = hn::Add(base, base);  // byte offsets of 16-bit codes
        g00 = MaskedGatherOffset(changed, g00, codes, off);
        g10 = MaskedGatherOffset(changed, g10, codes, hn::Add(off, row2));
        g01 = MaskedGatherOffset(changed, g01, codes, hn::Add(off, slice2));
        g11 = MaskedGatherOffset(changed, g11, codes, hn::Add(off, hn::Add(slice2, row2)));
        prev_base = hn::IfThenElse(changed, base, prev_base);
      }
      auto lo = [&](VI g) { return hn::ConvertTo(d, hn::And(g, lo16)); };
      auto hi = [&](VI g) { return hn::ConvertTo(d, hn::BitCast(di, hn::ShiftRight<16>(hn::BitCast(du, g)))); };
      auto lerp = [&](VF a, VF b, VF w) { return hn::Add(a, hn::Mul(hn::Sub(b, a), w)); };
      const VF c00 = lerp(lo(g00), hi(g00), fx), c10 = lerp(lo(g10), hi(g10), fx), c01 = lerp(lo(g01), hi(g01), fx),
               c11 = lerp(lo(g11), hi(g11), fx);
      const VF code = lerp(lerp(c00, c10, fy), lerp(c01, c11, fy), fz);
      const VI bin = hn::IfThenElseZero(valid_i, hn::Min(hn::ConvertTo(di, hn::Mul(code, code_to_bin)), last_bin));
      VF a = hn::GatherIndex(d, tab_alpha, bin);
      const VF r = hn::GatherIndex(d, tab_r, bin), g = hn::GatherIndex(d, tab_g, bin),
               b = hn::GatherIndex(d, tab_b, bin);
      // The clipped first and last segments: opacity from the extinction and their own length.
      const auto clipped = hn::And(valid, hn::Ne(ds, step));
      if (!hn::AllFalse(d, clipped)) {
        hn::Store(hn::GatherIndex(d, tab_sigma, bin), d, sig_l);
        hn::Store(ds, d, ds_l);
        hn::Store(hn::IfThenElse(clipped, hn::Set(d, -1.f), a), d, a_l);
        for (size_t l = 0; l < N; ++l)
          if (a_l[l] == -1.f) a_l[l] = -expm1f(-sig_l[l] * ds_l[l]);
        a = hn::Load(d, a_l);
      }
      a = hn::IfThenElseZero(valid, a);
      const VF w = hn::Mul(hn::Sub(one, aa), a);
      ar = hn::Add(ar, hn::Mul(w, r));
      ag = hn::Add(ag, hn::Mul(w, g));
      ab = hn::Add(ab, hn::Mul(w, b));
      aa = hn::Add(aa, w);
      alive = hn::AndNot(hn::Ge(aa, et), alive);
      steps += hn::CountTrue(d, valid);
    }
    s = hn::Add(s, one);
  }

  // Background behind what is left of each ray.
  alignas(64) float out_r[kMaxLanes], out_g[kMaxLanes], out_b[kMaxLanes], out_a[kMaxLanes];
  const VF rest = hn::Sub(one, aa);
  hn::Store(hn::Add(ar, hn::Mul(rest, hn::Set(d, p.background.x))), d, out_r);
  hn::Store(hn::Add(ag, hn::Mul(rest, hn::Set(d, p.background.y))), d, out_g);
  hn::Store(hn::Add(ab, hn::Mul(rest, hn::Set(d, p.background.z))), d, out_b);
  hn::Store(hn::Add(aa, hn::Mul(rest, hn::Set(d, p.background.w))), d, out_a);
  for (size_t l = 0; l < N; ++l)
    if (L.pixel[l] >= 0) f.out[L.pixel[l]] = {out_r[l], out_g[l], out_b[l], out_a[l]};
  return steps;
}

uint64_t RenderTile(const PacketFrame& f, int x0, int y0, int x1, int y1) {
  const hn::ScalableTag<float> d;
  const int N = int(hn::Lanes(d));
  const int pw = N >= 4 ? 4 : N, ph = N / pw;  // packet shape in pixels
  const int W = f.p->camera.width, H = f.p->camera.height;
  LaneRays L;
  uint64_t steps = 0;
  for (int py = y0; py < y1 && py < H; py += ph)
    for (int px = x0; px < x1 && px < W; px += pw) {
      for (int l = 0; l < N; ++l) setup_lane(f, px + l % pw, py + l / pw, L, size_t(l));
      steps += TracePacket(f, L);
    }
  return steps;
}

const char* TargetHere() { return hwy::TargetName(HWY_TARGET); }

}  // namespace HWY_NAMESPACE
}  // namespace fdvr
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace fdvr {

HWY_EXPORT(RenderTile);
HWY_EXPORT(TargetHere);

uint64_t render_packet_tile(const PacketFrame& f, int x0, int y0, int x1, int y1) {
  return HWY_DYNAMIC_DISPATCH(RenderTile)(f, x0, y0, x1, y1);
}

std::string packet_caster_target() { return HWY_DYNAMIC_DISPATCH(TargetHere)(); }

std::vector<int64_t> packet_caster_targets() {
  std::vector<int64_t> out;
  // HWY_TARGETS here is what this file was compiled for (with HWY_DISABLED_TARGETS applied).
  for (int64_t t = HWY_TARGETS & hwy::SupportedTargets(); t != 0; t &= t - 1) out.push_back(t & -t);
  return out;
}

}  // namespace fdvr
#endif
