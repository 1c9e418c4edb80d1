#include "src/loss/closed_loop_jacobian.h"

#include <torch/torch.h>

namespace stablebc::loss {

ClosedLoopJacobian closed_loop_jacobian(const PolicyFn& policy, const dynamics::Dynamics& dyn,
                                        const torch::Tensor& state, int64_t nx,
                                        bool include_environment, bool create_graph) {
  TORCH_CHECK(state.dim() == 2 && state.size(1) >= nx,
              "closed_loop_jacobian: expected state [B, nx + ny] with nx = ", nx, ", got ",
              state.sizes());
  const int64_t batch = state.size(0);
  const int64_t ns = state.size(1);
  const int64_t ny = ns - nx;
  TORCH_CHECK(dyn.nx() == nx, "closed_loop_jacobian: dynamics '", dyn.name(), "' has nx = ",
              dyn.nx(), ", the state has nx = ", nx);
  if (include_environment)
    TORCH_CHECK(dyn.ny_modelled() == ny, "closed_loop_jacobian: dynamics '", dyn.name(),
                "' models ", dyn.ny_modelled(), " environment states, the state has ", ny);
  const int64_t n_out = include_environment ? nx + ny : nx;

  // Block k of the stacked batch carries the k-th output's backward seed.
  auto stacked = state.detach().repeat({n_out, 1}).requires_grad_(true);
  auto u = policy(stacked);
  auto x = stacked.narrow(1, 0, nx);
  auto closed = dyn.f(x, u);
  if (include_environment)
    closed = torch::cat({closed, dyn.g(x, stacked.narrow(1, nx, ny), u)}, /*dim=*/1);
  // seed [n_out * B, n_out]: ones in column k of block k (built in place: one op).
  auto seed = torch::zeros({n_out * batch, n_out}, state.options().dtype(torch::kFloat64));
  double* p = seed.data_ptr<double>();
  for (int64_t k = 0; k < n_out; ++k)
    for (int64_t b = 0; b < batch; ++b) p[(k * batch + b) * n_out + k] = 1.0;
  seed = seed.to(closed.scalar_type());
  auto rows = torch::autograd::grad({closed}, {stacked}, {seed}, /*retain_graph=*/true,
                                    /*create_graph=*/create_graph)[0];
  // rows [n_out * B, ns]: block k is d F_k / d s for every sample.
  auto jacobian = rows.view({n_out, batch, ns}).transpose(0, 1);
  return {jacobian, u.narrow(0, 0, batch)};
}

}  // namespace stablebc::loss
