#pragma once
/// \file
/// Robot dynamics x_dot = f(x, u) and, where it is known, environment dynamics
/// y_dot = g(x, y, u), as differentiable torch functions: the Stable-BC loss
/// differentiates them (through the policy) to build the error dynamics A.
#include <torch/types.h>

#include <memory>
#include <string>
#include <vector>

namespace stablebc::dynamics {

class Dynamics {
 public:
  virtual ~Dynamics() = default;

  virtual std::string name() const = 0;
  virtual int64_t nx() const = 0;  ///< robot state dimension
  virtual int64_t nu() const = 0;  ///< action dimension

  /// x [B, nx], u [B, nu] -> x_dot [B, nx]; differentiable in both arguments.
  virtual torch::Tensor f(const torch::Tensor& x, const torch::Tensor& u) const = 0;

  /// Environment dimension for which g is known; 0 when g is not modelled.
  virtual int64_t ny_modelled() const { return 0; }

  /// True when the environment y holds still (a goal, an obstacle): g = 0
  /// and y takes no part in the model-based error dynamics, which are then
  /// those of x alone, A = df/dx + df/du dpi/dx.
  virtual bool static_environment() const { return false; }

  /// x [B, nx], y [B, ny], u [B, nu] -> y_dot [B, ny]. Only valid when
  /// ny_modelled() > 0.
  virtual torch::Tensor g(const torch::Tensor& x, const torch::Tensor& y,
                          const torch::Tensor& u) const;
};

/// Names accepted by make_dynamics, for help texts and error messages.
std::string dynamics_names();
/// The same names as a list (for command-line checks); make_dynamics accepts each.
std::vector<std::string> dynamics_list();

/// "single_integrator" (x_dot = u, dimension `dim`), "double_integrator"
/// (x = (q, q_dot) of size `dim`, x_dot = (q_dot, u)) or "quadrotor" (spec section 2).
/// Throws InputError for an unknown name.
std::unique_ptr<Dynamics> make_dynamics(const std::string& name, int64_t dim = 2);

}  // namespace stablebc::dynamics
