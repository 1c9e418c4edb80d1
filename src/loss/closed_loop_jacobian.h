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

/// How batched_jacobian gets the n_out rows of every sample's Jacobian.
enum class JacobianRoute {
  /// The batch stacked n_out times, block k back-propagating the k-th output
  /// alone: one forward and one backward pass over n_out * B rows. Fewest
  /// tensor operations: the faster route for small batches, whose steps cost
  /// the dispatch of their operations more than their arithmetic.
  kStacked,
  /// One forward pass over the B rows and one backward pass per output: less
  /// arithmetic (the forward, and the second backward through it, run on B
  /// rows, not n_out * B), more operations. The faster route for large batches.
  kPerOutput,
  /// kStacked up to kStackedRowsLimit stacked rows, kPerOutput beyond.
  kAuto,
};

/// Where kAuto changes route (n_out * B rows), measured on the intersection
/// policy (4-64-64-2) and the quadrotor's (6-64-64-64-3): see the README's
/// speed section.
inline constexpr int64_t kStackedRowsLimit = 128;

/// d fn(in) / d in for every row: [B, n_out, n_in] for in [B, n_in] and
/// fn: [M, n_in] -> [M, n_out] acting row by row. The routes give the same
/// Jacobian and the same gradients through it (to float rounding; tested).
/// With create_graph the result can itself be differentiated (a double
/// backward). `fn` is called once, on the stacked batch or on `in`.
torch::Tensor batched_jacobian(const std::function<torch::Tensor(const torch::Tensor&)>& fn,
                               const torch::Tensor& in, int64_t n_out, bool create_graph,
                               JacobianRoute route = JacobianRoute::kAuto);

struct ClosedLoopJacobian {
  torch::Tensor jacobian;  ///< [B, nF, nx + ny], nF = nx (+ ny when g is included)
  torch::Tensor action;    ///< [B, nu]: pi(s), part of the same graph (reusable for the MSE)
};

/// Built with batched_jacobian (the policy's part by `route`, the dynamics'
/// always stacked: a few cheap operations). include_environment appends g
/// (requires dyn.ny_modelled() == ny).
ClosedLoopJacobian closed_loop_jacobian(const PolicyFn& policy, const dynamics::Dynamics& dyn,
                                        const torch::Tensor& state, int64_t nx,
                                        bool include_environment, bool create_graph,
                                        JacobianRoute route = JacobianRoute::kAuto);

}  // namespace stablebc::loss
