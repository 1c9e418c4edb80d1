// A policy in a robot's control loop, with LibTorch only (no StableBC library):
// load an exported policy.pt, run it at a fixed rate against a simulated
// mobile base (x_dot = u, the robot of ../train_own_data), and report the
// latency of each policy call.
//
//   deploy_policy policy.pt [--calls N] [--rate-hz R] [--seed S]
//
// R = 0 runs the loop as fast as it can (no sleeping between calls).
#include <ATen/Parallel.h>
#include <torch/script.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <random>
#include <string>
#include <thread>
#include <vector>

namespace {

constexpr double kDt = 0.1;            // plant step per control period [s of robot time]
constexpr int kStepsPerEpisode = 100;  // a new start and goal every 100 steps
constexpr double kMaxSpeed = 1.0;      // the base saturates its command [m/s]

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5));
  return v[i];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: deploy_policy policy.pt [--calls N] [--rate-hz R] [--seed S]\n";
    return 2;
  }
  const std::string path = argv[1];
  long calls = 10000;
  double rate_hz = 1000.0;
  unsigned seed = 1;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    try {
      if (flag == "--calls") calls = std::stol(argv[i + 1]);
      else if (flag == "--rate-hz") rate_hz = std::stod(argv[i + 1]);
      else if (flag == "--seed") seed = static_cast<unsigned>(std::stoul(argv[i + 1]));
      else throw std::invalid_argument(flag);
    } catch (const std::exception&) {
      std::cerr << "deploy_policy: bad option " << flag << " " << argv[i + 1] << "\n";
      return 2;
    }
  }
  if (calls < 1 || rate_hz < 0) {
    std::cerr << "deploy_policy: --calls must be >= 1 and --rate-hz >= 0\n";
    return 2;
  }

  // torch::jit::load does not compare the archive's CRC-32s with its data; a
  // program that can link StableBC loads through stablebc::models::ExportedPolicy,
  // which does. This one shows the LibTorch-only path.
  torch::jit::Module policy;
  int64_t nx = 0, ny = 0, nu = 0;
  try {
    policy = torch::jit::load(path);
    nx = policy.attr("nx").toInt(), ny = policy.attr("ny").toInt(), nu = policy.attr("nu").toInt();
  } catch (const std::exception&) {
    std::cerr << "deploy_policy: " << path << ": not a policy exported by stablebc\n";
    return 1;
  }
  if (nx != 2 || ny != 2 || nu != 2) {
    std::cerr << "deploy_policy: " << path << " has nx=" << nx << ", ny=" << ny << ", nu=" << nu
              << "; this plant needs 2, 2, 2 (position, goal -> velocity)\n";
    return 1;
  }
  policy.eval();
  at::set_num_threads(1);  // a control loop owns one core; no thread pool wake-ups
  c10::InferenceMode inference;

  // TorchScript's profiling executor specialises the graph during the first
  // calls (tens of milliseconds); make them before the loop's first deadline.
  const auto warm_start = std::chrono::steady_clock::now();
  for (int k = 0; k < 20; ++k) policy.forward({torch::zeros({1, 4})});
  const double warmup_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - warm_start).count();

  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> where(-3.0, 3.0);
  double pos[2] = {0, 0}, goal[2] = {0, 0};
  std::vector<double> latency_us;
  latency_us.reserve(calls);
  std::vector<double> final_distance;
  long overruns = 0;
  auto state = torch::zeros({1, 4});
  float* s = state.data_ptr<float>();

  using clock = std::chrono::steady_clock;
  const auto period = rate_hz > 0 ? std::chrono::duration_cast<clock::duration>(
                                        std::chrono::duration<double>(1.0 / rate_hz))
                                  : clock::duration::zero();
  auto next = clock::now();
  for (long k = 0; k < calls; ++k) {
    if (k % kStepsPerEpisode == 0) {
      if (k > 0) final_distance.push_back(std::hypot(goal[0] - pos[0], goal[1] - pos[1]));
      pos[0] = where(rng), pos[1] = where(rng), goal[0] = where(rng), goal[1] = where(rng);
    }
    s[0] = static_cast<float>(pos[0]), s[1] = static_cast<float>(pos[1]);
    s[2] = static_cast<float>(goal[0]), s[3] = static_cast<float>(goal[1]);

    const auto t0 = clock::now();
    const at::Tensor u = policy.forward({state}).toTensor().to(torch::kFloat32).contiguous();
    const float* a = u.data_ptr<float>();
    const double ux = a[0], uy = a[1];
    const auto t1 = clock::now();
    latency_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());

    const double speed = std::hypot(ux, uy);
    const double scale = speed > kMaxSpeed ? kMaxSpeed / speed : 1.0;
    pos[0] += kDt * scale * ux, pos[1] += kDt * scale * uy;

    if (rate_hz > 0) {
      next += period;
      if (clock::now() > next) {
        ++overruns;           // this period's work did not fit: start the next one now
        next = clock::now();
      } else {
        std::this_thread::sleep_until(next);
      }
    }
  }
  final_distance.push_back(std::hypot(goal[0] - pos[0], goal[1] - pos[1]));

  double mean_distance = 0;
  for (double d : final_distance) mean_distance += d / final_distance.size();
  std::printf("%s: %ld calls at %s, batch 1, 1 thread\n", path.c_str(), calls,
              rate_hz > 0 ? (std::to_string(static_cast<long>(rate_hz)) + " Hz").c_str()
                          : "full speed");
  std::printf("warm-up: 20 calls in %.1f ms before the loop\n", warmup_ms);
  std::printf("latency per call: median %.1f us, p99 %.1f us, max %.1f us; %ld overruns\n",
              percentile(latency_us, 0.5), percentile(latency_us, 0.99),
              *std::max_element(latency_us.begin(), latency_us.end()), overruns);
  std::printf("plant: %zu episodes, mean distance to goal after %d steps %.3f m\n",
              final_distance.size(), kStepsPerEpisode, mean_distance);
  return 0;
}
