#include "stablebc/tasks/dart_rounds.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <torch/types.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <ostream>

#include "stablebc/common/error.h"
#include "stablebc/common/seed.h"
#include "stablebc/tasks/task.h"

namespace stablebc::tasks {

std::vector<int64_t> dart_rounds_for(const std::vector<int64_t>& amounts, int64_t demos) {
  std::vector<int64_t> rounds;
  for (int64_t d : amounts)
    if (d < demos) rounds.push_back(d);
  rounds.push_back(demos);
  return rounds;
}

std::vector<double> dart_disagreement(const torch::Tensor& predicted_in, const datasets::Dataset& data) {
  const int64_t nu = data.nu();
  TORCH_CHECK(predicted_in.dim() == 2 && predicted_in.size(0) == data.size() && predicted_in.size(1) == nu,
              "dart_disagreement: predictions ", predicted_in.sizes(), " for ", data.size(), " rows of ", nu,
              " actions");
  const auto pred = predicted_in.to(torch::kFloat64).contiguous();
  const auto u = data.u.contiguous();
  const double *pp = pred.data_ptr<double>(), *up = u.data_ptr<double>();
  Eigen::MatrixXd sigma = Eigen::MatrixXd::Zero(nu, nu), traj = Eigen::MatrixXd::Zero(nu, nu);
  Eigen::VectorXd d(nu);
  int64_t trajectories = 0, steps = 0;
  for (int64_t r = 0; r < data.size(); ++r) {
    for (int64_t i = 0; i < nu; ++i) d[i] = up[nu * r + i] - pp[nu * r + i];
    traj += d * d.transpose();
    ++steps;
    if (r + 1 == data.size() || data.episode[static_cast<size_t>(r + 1)] != data.episode[static_cast<size_t>(r)]) {
      sigma += traj / static_cast<double>(steps);
      traj.setZero();
      steps = 0;
      ++trajectories;
    }
  }
  if (trajectories) sigma /= static_cast<double>(trajectories);
  std::vector<double> out(static_cast<size_t>(nu * nu));
  for (int64_t i = 0; i < nu; ++i)
    for (int64_t j = 0; j < nu; ++j) out[static_cast<size_t>(nu * i + j)] = sigma(i, j);
  return out;
}

std::vector<double> lower_cholesky(const std::vector<double>& sigma, int64_t n) {
  Eigen::MatrixXd s(n, n);
  for (int64_t i = 0; i < n; ++i)
    for (int64_t j = 0; j < n; ++j) s(i, j) = sigma[static_cast<size_t>(n * i + j)];
  const Eigen::MatrixXd l = (s + 1e-12 * Eigen::MatrixXd::Identity(n, n)).llt().matrixL();
  std::vector<double> rows(static_cast<size_t>(n * n), 0.0);
  for (int64_t i = 0; i < n; ++i)
    for (int64_t j = 0; j <= i; ++j) rows[static_cast<size_t>(n * i + j)] = l(i, j);
  return rows;
}

torch::Tensor learner_actions(models::Policy learner, const datasets::Dataset& data) {
  torch::NoGradGuard no_grad;
  const auto dtype = learner->layers().front()->weight.scalar_type();
  return learner->forward(torch::cat({data.x, data.y}, 1).to(dtype)).to(torch::kFloat64).contiguous();
}

datasets::Dataset run_dart_rounds(const Task& task, const DartRounds& dart, const std::vector<int64_t>& rounds,
                                  uint64_t seed, const std::string& work_dir, int64_t learner_epochs,
                                  std::ostream* log) {
  if (rounds.empty() || rounds.front() <= 0 || !std::is_sorted(rounds.begin(), rounds.end()) ||
      std::adjacent_find(rounds.begin(), rounds.end()) != rounds.end())
    throw UsageError(fmt::format("dart: the rounds must be ascending positive demo counts, got {}", fmt::join(rounds, ", ")));
  std::vector<double> sigma;  // the first round is the plain expert
  int64_t collected = 0;
  datasets::Dataset data;
  for (size_t r = 0; r < rounds.size(); ++r) {
    const auto chol = sigma.empty() ? std::vector<double>{} : lower_cholesky(sigma, task.nu());
    data = dart.collect(collected, rounds[r] - collected, chol, fmt::format("dart round {}/{}", r + 1, rounds.size()));
    collected = rounds[r];
    if (log) {
      std::string stds;
      for (int64_t i = 0; i < task.nu(); ++i)
        stds += fmt::format("{}{:.4f}", i ? ", " : "", sigma.empty() ? 0.0 : std::sqrt(sigma[static_cast<size_t>(i * task.nu() + i)]));
      *log << fmt::format("[dart] round {}: {} demonstrations, noise std ({})\n", r + 1, collected, stds);
    }
    if (r + 1 == rounds.size()) break;
    // The learner on the data so far (the task's BC settings), resumable.
    auto config = task.train_config("bc");
    config.algorithm = "dart_learner";
    config.seed = derive_seed(seed, SeedPurpose::kDartLearner, {r});
    config.out_dir = fmt::format("{}/learner_round{}", work_dir, r + 1);
    config.resume = true;
    if (learner_epochs > 0) config.trainer.epochs = learner_epochs;
    config.trainer.log_every = 0;
    config.trainer.checkpoint_every = std::max<int64_t>(1, config.trainer.epochs / 4);
    const auto learner = training::run_training(config, data, nullptr);
    auto executed = learner_actions(learner.policy, data);
    if (dart.as_executed) dart.as_executed(executed);
    sigma = dart_disagreement(executed, data);  // the noise of the next round
  }
  return data;
}

}  // namespace stablebc::tasks
