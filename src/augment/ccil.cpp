#include "stablebc/augment/ccil.h"

#include <torch/types.h>

#include "stablebc/common/random.h"
#include "stablebc/common/normal.h"

namespace stablebc::augment {

datasets::Dataset ccil_augment(const datasets::Dataset& demos, const CcilOptions& o, uint64_t seed) {
  TORCH_CHECK(o.step > 0, "ccil_augment: the control step must be positive, got ", o.step);
  TORCH_CHECK(demos.nx() == demos.nu(), "ccil_augment: needs x(t+1) = x(t) + step * u (nx == nu), got nx = ",
              demos.nx(), ", nu = ", demos.nu());
  auto rng = make_rng(seed, SeedPurpose::kDataTransform);
  datasets::Dataset out = demos;
  const int64_t n = demos.size(), nx = demos.nx();
  for (int64_t c = 0; c < o.copies; ++c) {
    auto noise = torch::empty({n, nx}, torch::kFloat64);
    double* p = noise.data_ptr<double>();
    for (int64_t i = 0; i < n * nx; ++i) p[i] = o.noise_std * standard_normal(rng);
    datasets::Dataset copy = demos;
    copy.x = demos.x + noise;
    copy.u = demos.u - noise / o.step;  // u + (x - x') / step
    out = datasets::concat(out, copy);
  }
  return out;
}

}  // namespace stablebc::augment
