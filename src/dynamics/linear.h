#pragma once
/// \file
/// x_dot = A x + B u: a known linear system, used to check the model-based
/// error dynamics against their analytic closed loop.
#include "stablebc/dynamics/dynamics.h"

namespace stablebc::dynamics {

class Linear final : public Dynamics {
 public:
  /// a [nx, nx], b [nx, nu].
  Linear(torch::Tensor a, torch::Tensor b) : a_(std::move(a)), b_(std::move(b)) {}
  std::string name() const override { return "linear"; }
  int64_t nx() const override { return a_.size(0); }
  int64_t nu() const override { return b_.size(1); }
  torch::Tensor f(const torch::Tensor& x, const torch::Tensor& u) const override {
    return x.matmul(a_.t().to(x.dtype())) + u.matmul(b_.t().to(u.dtype()));
  }

 private:
  torch::Tensor a_, b_;
};

}  // namespace stablebc::dynamics
