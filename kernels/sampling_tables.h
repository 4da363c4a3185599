// Host-side construction of the seed array S and the prime table P (design section 3).
#pragma once

#include <cstdint>
#include <vector>

#include "permutation.h"

namespace fdvr {

struct HostSamplingTables {
  std::vector<uint16_t> S;  // kMaxKernel^2 entries, nested permutations
  std::vector<uint32_t> P;  // kPrimeCount primes, each > n_max^2
  int n_max = 0;
  SamplingTables view() const { return {S.data(), P.data()}; }
};

// S: entries [(n-1)^2, n^2) are a shuffle of those same values for every n, so every prefix of length n^2 is a
// permutation of 0..n^2-1. P: the first kPrimeCount primes above max(1000, n_max^2) (the thesis's
// 732 primes between 1000 and 7000 when n_max <= 31). Deterministic: the shuffle uses a fixed seed.
HostSamplingTables build_sampling_tables(int n_max);

}  // namespace fdvr
