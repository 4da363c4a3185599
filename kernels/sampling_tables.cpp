#include "sampling_tables.h"

#include <stdexcept>

namespace fdvr {

namespace {
bool is_prime(uint32_t v) {
  if (v < 2) return false;
  for (uint32_t d = 2; d * d <= v; ++d)
    if (v % d == 0) return false;
  return true;
}
}  // namespace

HostSamplingTables build_sampling_tables(int n_max) {
  if (n_max < 1 || n_max > kMaxKernel) throw std::invalid_argument("n_max out of range");
  HostSamplingTables t;
  t.n_max = n_max;
  t.S.resize(size_t(kMaxKernel) * kMaxKernel);
  Mwc rng{0x1234567u, 0x89abcdu};
  for (int n = 1; n <= kMaxKernel; ++n) {
    int lo = (n - 1) * (n - 1), hi = n * n;
    for (int v = lo; v < hi; ++v) t.S[size_t(v)] = uint16_t(v);
    for (int v = hi - 1; v > lo; --v) {  // Fisher-Yates within the shell [lo, hi)
      int j = lo + int(rng.next() % uint32_t(v - lo + 1));
      std::swap(t.S[size_t(v)], t.S[size_t(j)]);
    }
  }
  uint32_t start = uint32_t(n_max) * uint32_t(n_max);
  if (start < 1000) start = 1000;
  for (uint32_t v = start + 1; int(t.P.size()) < kPrimeCount; ++v)
    if (is_prime(v)) t.P.push_back(v);
  return t;
}

}  // namespace fdvr
