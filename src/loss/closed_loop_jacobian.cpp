#include "stablebc/loss/closed_loop_jacobian.h"

#include <torch/torch.h>

namespace stablebc::loss {

namespace {

torch::Tensor per_output_jacobian(const std::function<torch::Tensor(const torch::Tensor&)>& fn,
                                  const torch::Tensor& in, int64_t n_out, bool create_graph) {
  const int64_t batch = in.size(0);
  auto x = in.requires_grad() ? in : in.detach().requires_grad_(true);
  auto out = fn(x);
  TORCH_CHECK(out.dim() == 2 && out.size(0) == batch && out.size(1) == n_out,
              "batched_jacobian: fn returned ", out.sizes(), ", expected [", batch, ", ", n_out, "]");
  const auto ones = torch::ones({batch}, out.options().requires_grad(false));
  std::vector<torch::Tensor> rows;
  rows.reserve(static_cast<size_t>(n_out));
  for (int64_t k = 0; k < n_out; ++k)
    rows.push_back(torch::autograd::grad({out.select(1, k)}, {x}, {ones}, /*retain_graph=*/true,
                                         /*create_graph=*/create_graph)[0]);
  return torch::stack(rows, /*dim=*/1);  // [B, n_out, n_in]
}

}  // namespace

torch::Tensor batched_jacobian(const std::function<torch::Tensor(const torch::Tensor&)>& fn,
                               const torch::Tensor& in, int64_t n_out, bool create_graph,
                               JacobianRoute route) {
  TORCH_CHECK(in.dim() == 2 && n_out > 0, "batched_jacobian: expected in [B, n] and n_out > 0, got ",
              in.sizes(), " and ", n_out);
  const int64_t batch = in.size(0), n_in = in.size(1);
  if (route == JacobianRoute::kAuto)
    route = n_out * batch <= kStackedRowsLimit ? JacobianRoute::kStacked : JacobianRoute::kPerOutput;
  if (route == JacobianRoute::kPerOutput) return per_output_jacobian(fn, in, n_out, create_graph);
  // Block k of the stacked batch carries the k-th output's backward seed. An
  // input with a history keeps it (the Jacobian then also depends on it).
  auto stacked = in.requires_grad() ? in.repeat({n_out, 1}) : in.detach().repeat({n_out, 1}).requires_grad_(true);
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
                                        bool include_environment, bool create_graph,
                                        JacobianRoute route) {
  TORCH_CHECK(state.dim() == 2 && state.size(1) >= nx,
              "closed_loop_jacobian: expected state [B, nx + ny] with nx = ", nx, ", got ",
              state.sizes());
  const int64_t ny = state.size(1) - nx;
  TORCH_CHECK(dyn.nx() == nx, "closed_loop_jacobian: dynamics '", dyn.name(), "' has nx = ",
              dyn.nx(), ", the state has nx = ", nx);
  if (include_environment)
    TORCH_CHECK(dyn.ny_modelled() == ny, "closed_loop_jacobian: dynamics '", dyn.name(),
                "' models ", dyn.ny_modelled(), " environment states, the state has ", ny);
  const int64_t n_f = include_environment ? nx + ny : nx;
  // With fewer actions than closed-loop outputs (the quadrotor: 3 vs 6) the
  // chain rule is cheaper: stack the policy nu times for J = dpi/ds, stack
  // only the small dynamics n_f times for dF/d(s, u) at u = pi(s) (keeping
  // u's history: dF/du depends on u), then A = dF/ds + dF/du J. Exact, like
  // the direct route below, which stacks the policy n_f times.
  const int64_t nu = dyn.nu();
  if (nu < n_f) {
    torch::Tensor action;
    const auto pi = [&](const torch::Tensor& s) {
      action = policy(s);
      return action;
    };
    auto j_pi = batched_jacobian(pi, state, nu, create_graph, route);  // [B, nu, ns]
    auto u = action.narrow(0, 0, state.size(0));
    const int64_t ns = state.size(1);
    const auto dynamics = [&](const torch::Tensor& z) {
      auto s = z.narrow(1, 0, ns), a = z.narrow(1, ns, nu), x = s.narrow(1, 0, nx);
      auto f = dyn.f(x, a);
      return include_environment ? torch::cat({f, dyn.g(x, s.narrow(1, nx, ny), a)}, /*dim=*/1) : f;
    };
    auto z = torch::cat({state.detach().to(u.scalar_type()), u}, /*dim=*/1);
    auto j_f = batched_jacobian(dynamics, z, n_f, create_graph, JacobianRoute::kStacked);  // [B, n_f, ns + nu]
    auto jacobian = j_f.narrow(2, 0, ns) + torch::bmm(j_f.narrow(2, ns, nu), j_pi);
    return {jacobian, u};
  }
  torch::Tensor action;  // pi of the stacked batch, kept for the caller's MSE
  const auto closed_loop = [&](const torch::Tensor& s) {
    action = policy(s);
    auto x = s.narrow(1, 0, nx);
    auto f = dyn.f(x, action);
    return include_environment ? torch::cat({f, dyn.g(x, s.narrow(1, nx, ny), action)}, /*dim=*/1) : f;
  };
  auto jacobian = batched_jacobian(closed_loop, state, n_f, create_graph, route);
  return {jacobian, action.narrow(0, 0, state.size(0))};
}

}  // namespace stablebc::loss
