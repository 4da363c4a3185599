// Design section 3: the permutation generator, the seed array S and the prime table P.
#include <gtest/gtest.h>

#include <set>
#include <vector>

#include "kernels/permutation.h"
#include "kernels/sampling_tables.h"

namespace fdvr {
namespace {

TEST(SamplingTables, SeedArrayPrefixesArePermutations) {
  HostSamplingTables t = build_sampling_tables(30);
  for (int n = 1; n <= kMaxKernel; ++n) {
    std::vector<int> seen(size_t(n * n), 0);
    for (int i = 0; i < n * n; ++i) {
      ASSERT_LT(t.S[size_t(i)], n * n) << "n=" << n;
      ++seen[t.S[size_t(i)]];
    }
    for (int v = 0; v < n * n; ++v) ASSERT_EQ(seen[size_t(v)], 1) << "n=" << n << " value " << v;
    // The shell [(n-1)^2, n^2) holds a permutation of those same values.
    for (int i = (n - 1) * (n - 1); i < n * n; ++i) ASSERT_GE(t.S[size_t(i)], (n - 1) * (n - 1));
  }
}

TEST(SamplingTables, PrimesAreTheThesisTable) {
  HostSamplingTables t = build_sampling_tables(30);
  ASSERT_EQ(t.P.size(), size_t(kPrimeCount));
  EXPECT_GT(t.P.front(), 1000u);
  EXPECT_LT(t.P.back(), 7000u);  // 732 primes between 1000 and 7000, as the thesis says
  for (uint32_t p : t.P) {
    for (uint32_t d = 2; d * d <= p; ++d) ASSERT_NE(p % d, 0u) << p << " is not prime";
  }
  // For a larger n_max every prime still exceeds n_max^2, so it is coprime with every n^2.
  HostSamplingTables big = build_sampling_tables(kMaxKernel);
  EXPECT_GT(big.P.front(), uint32_t(kMaxKernel * kMaxKernel));
}

TEST(KernelWindow, EveryFullWindowVisitsEachKernelPointOnce) {
  HostSamplingTables t = build_sampling_tables(30);
  SamplingTables tabs = t.view();
  for (int n = 1; n <= 30; ++n) {
    for (uint32_t seed = 0; seed < 40; ++seed) {
      Mwc rng = make_ray_rng(seed * 7919u + uint32_t(n), seed, 3u);
      KernelWindow w;
      for (int window = 0; window < 3; ++window) {  // consecutive windows, each a full permutation
        std::vector<int> hits(size_t(n * n), 0);
        for (int s = 0; s < n * n; ++s) {
          int e = w.next(n, rng, tabs);
          ASSERT_GE(e, 0);
          ASSERT_LT(e, n * n);
          ++hits[size_t(e)];
        }
        for (int e = 0; e < n * n; ++e) ASSERT_EQ(hits[size_t(e)], 1) << "n=" << n << " seed=" << seed << " element " << e;
      }
    }
  }
}

// Reproduces the window's draws independently from the formula of Algorithm 3.1.
std::vector<int> reference_window(int n, Mwc& rng, const HostSamplingTables& t) {
  uint32_t nn = uint32_t(n * n);
  uint32_t p = t.P[rng.next() % uint32_t(kPrimeCount)];
  uint32_t r2 = rng.next();
  std::vector<int> out;
  for (uint32_t s = 0; s < nn; ++s) {
    uint64_t index = (uint64_t(t.S[((s + 1) * p) % nn]) + r2) % nn;
    out.push_back(t.S[index]);
  }
  return out;
}

TEST(KernelWindow, TransitionAbandonsTheWindowAndStartsTheNewOneAtItsFirstElement) {
  HostSamplingTables t = build_sampling_tables(30);
  SamplingTables tabs = t.view();
  for (uint32_t seed = 1; seed < 50; ++seed) {
    for (int cut = 1; cut < 9; ++cut) {
      Mwc rng = make_ray_rng(seed, 0, 9), ref = rng;
      KernelWindow w;
      std::vector<int> first = reference_window(3, ref, t);
      for (int s = 0; s < cut; ++s) ASSERT_EQ(w.next(3, rng, tabs), first[size_t(s)]);
      // Blur level changes from 3 to 5 mid-window: a new window of 25 steps starts now.
      std::vector<int> second = reference_window(5, ref, t);
      for (int s = 0; s < 25; ++s) ASSERT_EQ(w.next(5, rng, tabs), second[size_t(s)]) << "step " << s;
      // And a full window of 5 is followed by a fresh window.
      std::vector<int> third = reference_window(5, ref, t);
      ASSERT_EQ(w.next(5, rng, tabs), third[0]);
    }
  }
}

TEST(Mwc, PerRaySeedsDiffer) {
  std::set<uint64_t> starts;
  for (uint32_t px = 0; px < 2000; ++px) {
    Mwc g = make_ray_rng(px, 0, 1);
    ASSERT_NE(g.z, 0u);
    ASSERT_NE(g.w, 0u);
    starts.insert((uint64_t(g.z) << 32) | g.w);
  }
  EXPECT_EQ(starts.size(), 2000u);
  Mwc a = make_ray_rng(5, 0, 1), b = make_ray_rng(5, 1, 1);
  EXPECT_NE(a.next(), b.next()) << "frames of a still view must use new seeds";
}

}  // namespace
}  // namespace fdvr

