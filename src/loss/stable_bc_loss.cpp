#include "stablebc/loss/stable_bc_loss.h"

#include <torch/torch.h>

#include "stablebc/common/error.h"

namespace stablebc::loss {

LossForm parse_loss_form(const std::string& name) {
  if (name == "bc") return LossForm::kBC;
  if (name == "stable_bc") return LossForm::kModelFree;
  if (name == "stable_bc_model_based") return LossForm::kModelBased;
  throw InputError("unknown loss form '" + name +
                   "' (expected bc, stable_bc or stable_bc_model_based)");
}

std::string to_string(LossForm form) {
  switch (form) {
    case LossForm::kBC: return "bc";
    case LossForm::kModelFree: return "stable_bc";
    case LossForm::kModelBased: return "stable_bc_model_based";
  }
  return "?";
}

Reduction parse_reduction(const std::string& name) {
  if (name == "sum") return Reduction::kSum;
  if (name == "mean") return Reduction::kMean;
  throw InputError("unknown reduction '" + name + "' (expected sum or mean)");
}

std::string to_string(Reduction reduction) {
  return reduction == Reduction::kSum ? "sum" : "mean";
}

Stability parse_stability(const std::string& name) {
  if (name == "continuous") return Stability::kContinuous;
  if (name == "discrete") return Stability::kDiscrete;
  throw InputError("unknown stability criterion '" + name + "' (expected continuous or discrete)");
}

std::string to_string(Stability stability) {
  return stability == Stability::kContinuous ? "continuous" : "discrete";
}

LossTerms stable_bc_loss(const PolicyFn& policy, const dynamics::Dynamics* dyn,
                         const torch::Tensor& state, const torch::Tensor& target, int64_t nx,
                         const StableBcLossOptions& options) {
  TORCH_CHECK(state.dim() == 2 && target.dim() == 2 && state.size(0) == target.size(0),
              "stable_bc_loss: expected state [B, ns] and target [B, nu], got ", state.sizes(),
              " and ", target.sizes());
  LossTerms terms;
  auto zero = torch::zeros({}, state.options());
  terms.eig = zero;
  terms.a2 = zero;
  if (options.form == LossForm::kBC) {
    terms.mse = torch::mse_loss(policy(state), target);
    terms.total = terms.mse;
    return terms;
  }
  TORCH_CHECK(dyn != nullptr, "stable_bc_loss: the Stable-BC forms need robot dynamics");
  const int64_t ny = state.size(1) - nx;
  const bool model_based = options.form == LossForm::kModelBased;
  // A static environment (goals, obstacles) takes no part in A.
  const bool with_environment = model_based && ny > 0 && !dyn->static_environment();
  if (with_environment && dyn->ny_modelled() != ny)
    throw InputError("model-based Stable-BC needs the environment dynamics g for the " +
                     std::to_string(ny) + " y columns; dynamics '" + dyn->name() +
                     "' does not model them (use the model-free stable_bc)");

  const auto closed = closed_loop_jacobian(policy, *dyn, state, nx,
                                           /*include_environment=*/with_environment,
                                           /*create_graph=*/true, options.route);
  terms.mse = torch::mse_loss(closed.action, target);
  terms.total = terms.mse;
  torch::Tensor a;
  if (model_based) {
    a = closed.jacobian.narrow(2, 0, with_environment ? state.size(1) : nx);
  } else {
    a = closed.jacobian.narrow(2, 0, nx);
    if (ny > 0) {
      auto a2 = closed.jacobian.narrow(2, nx, ny);
      terms.a2 = options.lambda_a2 *
                 torch::linalg::matrix_norm(a2, "fro", {-2, -1}, /*keepdim=*/false, c10::nullopt)
                     .mean();
      terms.total = terms.total + terms.a2;
    }
  }
  terms.eigen = eigen_term(a, options.eigen);
  terms.eig = options.lambda_eig * terms.eigen.value;
  terms.total = terms.total + terms.eig;
  return terms;
}

}  // namespace stablebc::loss
