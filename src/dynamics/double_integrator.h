#pragma once
/// \file
/// x = (q, q_dot), x_dot = (q_dot, u): a robot whose joints (or axes) are
/// commanded by acceleration, as a torque-controlled arm under computed
/// torque is. Its environment y (a goal, an obstacle) holds still, so the
/// model-based error dynamics are those of x alone:
/// A = [[0, I], [dpi/dq, dpi/dq_dot]].
#include "stablebc/dynamics/dynamics.h"

namespace stablebc::dynamics {

class DoubleIntegrator final : public Dynamics {
 public:
  /// `dim`: the state size 2m (m positions, m velocities, m accelerations).
  explicit DoubleIntegrator(int64_t dim);
  std::string name() const override { return "double_integrator"; }
  int64_t nx() const override { return 2 * m_; }
  int64_t nu() const override { return m_; }
  torch::Tensor f(const torch::Tensor& x, const torch::Tensor& u) const override;
  bool static_environment() const override { return true; }

 private:
  int64_t m_;
};

}  // namespace stablebc::dynamics