namespace fdvr {
namespace {

TEST(CoherentWindow, EveryAlignedWindowVisitsEachKernelPointOnce) {
  HostSamplingTables t = build_sampling_tables(30);
  SamplingTables tabs = t.view();
  for (int n : {2, 3, 7, 17, 30}) {
    const int nn = n * n;
    CoherentWindow w;
    // A ray that enters mid-window: from the first aligned window on, each window holds every element once.
    const int start = 5 * nn + nn / 3;
    std::vector<int> seen;
    for (int g = start; g < 9 * nn; ++g) {
      int e = w.next(n, g, 1234u, tabs);
      ASSERT_GE(e, 0);
      ASSERT_LT(e, nn);
      if (g >= 6 * nn) seen.push_back(e);
    }
    for (int k = 0; k < 3; ++k) {
      std::set<int> window(seen.begin() + k * nn, seen.begin() + (k + 1) * nn);
      EXPECT_EQ(int(window.size()), nn) << "n=" << n << " window " << k;
    }
  }
}

TEST(CoherentWindow, RaysOfOneTileDrawTheSameElementAtTheSameDepth) {
  HostSamplingTables t = build_sampling_tables(30);
  SamplingTables tabs = t.view();
  const int n = 13;
  // Two rays of a tile: one enters at g = 40, the other at g = 300 after a jump (skipped steps), and both sample
  // g = 300..700. The element depends on g and the tile only, not on where the ray started.
  CoherentWindow a, b;
  for (int g = 40; g < 300; ++g) a.next(n, g, 99u, tabs);
  int differ = 0, other_tile_differs = 0;
  CoherentWindow c;
  for (int g = 300; g < 700; ++g) {
    int ea = a.next(n, g, 99u, tabs), eb = b.next(n, g, 99u, tabs), ec = c.next(n, g, 100u, tabs);
    differ += ea != eb;
    other_tile_differs += ea != ec;
  }
  EXPECT_EQ(differ, 0);
  EXPECT_GT(other_tile_differs, 300) << "another tile must draw its own permutations";
  // Under half a megapixel a tile is 16 x 2 pixels.
  EXPECT_EQ(coherent_tile_seed(0, 0, 64, 48, 3, 1), coherent_tile_seed(15, 1, 64, 48, 3, 1));
  EXPECT_NE(coherent_tile_seed(0, 0, 64, 48, 3, 1), coherent_tile_seed(16, 0, 64, 48, 3, 1));
  EXPECT_NE(coherent_tile_seed(0, 0, 64, 48, 3, 1), coherent_tile_seed(0, 2, 64, 48, 3, 1));
  EXPECT_NE(coherent_tile_seed(0, 0, 64, 48, 3, 1), coherent_tile_seed(0, 0, 64, 48, 4, 1)) << "new draws every frame";
  // From half a megapixel on, 8 x 4.
  EXPECT_EQ(coherent_tile_seed(8, 4, 1920, 1080, 3, 1), coherent_tile_seed(15, 7, 1920, 1080, 3, 1));
  EXPECT_NE(coherent_tile_seed(8, 4, 1920, 1080, 3, 1), coherent_tile_seed(16, 4, 1920, 1080, 3, 1));
  EXPECT_NE(coherent_tile_seed(8, 4, 1920, 1080, 3, 1), coherent_tile_seed(8, 8, 1920, 1080, 3, 1));
}

// A tile is one warp: 32 pixels, as wide as a CUDA block, and the blocks' threads divide into whole tiles.
TEST(CoherentWindow, WarpTileIsOneWarpOfTheBlock) {
  for (auto [w, h] : {std::pair{512, 512}, {1000, 499}, {1000, 500}, {960, 540}, {1920, 1080}, {3840, 2160}, {1, 1}}) {
    const WarpTile t = warp_tile(w, h);
    EXPECT_EQ(t.w * t.h, 32) << w << "x" << h;
    EXPECT_EQ(128 % t.w, 0) << w << "x" << h;
    EXPECT_EQ(t.w, int64_t(w) * h >= 500000 ? 8 : 16) << w << "x" << h;
  }
  EXPECT_EQ(warp_tile(512, 512).w, 16) << "the thesis's 512^2 keeps 16 x 2 (measured faster there)";
  EXPECT_EQ(warp_tile(960, 540).w, 8) << "the kiosk's half-scale 1080p frame takes 8 x 4";
}

}  // namespace
}  // namespace fdvr
