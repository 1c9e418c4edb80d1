// stablebc_bench: the latency of one call of an exported policy (batch 1, one
// thread) as a robot's control loop makes it (examples/deploy_policy), through
// torch::jit::load alone and through the LibTorch-free runtime. Counters
// p50_us, p99_us, p999_us and max_us give the spread.
#include <benchmark/benchmark.h>
#include <torch/script.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "stablebc/models/policy.h"
#include "stablebc/models/runtime_export.h"
#include "stablebc/models/torchscript_export.h"
#include "stablebc/runtime/policy_runtime.h"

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

// p50, p99, p99.9 and the worst of the timed calls (the clock's own cost
// included).
void report_spread(benchmark::State& state, std::vector<double>& us) {
  std::sort(us.begin(), us.end());
  if (us.empty()) return;
  auto at = [&us](double q) { return us[std::min(us.size() - 1, static_cast<size_t>(q * static_cast<double>(us.size())))]; };
  state.counters["p50_us"] = at(0.5);
  state.counters["p99_us"] = at(0.99);
  state.counters["p999_us"] = at(0.999);
  state.counters["max_us"] = us.back();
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
  report_spread(state, us);
}
BENCHMARK(exported_policy_call)->Name("policy_call/exported/batch1")->Unit(benchmark::kMicrosecond);

// The same policy through the LibTorch-free runtime (stablebc::runtime), float and double.
template <class Scalar>
void runtime_policy_call(benchmark::State& state) {
  const std::string path = exported_policy_path() + ".sbcw";
  stablebc::models::export_runtime(stablebc::models::ExportedPolicy(exported_policy_path()), path);
  stablebc::runtime::PolicyRuntime<Scalar> policy(path);
  std::vector<Scalar> input = {Scalar(0.3), Scalar(-1.2), Scalar(2.0), Scalar(0.7)}, action(2);
  for (int k = 0; k < 20; ++k) policy.act(input.data(), action.data());
  std::vector<double> us;
  us.reserve(1 << 16);
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    policy.act(input.data(), action.data());
    benchmark::DoNotOptimize(action.data());
    benchmark::ClobberMemory();
    const auto t1 = std::chrono::steady_clock::now();
    if (us.size() < us.capacity()) us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  report_spread(state, us);
}
BENCHMARK(runtime_policy_call<float>)->Name("policy_call/runtime_float/batch1")->Unit(benchmark::kMicrosecond);
BENCHMARK(runtime_policy_call<double>)->Name("policy_call/runtime_double/batch1")->Unit(benchmark::kMicrosecond);

}  // namespace
