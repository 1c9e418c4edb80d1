// stablebc_bench: one optimiser step of Stable-BC at robot sizes (issue 30):
//   scale_step/<form>/<act>/nx:N/ny:M/batch:B
// form bc, stable_bc (model-free, x_dot = u, A = dpi/dx) or stable_bc_mb
// (model-based, double integrator x = (q, q_dot), A = [[0, I], [dpi/dq,
// dpi/dq_dot]]); policy 2 x 256 ReLU or tanh; states N(0, 1) and targets
// N(0, 1), the weights freshly initialised (so most A are unstable: the
// worst case for the eigenvalue term). One thread (scale_step_threads: 1 or 2). Counters: the samples
// per step that reached eigvals and that a certificate decided.
// scripts/bench_scale.sh runs each in its own process (peak memory) beside
// the Python steps of scripts/bench_scale.py.
#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include <memory>
#include <string>

#include "stablebc/dynamics/double_integrator.h"
#include "stablebc/dynamics/single_integrator.h"
#include "stablebc/loss/stable_bc_loss.h"
#include "stablebc/models/policy.h"
#include "stablebc/training/fused_adam.h"

namespace {

using stablebc::loss::LossForm;

LossForm form_of(int64_t code) {
  return code == 0 ? LossForm::kBC : code == 1 ? LossForm::kModelFree : LossForm::kModelBased;
}

void run_step(benchmark::State& state, int64_t nx, int64_t ny, int64_t batch, bool tanh, LossForm form, int threads) {
  torch::set_num_threads(threads);
  std::unique_ptr<stablebc::dynamics::Dynamics> dyn;
  if (form == LossForm::kModelBased) dyn = std::make_unique<stablebc::dynamics::DoubleIntegrator>(nx);
  else dyn = std::make_unique<stablebc::dynamics::SingleIntegrator>(nx);
  const int64_t nu = dyn->nu();
  stablebc::models::Policy policy(
      stablebc::models::PolicyOptions(nx, ny, nu)
          .hidden({256, 256})
          .activation(tanh ? stablebc::models::Activation::kTanh : stablebc::models::Activation::kReLU));
  policy->reset_parameters(stablebc::models::make_generator(1));
  stablebc::training::FusedAdam optimizer(policy->parameters(), torch::optim::AdamOptions(1e-4));
  auto gen = stablebc::models::make_generator(2);
  const auto s = torch::randn({batch, nx + ny}, gen);
  const auto u = torch::randn({batch, nu}, gen);
  stablebc::loss::StableBcLossOptions opt;
  opt.form = form;
  const stablebc::loss::PolicyFn fn = [&](const torch::Tensor& x) { return policy->forward(x); };
  double eigvals = 0, certified = 0, steps = 0;
  for (auto _ : state) {
    auto terms = stablebc::loss::stable_bc_loss(fn, dyn.get(), s, u, nx, opt);
    policy->zero_grad(/*set_to_none=*/true);
    terms.total.backward();
    optimizer.step();
    eigvals += static_cast<double>(terms.eigen.eigvals_samples);
    certified += static_cast<double>(terms.eigen.certified_samples);
    ++steps;
  }
  state.counters["eigvals_samples"] = eigvals / steps;
  state.counters["certified_samples"] = certified / steps;
}

// range: nx, ny, batch, activation (0 ReLU, 1 tanh), form (0 bc, 1 model-free, 2 model-based)
void scale_step(benchmark::State& state) {
  run_step(state, state.range(0), state.range(1), state.range(2), state.range(3) == 1, form_of(state.range(4)), 1);
}

void scale_args(benchmark::internal::Benchmark* b) {
  for (int64_t form : {0, 1, 2})
    for (int64_t act : {0, 1})
      for (int64_t batch : {256, 1024})
        for (int64_t ny : {3, 6})
          for (int64_t nx : {2, 7, 14, 32, 64}) {
            if (form == 2 && nx % 2 != 0) continue;  // (q, q_dot): even sizes
            b->Args({nx, ny, batch, act, form});
          }
  b->ArgNames({"nx", "ny", "batch", "tanh", "form"});
}
BENCHMARK(scale_step)->Apply(scale_args)->Unit(benchmark::kMillisecond);

// The same step (ny 3, ReLU) on 1 or 2 threads: what a lone job's second
// core buys (OpenBLAS threads the products; eigvals and the screen stay on
// one, see docs/speed.md). range: nx, batch, form, threads.
void scale_step_threads(benchmark::State& state) {
  run_step(state, state.range(0), 3, state.range(1), false, form_of(state.range(2)), static_cast<int>(state.range(3)));
}
void threads_args(benchmark::internal::Benchmark* b) {
  for (int64_t form : {1, 2})
    for (int64_t batch : {256, 1024})
      for (int64_t nx : {14, 32, 64})
        for (int64_t threads : {1, 2}) b->Args({nx, batch, form, threads});
  b->ArgNames({"nx", "batch", "form", "threads"});
}
BENCHMARK(scale_step_threads)->Apply(threads_args)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
