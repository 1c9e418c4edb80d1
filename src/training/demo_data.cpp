#include "stablebc/training/demo_data.h"

#include <torch/types.h>

#include <cmath>

#include "stablebc/common/normal.h"
#include "stablebc/common/random.h"

namespace stablebc::training {

datasets::Dataset make_demo_data(const DemoDataOptions& o) {
  auto rng = make_rng(o.seed, SeedPurpose::kDemoData);
  const int64_t n = o.episodes * o.steps;
  auto x = torch::zeros({n, 2}, torch::kFloat64), y = torch::zeros({n, 2}, torch::kFloat64),
       u = torch::zeros({n, 2}, torch::kFloat64);
  auto xa = x.accessor<double, 2>(), ya = y.accessor<double, 2>(), ua = u.accessor<double, 2>();
  std::vector<int64_t> episode(n), t(n);
  for (int64_t e = 0; e < o.episodes; ++e) {
    double px = -10.0 + 10.0 * uniform01(rng), py = -10.0 + 20.0 * uniform01(rng);
    const double gx = 5.0 + 5.0 * uniform01(rng), gy = -5.0 + 10.0 * uniform01(rng);
    for (int64_t k = 0; k < o.steps; ++k) {
      const int64_t r = e * o.steps + k;
      double ux = gx - px, uy = gy - py;
      const double norm = std::hypot(ux, uy);
      if (norm > 1.0) ux /= norm, uy /= norm;
      ux += o.noise * standard_normal(rng);
      uy += o.noise * standard_normal(rng);
      xa[r][0] = px, xa[r][1] = py, ya[r][0] = gx, ya[r][1] = gy, ua[r][0] = ux, ua[r][1] = uy;
      episode[r] = e;
      t[r] = k;
      px += ux, py += uy;
    }
  }
  return datasets::make_dataset(x, y, u, episode, t);
}

}  // namespace stablebc::training
