#include <torch/types.h>

#include <memory>

#include "stablebc/common/error.h"
#include "stablebc/dynamics/dynamics.h"
#include "stablebc/dynamics/double_integrator.h"
#include "stablebc/dynamics/quadrotor.h"
#include "stablebc/dynamics/single_integrator.h"

namespace stablebc::dynamics {

torch::Tensor Dynamics::g(const torch::Tensor&, const torch::Tensor&, const torch::Tensor&) const {
  TORCH_CHECK(false, name(), ": the environment dynamics g are not modelled");
}

namespace {

// The registry of dynamics known by name: one line each. `dim` is the state
// size for the dynamics that take one (a single integrator's).
struct DynamicsEntry {
  const char* name;
  std::unique_ptr<Dynamics> (*make)(int64_t dim);
};

constexpr DynamicsEntry kDynamics[] = {
    {"single_integrator", [](int64_t dim) -> std::unique_ptr<Dynamics> { return std::make_unique<SingleIntegrator>(dim); }},
    {"double_integrator", [](int64_t dim) -> std::unique_ptr<Dynamics> { return std::make_unique<DoubleIntegrator>(dim); }},
    {"quadrotor", [](int64_t) -> std::unique_ptr<Dynamics> { return std::make_unique<Quadrotor>(); }},
};

}  // namespace

std::vector<std::string> dynamics_list() {
  std::vector<std::string> names;
  for (const auto& d : kDynamics) names.emplace_back(d.name);
  return names;
}

std::string dynamics_names() {
  std::string s;
  for (const auto& n : dynamics_list()) s += (s.empty() ? "" : ", ") + n;
  return s;
}

std::unique_ptr<Dynamics> make_dynamics(const std::string& name, int64_t dim) {
  for (const auto& d : kDynamics)
    if (name == d.name) return d.make(dim);
  throw InputError("unknown dynamics '" + name + "' (expected one of: " + dynamics_names() + ")");
}

}  // namespace stablebc::dynamics
