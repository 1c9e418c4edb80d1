#pragma once
/// \file
/// x_dot = u: the intersection car and the visual point mass (spec sections 1, 3).
#include "stablebc/dynamics/dynamics.h"

namespace stablebc::dynamics {

class SingleIntegrator final : public Dynamics {
 public:
  explicit SingleIntegrator(int64_t dim = 2);
  std::string name() const override { return "single_integrator"; }
  int64_t nx() const override { return dim_; }
  int64_t nu() const override { return dim_; }
  torch::Tensor f(const torch::Tensor& x, const torch::Tensor& u) const override;

 private:
  int64_t dim_;
};

}  // namespace stablebc::dynamics
