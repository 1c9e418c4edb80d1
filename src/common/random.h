#pragma once
/// \file
/// Seeded random draws whose results do not depend on the standard library's
/// distribution implementations: the same seed gives the same numbers anywhere.
#include <cstdint>
#include <random>
#include <vector>

#include "stablebc/common/seed.h"

namespace stablebc {

/// A generator from a seed (derive one per purpose: common/seed.h).
inline std::mt19937_64 make_rng(uint64_t seed) {
  std::seed_seq seq{static_cast<uint32_t>(seed), static_cast<uint32_t>(seed >> 32)};
  return std::mt19937_64(seq);
}

/// A generator for `purpose` (and `indices`) under `base`: make_rng(derive_seed(...)).
inline std::mt19937_64 make_rng(uint64_t base, SeedPurpose purpose, std::initializer_list<uint64_t> indices = {}) {
  return make_rng(derive_seed(base, purpose, indices));
}

/// Uniform integer in [0, n), by rejection (no modulo bias).
inline uint64_t uniform_below(std::mt19937_64& rng, uint64_t n) {
  const uint64_t limit = UINT64_MAX - UINT64_MAX % n;
  uint64_t v;
  do v = rng(); while (v >= limit);
  return v % n;
}

/// Uniform double in [0, 1) with 53 random bits.
inline double uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0);
}

/// Uniform double in [lo, hi).
inline double uniform_between(std::mt19937_64& rng, double lo, double hi) { return lo + (hi - lo) * uniform01(rng); }

/// Fisher-Yates permutation of 0..n-1.
inline std::vector<int64_t> permutation(std::mt19937_64& rng, int64_t n) {
  std::vector<int64_t> p(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) p[i] = i;
  for (int64_t i = n - 1; i > 0; --i)
    std::swap(p[i], p[uniform_below(rng, static_cast<uint64_t>(i) + 1)]);
  return p;
}

}  // namespace stablebc
