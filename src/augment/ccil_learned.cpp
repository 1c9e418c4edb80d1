#include "stablebc/augment/ccil_learned.h"

#include <fmt/format.h>
#include <torch/torch.h>

#include <cmath>

#include "stablebc/datasets/batching.h"
#include "stablebc/models/policy.h"
#include "stablebc/common/error.h"
#include "stablebc/common/seed.h"
#include "stablebc/loss/closed_loop_jacobian.h"

namespace stablebc::augment {
namespace {

// Mean over rows of ||d out / d in||_F^2, differentiable (create_graph), so it can be minimised.
torch::Tensor jacobian_penalty(models::Policy& model, const torch::Tensor& in) {
  const auto jac = loss::batched_jacobian([&](const torch::Tensor& x) { return model->forward(x); }, in,
                                          model->options().nu(), /*create_graph=*/true);
  return jac.pow(2).sum() / static_cast<double>(in.size(0));
}

}  // namespace

datasets::Dataset ccil_learned_augment(const datasets::Dataset& demos, const LearnedCcilOptions& o,
                                       uint64_t seed, LearnedCcilReport* report) {
  const int64_t nx = demos.nx(), ny = demos.ny(), nu = demos.nu(), ns = nx + ny;
  // Transitions (s_t, a_t) -> s_{t+1} - s_t within each episode.
  std::vector<int64_t> from, to;
  for (int64_t r = 0; r + 1 < demos.size(); ++r)
    if (demos.episode[r + 1] == demos.episode[r] && demos.t[r + 1] == demos.t[r] + 1)
      from.push_back(r), to.push_back(r + 1);
  if (from.size() < 2)
    throw InputError("ccil (learned dynamics): needs episodes of consecutive steps to learn a model from; "
                     "found " + std::to_string(from.size()) + " transitions");
  const auto states = demos.state().to(torch::kFloat32);
  auto idx_from = torch::tensor(from, torch::kLong), idx_to = torch::tensor(to, torch::kLong);
  const auto s = states.index_select(0, idx_from);
  const auto a = demos.u.to(torch::kFloat32).index_select(0, idx_from);
  const auto ds = states.index_select(0, idx_to) - s;
  const auto inputs = torch::cat({s, a}, 1);

  models::Policy model(models::PolicyOptions(ns + nu, 0, ns).hidden(o.hidden).activation(models::Activation::kTanh));
  model->reset_parameters(models::make_generator(derive_seed(seed, SeedPurpose::kWeights)));
  const auto stats = datasets::column_stats(inputs.to(torch::kFloat64));
  model->set_input_normalization(stats.mean, stats.std);
  torch::optim::Adam opt(model->parameters(), torch::optim::AdamOptions(o.lr));
  double mse = 0;
  for (int64_t e = 0; e < o.epochs; ++e) {
    auto fit = torch::mse_loss(model->forward(inputs), ds);
    auto loss = fit + o.lipschitz_weight * jacobian_penalty(model, inputs);
    opt.zero_grad();
    loss.backward();
    opt.step();
    mse = fit.item<double>();
    if (!std::isfinite(mse))
      throw TrainingDiverged(fmt::format("ccil (learned dynamics): the model's loss became non-finite at step {}", e + 1));
  }

  // Backward Euler from every demonstrated state with its action.
  torch::NoGradGuard no_grad;
  const auto all_s = states;
  const auto all_a = demos.u.to(torch::kFloat32);
  auto s_g = all_s.clone();
  for (int64_t k = 0; k < o.fixed_point_iterations; ++k)
    s_g = all_s - model->forward(torch::cat({s_g, all_a}, 1));
  const auto step = (s_g - all_s).norm(2, 1);
  const auto keep = (step < o.label_bound).logical_and(torch::isfinite(step)).nonzero().squeeze(1);
  std::vector<int64_t> rows(keep.data_ptr<int64_t>(), keep.data_ptr<int64_t>() + keep.numel());
  auto generated = demos.select(rows);
  const auto kept_s = s_g.index_select(0, keep).to(torch::kFloat64);
  generated.x = kept_s.narrow(1, 0, nx).contiguous();
  generated.y = kept_s.narrow(1, nx, ny).contiguous();
  if (report) *report = {mse, demos.size(), static_cast<int64_t>(rows.size())};
  return datasets::concat(demos, generated);
}

}  // namespace stablebc::augment
