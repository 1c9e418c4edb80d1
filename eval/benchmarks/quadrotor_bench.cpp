// The quadrotor's two expensive parts: one MPPI control step (5000 samples x
// 50 steps) on one and on two threads, and one training step of BC and of
// model-based Stable-BC (6x6 eigenvalues) on the task's policy at batch 480,
// the batch of 20 demonstrations (~300 rows each, 80% for training, / 10).
#include <benchmark/benchmark.h>
#include <omp.h>
#include <torch/torch.h>

#include "stablebc/models/policy.h"
#include "stablebc/common/random.h"
#include "stablebc/dynamics/quadrotor.h"
#include "stablebc/experts/mppi.h"
#include "stablebc/loss/stable_bc_loss.h"
#include "stablebc/training/fused_adam.h"

namespace {

using stablebc::loss::LossForm;

void mppi_step(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const int before = omp_get_max_threads();
  omp_set_num_threads(threads);
  stablebc::envs::QuadrotorRoomConfig room;
  stablebc::experts::MppiExpert expert(room, {}, 7);
  stablebc::envs::QuadState x = {0.2, 2.0, 3.0, 0.0, 0.0, 0.0};
  for (auto _ : state) {
    // fly on from where the expert takes the quadrotor (restart near the goal)
    const auto u = expert.act(x);
    x = stablebc::envs::euler_step(room, x, u);
    if (x[0] > 3.5) {
      x = {0.2, 2.0, 3.0, 0.0, 0.0, 0.0};
      expert.reset();
    }
    benchmark::DoNotOptimize(x);
  }
  omp_set_num_threads(before);
}

void quadrotor_train_step(benchmark::State& state, LossForm form) {
  torch::set_num_threads(1);
  const int64_t batch = state.range(0);
  namespace m = stablebc::models;
  m::Policy policy(m::PolicyOptions(6, 0, 3).hidden({64, 64, 64}).activation(m::Activation::kTanh));
  policy->reset_parameters(m::make_generator(1));
  policy->set_input_normalization(torch::tensor({2.5, 2.5, 2.5, 0.0, 0.0, 0.0}),
                                  torch::tensor({2.5, 2.5, 2.5, 4.0, 3.0, 1.0}));
  policy->set_output_affine(torch::tensor({1.0, 0.4, 0.4}), torch::tensor({9.81, 0.0, 0.0}));
  stablebc::training::FusedAdam optimizer(policy->parameters(),
                                        torch::optim::AdamOptions(1e-3).weight_decay(1e-5));
  stablebc::dynamics::Quadrotor dyn;
  auto gen = m::make_generator(2);
  // states spread over the room, slow velocities; actions near hover
  auto s = torch::cat({torch::rand({batch, 3}, gen) * 5.0, torch::randn({batch, 3}, gen) * 0.5}, 1);
  auto u = torch::tensor({9.81, 0.0, 0.0}).expand({batch, 3}) + torch::randn({batch, 3}, gen) * 0.2;
  stablebc::loss::StableBcLossOptions opt;
  opt.form = form;
  opt.lambda_eig = 1e-4;
  const stablebc::loss::PolicyFn fn = [&](const torch::Tensor& x) { return policy->forward(x); };
  for (auto _ : state) {
    auto terms = stablebc::loss::stable_bc_loss(fn, &dyn, s, u, 6, opt);
    policy->zero_grad(/*set_to_none=*/true);
    terms.total.backward();
    optimizer.step();
  }
}

void quadrotor_bc(benchmark::State& state) { quadrotor_train_step(state, LossForm::kBC); }
void quadrotor_stable_bc(benchmark::State& state) { quadrotor_train_step(state, LossForm::kModelBased); }

}  // namespace

BENCHMARK(mppi_step)->Name("mppi_step/5000x50/threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(quadrotor_bc)->Name("quadrotor_train_step/bc")->Arg(480)->Unit(benchmark::kMillisecond);
BENCHMARK(quadrotor_stable_bc)->Name("quadrotor_train_step/stable_bc")->Arg(480)->Unit(benchmark::kMillisecond);
