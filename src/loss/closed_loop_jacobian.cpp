#include "src/loss/closed_loop_jacobian.h"

#include <torch/torch.h>

namespace stablebc::loss {

torch::Tensor batched_jacobian(const std::function<torch::Tensor(const torch::Tensor&)>& fn,
                               const torch::Tensor& in, int64_t n_out, bool create_graph) {
  TORCH_CHECK(in.dim() == 2 && n_out > 0, "batched_jacobian: expected in [B, n] and n_out > 0, got ",
              in.sizes(), " and ", n_out);
  const int64_t batch = in.size(0), n_in = in.size(1);
  // Block k of the stacked batch carries the k-th output's backward seed.
  auto stacked = in.detach().repeat({n_out, 1}).requires_grad_(true);
  auto out = fn(stacked);
  TORCH_CHECK(out.dim() == 2 && out.size(0) == n_out * batch && out.size(1) == n_out,
              "batched_jacobian: fn returned ", out.sizes(), ", expected [", n_out * batch, ", ", n_out, "]");
  // seed [n_out * B, n_out]: ones in column k of block k (built in place: one op).
  auto seed = torch::zeros({n_out * batch, n_out}, in.options().dtype(torch::kFloat64));
  double* p = seed.data_ptr<double>();
  for (int64_t k = 0; k < n_out; ++k)
    for (int64_t b = 0; b < batch; ++b) p[(k * batch + b) * n_out + k] = 1.0;
  seed = seed.to(out.scalar_type());
  auto rows = torch::autograd::grad({out}, {stacked}, {seed}, /*retain_graph=*/true,
                                    /*create_graph=*/create_graph)[0];
  // rows [n_out * B, n_in]: block k is d out_k / d in for every sample.
  return rows.view({n_out, batch, n_in}).transpose(0, 1);
}

ClosedLoopJacobian closed_loop_jacobian(const PolicyFn& policy, const dynamics::Dynamics& dyn,
                                        const torch::Tensor& state, int64_t nx,
                                        bool include_environment, bool create_graph) {
  TORCH_CHECK(state.dim() == 2 && state.size(1) >= nx,
              "closed_loop_jacobian: expected state [B, nx + ny] with nx = ", nx, ", got ",
              state.sizes());
  const int64_t ny = state.size(1) - nx;
  TORCH_CHECK(dyn.nx() == nx, "closed_loop_jacobian: dynamics '", dyn.name(), "' has nx = ",
              dyn.nx(), ", the state has nx = ", nx);
  if (include_environment)
    TORCH_CHECK(dyn.ny_modelled() == ny, "closed_loop_jacobian: dynamics '", dyn.name(),
                "' models ", dyn.ny_modelled(), " environment states, the state has ", ny);
  torch::Tensor action;  // pi of the stacked batch, kept for the caller's MSE
  const auto closed_loop = [&](const torch::Tensor& s) {
    action = policy(s);
    auto x = s.narrow(1, 0, nx);
    auto f = dyn.f(x, action);
    return include_environment ? torch::cat({f, dyn.g(x, s.narrow(1, nx, ny), action)}, /*dim=*/1) : f;
  };
  auto jacobian = batched_jacobian(closed_loop, state, include_environment ? nx + ny : nx, create_graph);
  return {jacobian, action.narrow(0, 0, state.size(0))};
}

}  // namespace stablebc::loss
