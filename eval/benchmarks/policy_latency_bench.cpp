// stablebc_bench: the latency of one call of an exported policy (batch 1, one
// thread) as a robot's control loop makes it (examples/deploy_policy), through
// torch::jit::load alone. Counters p50_us, p99_us and max_us give the spread.
#include <benchmark/benchmark.h>
#include <torch/script.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "stablebc/models/policy.h"
#include "stablebc/models/torchscript_export.h"

namespace {

// An exported intersection-sized policy (4-64-64-2 ReLU with its input
// normalisation), written once per process.
std::string exported_policy_path() {
  static const std::string path = [] {
    const auto file = std::filesystem::temp_directory_path() / "stablebc_bench_policy.pt";
    stablebc::models::Policy policy(stablebc::models::PolicyOptions(2, 2, 2).hidden({64, 64}));
    policy->reset_parameters(stablebc::models::make_generator(1));
    policy->set_input_normalization(torch::full({4}, 0.5), torch::full({4}, 3.0));
    stablebc::models::export_policy(policy, {"stable_bc", "single_integrator", "bench"}, file.string());
    return file.string();
  }();
  return path;
}

void exported_policy_call(benchmark::State& state) {
  torch::set_num_threads(1);
  torch::jit::Module module = torch::jit::load(exported_policy_path());
  module.eval();
  c10::InferenceMode inference;
  auto input = torch::rand({1, 4}) * 6.0 - 3.0;
  // The profiling executor specialises the graph on the first calls; a control
  // loop makes those before it starts (examples/deploy_policy), so they are not timed.
  for (int k = 0; k < 20; ++k) module.forward({input});
  std::vector<double> us;
  us.reserve(1 << 16);
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    auto out = module.forward({input}).toTensor();
    benchmark::DoNotOptimize(out.data_ptr<float>());
    const auto t1 = std::chrono::steady_clock::now();
    if (us.size() < us.capacity()) us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  std::sort(us.begin(), us.end());
  if (!us.empty()) {
    state.counters["p50_us"] = us[us.size() / 2];
    state.counters["p99_us"] = us[std::min(us.size() - 1, us.size() * 99 / 100)];
    state.counters["max_us"] = us.back();
  }
}
BENCHMARK(exported_policy_call)->Name("policy_call/exported/batch1")->Unit(benchmark::kMicrosecond);

}  // namespace
