#pragma once
/// \file
/// The behavior-cloning loss and both forms of the Stable-BC loss:
///   model-free (paper Eq. 11): MSE + lambda_a2 ||A2||_F + lambda_eig sum ReLU(Re eig(A1)),
///     A1 = df/dx + df/du dpi/dx, A2 = df/du dpi/dy;
///   model-based (paper Eq. 7): MSE + lambda_eig sum ReLU(Re eig(A)),
///     A = d [f; g](x, y, pi(x, y)) / d(x, y)   (or d f(x, pi(x)) / dx without y).
/// The MSE is the mean over batch and action dimensions; ||A2||_F is averaged
/// over the batch; the eigenvalue term is summed (the reference) or averaged.
#include <torch/types.h>

#include <string>

#include "stablebc/dynamics/dynamics.h"
#include "stablebc/loss/closed_loop_jacobian.h"
#include "stablebc/loss/eigen_term.h"

namespace stablebc::loss {

enum class LossForm { kBC, kModelFree, kModelBased };

/// "bc", "stable_bc" (model-free), "stable_bc_model_based"; InputError otherwise.
LossForm parse_loss_form(const std::string& name);
std::string to_string(LossForm form);
Reduction parse_reduction(const std::string& name);
std::string to_string(Reduction reduction);
/// "continuous" or "discrete"; InputError otherwise.
Stability parse_stability(const std::string& name);
std::string to_string(Stability stability);

struct StableBcLossOptions {
  LossForm form = LossForm::kBC;
  double lambda_a2 = 0.1;    ///< model-free weight of ||A2||_F (the reference's lambda1)
  double lambda_eig = 10.0;  ///< weight of the eigenvalue term (lambda2; model-based: lambda)
  EigenTermOptions eigen;    ///< batch reduction and defect guard of the eigenvalue term
  /// How A's Jacobian rows are taken: the same quantity either way, equal to float rounding
  /// (the route, and so kStackedRowsLimit, is part of what a result depends on).
  JacobianRoute route = JacobianRoute::kAuto;
};

struct LossTerms {
  torch::Tensor total;  ///< scalar, differentiable with respect to the policy weights
  torch::Tensor mse;    ///< scalar
  torch::Tensor eig;    ///< scalar, weighted (0 for BC)
  torch::Tensor a2;     ///< scalar, weighted (0 for BC and model-based)
  EigenTerm eigen;      ///< counts and the backward NaN guard of the eigenvalue term
};

/// state [B, nx + ny], target [B, nu]. `dyn` is needed for the Stable-BC forms.
LossTerms stable_bc_loss(const PolicyFn& policy, const dynamics::Dynamics* dyn,
                         const torch::Tensor& state, const torch::Tensor& target, int64_t nx,
                         const StableBcLossOptions& options);

}  // namespace stablebc::loss
