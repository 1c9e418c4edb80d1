#pragma once
// Jacobian of the closed loop F(s) = [f(x, pi(s)); g(x, y, pi(s))] with respect to
// the state s = (x, y), built by torch autograd so that it can itself be
// differentiated (create_graph = true: the Stable-BC loss back-propagates
// through it, a double backward).
#include <torch/types.h>

#include <functional>

#include "src/dynamics/dynamics.h"

namespace stablebc::loss {

// A policy as a function: state [B, nx + ny] -> action [B, nu].
using PolicyFn = std::function<torch::Tensor(const torch::Tensor&)>;

struct ClosedLoopJacobian {
  torch::Tensor jacobian;  // [B, nF, nx + ny], nF = nx (+ ny when g is included)
  torch::Tensor action;    // [B, nu]: pi(s), part of the same graph (reusable for the MSE)
};

// All nF rows of the Jacobian come from one forward and one backward pass: the
// batch is stacked nF times and block k back-propagates the k-th output alone.
// include_environment appends g (requires dyn.ny_modelled() == ny).
ClosedLoopJacobian closed_loop_jacobian(const PolicyFn& policy, const dynamics::Dynamics& dyn,
                                        const torch::Tensor& state, int64_t nx,
                                        bool include_environment, bool create_graph);

}  // namespace stablebc::loss
