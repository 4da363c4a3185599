// Kernel-point permutations for stochastic neighbourhood sampling (design section 3, thesis Algorithm 3.1).
#pragma once

#include <cstdint>

#include "common.h"

namespace fdvr {

// The thesis's table: 732 primes, all larger than n_max^2 (between 1000 and 7000 for n_max <= 31).
constexpr int kPrimeCount = 732;
constexpr int kMaxKernel = 64;  // largest n_max supported; S holds kMaxKernel^2 entries

// Marsaglia's multiply-with-carry generator (two 16-bit lags), seeded uniquely per ray and frame.
struct Mwc {
  uint32_t z, w;
  FDVR_HD uint32_t next() {
    z = 36969u * (z & 65535u) + (z >> 16);
    w = 18000u * (w & 65535u) + (w >> 16);
    return (z << 16) + w;
  }
};

FDVR_HD FDVR_INLINE uint32_t hash_u32(uint32_t x) {  // lowbias32 finalizer: every input bit affects every output bit
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}

// A per-ray, per-frame generator. z and w must avoid 0 and the generator's fixed points, so they are
// forced into ranges that exclude them.
FDVR_HD FDVR_INLINE Mwc make_ray_rng(uint32_t pixel, uint32_t frame, uint32_t seed) {
  uint32_t h1 = hash_u32(pixel * 0x9e3779b9u ^ hash_u32(seed ^ 0x85ebca6bu));
  uint32_t h2 = hash_u32(h1 ^ hash_u32(frame * 0xc2b2ae35u + 0x27d4eb2fu));
  Mwc g;
  g.z = (h2 % 0x9068fffeu) + 1u;           // in [1, 0x9068fffe]
  g.w = (hash_u32(h2 ^ 0x68e31da4u) % 0x464ffffeu) + 1u;  // in [1, 0x464ffffe]
  return g;
}

// Tables shared by all rays; built once on the host (see build_sampling_tables) and uploaded.
struct SamplingTables {
  const uint16_t* S = nullptr;  // kMaxKernel^2 entries: for every n, S[0..n^2) is a permutation of 0..n^2-1
  const uint32_t* P = nullptr;  // kPrimeCount primes > n_max^2
};

// One window of n^2 steps: which kernel element is used at window-local step t (0-based).
//   index = (S[((t + 1) * p) % n^2] + r2) % n^2; element = S[index]
// Because p is a prime larger than n^2, (t+1)*p mod n^2 runs through every residue once per window, and
// S restricted to [0, n^2) is a permutation, so every element appears exactly once.
struct KernelWindow {
  int n = 1;        // kernel size of the current window; 1 = no window open
  int t = 0;        // steps taken in this window
  uint32_t nn = 1;  // n^2
  uint32_t q = 0;   // ((t + 1) * p) mod n^2, kept incrementally
  uint32_t pm = 0;  // p mod n^2
  uint32_t r2m = 0; // r2 mod n^2
  float inv_n = 1.f;  // 1 / float(n), for kernel_offset

