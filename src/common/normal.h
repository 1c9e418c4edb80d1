#pragma once
/// \file
/// Standard normal draws by Box-Muller from uniform01, so that they depend on
/// the seed only (not on the standard library's distribution code).
#include <cmath>
#include <random>

#include "stablebc/common/random.h"

namespace stablebc {

inline double standard_normal(std::mt19937_64& rng) {
  const double u1 = 1.0 - uniform01(rng);  ///< in (0, 1]: log is finite
  const double u2 = uniform01(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

}  // namespace stablebc
