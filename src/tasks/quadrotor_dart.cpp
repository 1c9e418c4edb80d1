// DART for the quadrotor (Laskey et al. 2017, as spec section 2 describes):
// the expert's executed action is its intended action plus N(0, Sigma) noise,
// the stored label is the intended action, and after each round of data Sigma
// is re-estimated from how far a learner trained on the data so far is from
// the expert: Sigma = mean over trajectories of (1/T) sum_t d_t d_t^T,
// d_t = a_expert(x_t) - a_learner(x_t), over every trajectory collected so far.
#include <fmt/format.h>
#include <torch/types.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <ostream>

#include "stablebc/common/error.h"
#include "stablebc/common/seed.h"
#include "stablebc/tasks/quadrotor_task.h"

namespace stablebc::tasks {
namespace {

Eigen::Matrix3d disagreement_covariance(models::Policy learner, const QuadrotorTaskConfig& c,
                                        const datasets::Dataset& data) {
  torch::NoGradGuard no_grad;
  const auto lo = c.room.lower_bound(), hi = c.room.upper_bound();
  const auto dtype = learner->layers().front()->weight.scalar_type();
  auto pred = learner->forward(data.x.to(dtype)).to(torch::kFloat64);
  // the learner as it would act: clamped to the bounds
  pred = torch::stack({pred.select(1, 0).clamp(lo[0], hi[0]), pred.select(1, 1).clamp(lo[1], hi[1]),
                       pred.select(1, 2).clamp(lo[2], hi[2])},
                      1)
             .contiguous();
  const auto u = data.u.contiguous();
  const double *pp = pred.data_ptr<double>(), *up = u.data_ptr<double>();
  Eigen::Matrix3d sigma = Eigen::Matrix3d::Zero(), traj = Eigen::Matrix3d::Zero();
  int64_t trajectories = 0, steps = 0;
  for (int64_t r = 0; r < data.size(); ++r) {
    const Eigen::Vector3d d(up[3 * r] - pp[3 * r], up[3 * r + 1] - pp[3 * r + 1], up[3 * r + 2] - pp[3 * r + 2]);
    traj += d * d.transpose();
    ++steps;
    if (r + 1 == data.size() || data.episode[r + 1] != data.episode[r]) {
      sigma += traj / static_cast<double>(steps);
      traj.setZero();
      steps = 0;
      ++trajectories;
    }
  }
  return trajectories ? Eigen::Matrix3d(sigma / static_cast<double>(trajectories)) : sigma;
}

std::vector<double> cholesky_rows(const Eigen::Matrix3d& sigma) {
  // A tiny jitter keeps the factor defined for a (nearly) singular Sigma.
  const Eigen::Matrix3d l = (sigma + 1e-12 * Eigen::Matrix3d::Identity()).llt().matrixL();
  std::vector<double> rows(9, 0.0);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j <= i; ++j) rows[3 * i + j] = l(i, j);
  return rows;
}

}  // namespace

std::array<double, 9> dart_noise_covariance(models::Policy learner, const QuadrotorTaskConfig& config,
                                            const datasets::Dataset& data) {
  const Eigen::Matrix3d sigma = disagreement_covariance(std::move(learner), config, data);
  std::array<double, 9> out{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out[static_cast<size_t>(3 * i + j)] = sigma(i, j);
  return out;
}

std::vector<int64_t> QuadrotorTask::rounds_for(int64_t demos) const {
  std::vector<int64_t> rounds;
  for (int64_t d : default_demos())
    if (d < demos) rounds.push_back(d);
  rounds.push_back(demos);
  return rounds;
}

datasets::Dataset QuadrotorTask::collect_rounds(const std::vector<int64_t>& rounds, uint64_t seed,
                                                const std::string& work_dir, int64_t learner_epochs,
                                                std::ostream* log) const {
  if (rounds.empty() || rounds.front() <= 0 || !std::is_sorted(rounds.begin(), rounds.end()) ||
      std::adjacent_find(rounds.begin(), rounds.end()) != rounds.end())
    throw UsageError("dart: the rounds must be ascending positive demo counts");
  std::vector<ExpertFlight> flights;
  Eigen::Matrix3d sigma = Eigen::Matrix3d::Zero();  // the first round is the plain expert
  for (size_t r = 0; r < rounds.size(); ++r) {
    const int64_t first = static_cast<int64_t>(flights.size());
    FlightCollector collector{c_, seed, sigma.isZero() ? std::vector<double>{} : cholesky_rows(sigma), log,
                              fmt::format("dart round {}/{}", r + 1, rounds.size())};
    collector.run(first, rounds[r] - first, rounds.back(), flights);
    if (log)
      *log << fmt::format("[dart] round {}: {} demonstrations, noise std ({:.4f}, {:.4f}, {:.4f}), expert "
                          "success {}/{}\n",
                          r + 1, flights.size(), std::sqrt(sigma(0, 0)), std::sqrt(sigma(1, 1)),
                          std::sqrt(sigma(2, 2)), collector.successes, collector.attempts);
    if (r + 1 == rounds.size()) break;
    // The learner on the data so far (the task's BC settings), resumable.
    auto config = train_config("bc");
    config.algorithm = "dart_learner";
    config.seed = derive_seed(seed, SeedPurpose::kDartLearner, {r});
    config.out_dir = fmt::format("{}/learner_round{}", work_dir, r + 1);
    config.resume = true;
    if (learner_epochs > 0) config.trainer.epochs = learner_epochs;
    config.trainer.log_every = 0;
    config.trainer.checkpoint_every = std::max<int64_t>(1, config.trainer.epochs / 4);
    const auto data = flights_to_dataset(flights);
    const auto learner = training::run_training(config, data, nullptr);
    sigma = disagreement_covariance(learner.policy, c_, data);  // the noise of the next round
  }
  return flights_to_dataset(flights);
}

}  // namespace stablebc::tasks