  // Returns the element (0..n^2-1) for the next step at kernel size n_new, opening a new window when the
  // previous one is full or the kernel size changed (the rest of the old window is abandoned). The moduli are
  // kept incrementally ((t+1) p mod n^2 grows by p mod n^2 each step), which is the formula above exactly but
  // without an integer division per step.
  FDVR_HD FDVR_INLINE int next(int n_new, Mwc& rng, const SamplingTables& tabs) {
    if (n_new != n || uint32_t(t) >= nn) {
      n = n_new;
      inv_n = 1.f / float(n_new);
      nn = uint32_t(n_new * n_new);
      t = 0;
      pm = tabs.P[rng.next() % uint32_t(kPrimeCount)] % nn;
      r2m = rng.next() % nn;
      q = 0;
    }
    q += pm;
    if (q >= nn) q -= nn;
    uint32_t idx = uint32_t(tabs.S[q]) + r2m;
    if (idx >= nn) idx -= nn;
    ++t;
    return tabs.S[idx];
  }
  FDVR_HD void close() { n = 1; t = 0; nn = 1; inv_n = 1.f; }
};

// The pixel tile that one warp of the CUDA backend covers: its blocks are w x (128 / w) threads, x fastest, so each
// warp is a w x h tile. 16 x 2 under half a megapixel, 8 x 4 from there on: the squarer tile's rays share more
// texels a step where an image has many rays. On one H100 (results/gpu-h100-2026-12-22-warp-tile and
// results/gpu-h100-2026-12-22-warp-tile-sizes), 8 x 4 against 16 x 2:
// - 512x512: 0.93-1.20x the time (fetch-only 1.16-1.20x, full focus up to 1.13x);
// - 768x768 and 1280x720: DoF and the full pipeline 0.91-0.99x, full focus 1.00-1.08x;
// - 1024x1024 to 3840x2160: 0.91-1.02x;
// - on 16 SMs (the embedded proxy) 0.89-0.95x at every size from 768x768 on, 512x512 not measured.
// So the line lies between 512x512 (262,144 pixels) and 960x540 (518,400, the kiosk's half-scale 1080p frame).
constexpr int64_t kSquareWarpTilePixels = 500000;
struct WarpTile {
  int w, h;
};
FDVR_HD FDVR_INLINE WarpTile warp_tile(int width, int height) {
  return int64_t(width) * int64_t(height) >= kSquareWarpTilePixels ? WarpTile{8, 4} : WarpTile{16, 2};
}

// The warp-coherent variant of the windows (a bench method of its own, "stochastic-coherent"): every ray of one pixel
// tile (warp_tile: one warp of the CUDA backend) draws the same kernel element at the same depth
// shell, so a warp's kernel fetches stay as coherent as full-focus fetches. Windows are aligned to the global step
// index g (the depth shell; segment centres are index * step for every ray): window k holds g in [k n^2, (k+1) n^2)
// and takes its prime and offset from a hash of (tile seed, k, n) instead of the ray's generator. Along each ray
// every full window still uses each of the n^2 elements once; what changes is that neighbouring pixels of a tile
// share their draws, so their errors are correlated (tile-shaped noise) where the thesis's are independent.
struct CoherentWindow {
  int n = 1;
  int g_last = -2147483647;
  uint32_t nn = 1, w = 0, q = 0, pm = 0, r2m = 0;
  int k = 0;
  float inv_n = 1.f;  // 1 / float(n), for kernel_offset

  FDVR_HD FDVR_INLINE int next(int n_new, int g, uint32_t tile_seed, const SamplingTables& tabs) {
    const uint32_t nnew = uint32_t(n_new * n_new);
    if (n_new == n && g == g_last + 1) {
      ++w;
      q += pm;
      if (q >= nn) q -= nn;
      if (w >= nn) {  // the next window of the same size
        ++k;
        open(tile_seed, tabs);
        w = 0;
        q = pm;
      }
    } else {
      // After a jump or a change of size: the window of g from scratch (floor division, g may be negative).
      n = n_new;
      inv_n = 1.f / float(n_new);
      nn = nnew;
      int kk = g >= 0 ? g / int(nnew) : -((-g + int(nnew) - 1) / int(nnew));
      k = kk;
      w = uint32_t(g - kk * int(nnew));
      open(tile_seed, tabs);
      q = uint32_t((uint64_t(w + 1) * uint64_t(pm)) % uint64_t(nn));
    }
    g_last = g;
    uint32_t idx = uint32_t(tabs.S[q]) + r2m;
    if (idx >= nn) idx -= nn;
    return tabs.S[idx];
  }

 private:
  FDVR_HD FDVR_INLINE void open(uint32_t tile_seed, const SamplingTables& tabs) {
    const uint32_t h = hash_u32(tile_seed ^ hash_u32(uint32_t(k) * 0x9e3779b9u + uint32_t(n) * 0x85ebca6bu));
    pm = tabs.P[h % uint32_t(kPrimeCount)] % nn;
    r2m = hash_u32(h ^ 0x68e31da4u) % nn;
  }
};

// The seed all rays of pixel (px, py)'s warp tile (warp_tile of the width x height image) share, new for every frame.
FDVR_HD FDVR_INLINE uint32_t coherent_tile_seed(int px, int py, int width, int height, uint32_t frame, uint32_t seed) {
  const WarpTile t = warp_tile(width, height);
  const uint32_t tiles_x = uint32_t(width + t.w - 1) / uint32_t(t.w);
  const uint32_t tile = uint32_t(py / t.h) * tiles_x + uint32_t(px / t.w);
  return hash_u32(tile * 0x27d4eb2fu ^ hash_u32(frame * 0xc2b2ae35u ^ hash_u32(seed ^ 0x165667b1u)));
}

}  // namespace fdvr
