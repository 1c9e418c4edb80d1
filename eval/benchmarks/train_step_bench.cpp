// stablebc_bench: one optimiser step of BC and of model-free Stable-BC on the
// intersection policy (4-64-64-2, ReLU), one thread, at batch 10, 200, 1000.
// Names are stable (train_step/<alg>/<batch>) so JSON output compares run to run.
#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include "models/policy.h"
#include "src/dynamics/single_integrator.h"
#include "src/loss/stable_bc_loss.h"

namespace {

using stablebc::loss::LossForm;

void train_step(benchmark::State& state, LossForm form) {
  torch::set_num_threads(1);
  const int64_t batch = state.range(0);
  stablebc::models::Policy policy(stablebc::models::PolicyOptions(2, 2, 2).hidden({64, 64}));
  policy->reset_parameters(stablebc::models::make_generator(1));
  torch::optim::Adam optimizer(policy->parameters(), torch::optim::AdamOptions(1e-4));
  stablebc::dynamics::SingleIntegrator dyn(2);
  auto gen = stablebc::models::make_generator(2);
  auto s = torch::rand({batch, 4}, gen) * 20.0 - 10.0;
  auto u = torch::rand({batch, 2}, gen) * 2.0 - 1.0;
  stablebc::loss::StableBcLossOptions opt;
  opt.form = form;
  const stablebc::loss::PolicyFn fn = [&](const torch::Tensor& x) { return policy->forward(x); };
  for (auto _ : state) {
    auto terms = stablebc::loss::stable_bc_loss(fn, &dyn, s, u, 2, opt);
    optimizer.zero_grad();
    terms.total.backward();
    optimizer.step();
  }
}

void bc(benchmark::State& state) { train_step(state, LossForm::kBC); }
void stable_bc(benchmark::State& state) { train_step(state, LossForm::kModelFree); }

}  // namespace

BENCHMARK(bc)->Name("train_step/bc")->Arg(10)->Arg(200)->Arg(1000)->Unit(benchmark::kMillisecond);
BENCHMARK(stable_bc)->Name("train_step/stable_bc")->Arg(10)->Arg(200)->Arg(1000)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
