#include <torch/types.h>

#include "stablebc/common/error.h"
#include "stablebc/dynamics/dynamics.h"
#include "stablebc/dynamics/quadrotor.h"
#include "stablebc/dynamics/single_integrator.h"

namespace stablebc::dynamics {

torch::Tensor Dynamics::g(const torch::Tensor&, const torch::Tensor&, const torch::Tensor&) const {
  TORCH_CHECK(false, name(), ": the environment dynamics g are not modelled");
}

std::vector<std::string> dynamics_list() { return {"single_integrator", "quadrotor"}; }

std::string dynamics_names() {
  std::string s;
  for (const auto& n : dynamics_list()) s += (s.empty() ? "" : ", ") + n;
  return s;
}

std::unique_ptr<Dynamics> make_dynamics(const std::string& name, int64_t dim) {
  if (name == "single_integrator") return std::make_unique<SingleIntegrator>(dim);
  if (name == "quadrotor") return std::make_unique<Quadrotor>();
  throw InputError("unknown dynamics '" + name + "' (expected one of: " + dynamics_names() + ")");
}

}  // namespace stablebc::dynamics
