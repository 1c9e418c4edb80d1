#pragma once
/// \file
/// Jacobian of the closed loop F(s) = [f(x, pi(s)); g(x, y, pi(s))] with respect to
/// the state s = (x, y), built by torch autograd so that it can itself be
/// differentiated (create_graph = true: the Stable-BC loss back-propagates
/// through it, a double backward).
#include <torch/types.h>

#include <functional>

#include "stablebc/dynamics/dynamics.h"

namespace stablebc::loss {

/// A policy as a function: state [B, nx + ny] -> action [B, nu].
using PolicyFn = std::function<torch::Tensor(const torch::Tensor&)>;

/// d fn(in) / d in for every row: [B, n_out, n_in] for in [B, n_in] and
/// fn: [M, n_in] -> [M, n_out] acting row by row. The batch is stacked n_out
/// times and block k back-propagates the k-th output alone, so all rows come
/// from one forward and one backward pass. With create_graph the result can
/// itself be differentiated (a double backward).
torch::Tensor batched_jacobian(const std::function<torch::Tensor(const torch::Tensor&)>& fn,
                               const torch::Tensor& in, int64_t n_out, bool create_graph);

struct ClosedLoopJacobian {
  torch::Tensor jacobian;  ///< [B, nF, nx + ny], nF = nx (+ ny when g is included)
  torch::Tensor action;    ///< [B, nu]: pi(s), part of the same graph (reusable for the MSE)
};

/// Built with batched_jacobian. include_environment appends g (requires dyn.ny_modelled() == ny).
ClosedLoopJacobian closed_loop_jacobian(const PolicyFn& policy, const dynamics::Dynamics& dyn,
                                        const torch::Tensor& state, int64_t nx,
                                        bool include_environment, bool create_graph);

}  // namespace stablebc::loss
