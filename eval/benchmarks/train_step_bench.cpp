// stablebc_bench: one optimiser step of BC and of model-free Stable-BC on the
// intersection policy (4-64-64-2, ReLU), one thread, at batch 10, 200, 1000.
// Names are stable (train_step/<alg>/<batch>) so JSON output compares run to run.
#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include "stablebc/models/policy.h"
#include "stablebc/common/allocator.h"
#include "stablebc/dynamics/single_integrator.h"
#include "stablebc/loss/stable_bc_loss.h"
#include "stablebc/training/fused_adam.h"

namespace {

using stablebc::loss::LossForm;

void train_step(benchmark::State& state, LossForm form) {
  torch::set_num_threads(1);
  const int64_t batch = state.range(0);
  stablebc::models::Policy policy(stablebc::models::PolicyOptions(2, 2, 2).hidden({64, 64}));
  policy->reset_parameters(stablebc::models::make_generator(1));
  stablebc::training::FusedAdam optimizer(policy->parameters(), torch::optim::AdamOptions(1e-4));
  stablebc::dynamics::SingleIntegrator dyn(2);
  auto gen = stablebc::models::make_generator(2);
  auto s = torch::rand({batch, 4}, gen) * 20.0 - 10.0;
  auto u = torch::rand({batch, 2}, gen) * 2.0 - 1.0;
  stablebc::loss::StableBcLossOptions opt;
  opt.form = form;
  const stablebc::loss::PolicyFn fn = [&](const torch::Tensor& x) { return policy->forward(x); };
  for (auto _ : state) {
    auto terms = stablebc::loss::stable_bc_loss(fn, &dyn, s, u, 2, opt);
    policy->zero_grad(/*set_to_none=*/true);  // as the trainer does
    terms.total.backward();
    optimizer.step();
  }
}

// The baseline in the same run: a plain LibTorch port of the reference's
// Stable-BC step (Jacobian row by row with one backward per action dimension,
// rows copied into a zero tensor, eigvals on every sample), for the ratio.
void plain_port_stable_bc(benchmark::State& state) {
  torch::set_num_threads(1);
  const int64_t batch = state.range(0);
  stablebc::models::Policy policy(stablebc::models::PolicyOptions(2, 2, 2).hidden({64, 64}));
  policy->reset_parameters(stablebc::models::make_generator(1));
  torch::optim::Adam optimizer(policy->parameters(), torch::optim::AdamOptions(1e-4));
  auto gen = stablebc::models::make_generator(2);
  auto s = torch::rand({batch, 4}, gen) * 20.0 - 10.0;
  auto u = torch::rand({batch, 2}, gen) * 2.0 - 1.0;
  for (auto _ : state) {
    auto x = s.clone().requires_grad_(true);
    auto out = policy->forward(x);
    auto mse = torch::mse_loss(out, u);
    auto jac = torch::zeros({batch, 2, 4});
    for (int64_t i = 0; i < 2; ++i) {
      auto g = torch::autograd::grad({out.select(1, i).sum()}, {x}, {}, /*retain_graph=*/true,
                                     /*create_graph=*/true)[0];
      jac.select(1, i).copy_(g);
    }
    auto a1 = jac.narrow(2, 0, 2), a2 = jac.narrow(2, 2, 2);
    auto eig = torch::relu(torch::real(torch::linalg::eigvals(a1))).sum();
    auto a2n = torch::linalg::matrix_norm(a2, "fro", {-2, -1}, false, c10::nullopt).mean();
    auto total = mse + 10.0 * eig + 0.1 * a2n;
    optimizer.zero_grad();
    total.backward();
    optimizer.step();
  }
}

void bc(benchmark::State& state) { train_step(state, LossForm::kBC); }
void stable_bc(benchmark::State& state) { train_step(state, LossForm::kModelFree); }

}  // namespace

BENCHMARK(bc)->Name("train_step/bc")->Arg(10)->Arg(200)->Arg(1000)->Unit(benchmark::kMillisecond);
BENCHMARK(stable_bc)->Name("train_step/stable_bc")->Arg(10)->Arg(200)->Arg(1000)->Unit(benchmark::kMillisecond);
BENCHMARK(plain_port_stable_bc)->Name("train_step/plain_port_stable_bc")->Arg(10)->Arg(200)->Arg(1000)->Unit(benchmark::kMillisecond);

int main(int argc, char** argv) {
  stablebc::tune_allocator();  // as the stablebc binary does
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
