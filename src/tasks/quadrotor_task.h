#pragma once
/// \file
/// The quadrotor task of the paper (spec section 2): an MPPI expert flies from
/// the left wall through seven spherical obstacles to the goal. Algorithms: bc,
/// stable_bc (model-based: A = d f(x, pi(x)) / dx, 6x6) and dart (expert data
/// with noise injected into the executed action, src/tasks/quadrotor_dart.cpp).
/// Test: Gaussian action noise; metric: success rate.
#include <array>
#include <vector>

#include "stablebc/tasks/quadrotor_flights.h"
#include "stablebc/tasks/task.h"

namespace stablebc::tasks {

/// DART's noise estimate after training `learner` on `data` (spec section 2):
/// Sigma = mean over the episodes of (1/T) sum_t d_t d_t^T, d_t = u_t - the
/// learner's action at x_t clamped to the action bounds; row-major 3x3.
std::array<double, 9> dart_noise_covariance(models::Policy learner, const QuadrotorTaskConfig& config,
                                            const datasets::Dataset& data);

class QuadrotorTask final : public Task, public RoundCollection {
 public:
  explicit QuadrotorTask(QuadrotorTaskConfig config = {});

  const QuadrotorTaskConfig& config() const { return c_; }

  /// Only successful expert flights are kept; demonstration d is flown from
  /// seeds derived from (seed, demonstration d, attempt) (retrying new starts
  /// after a failure), so the data is nested.
  datasets::Dataset collect(int64_t demos, uint64_t seed, std::ostream* log) const override;
  training::TrainRunConfig train_defaults() const override;
  EvalResult evaluate(models::ExportedPolicy& policy, const EvalOptions& options) const override;

  const RoundCollection* round_collection() const override { return this; }

  /// DART's rounds for `demos` demonstrations: the paper's demo counts below
  /// it, then demos itself.
  std::vector<int64_t> rounds_for(int64_t demos) const override;
  /// DART's data (src/tasks/quadrotor_dart.cpp): noise-injected rounds, the
  /// learners trained with the task's BC settings.
  datasets::Dataset collect_rounds(const std::vector<int64_t>& rounds, uint64_t seed, const std::string& work_dir,
                                   int64_t learner_epochs, std::ostream* log) const override;

 private:
  QuadrotorTaskConfig c_;
};

}  // namespace stablebc::tasks
