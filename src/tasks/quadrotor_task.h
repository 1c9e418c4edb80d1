#pragma once
/// \file
/// The quadrotor task of the paper (spec section 2): an MPPI expert flies from
/// the left wall through seven spherical obstacles to the goal. Algorithms: bc,
/// stable_bc (model-based: A = d f(x, pi(x)) / dx, 6x6) and dart (expert data
/// with noise injected into the executed action, src/tasks/quadrotor_dart.cpp).
/// Test: Gaussian action noise; metric: success rate.
#include <vector>

#include "stablebc/tasks/quadrotor_flights.h"
#include "stablebc/tasks/task.h"

namespace stablebc::tasks {

class QuadrotorTask final : public Task {
 public:
  explicit QuadrotorTask(QuadrotorTaskConfig config = {}) : c_(std::move(config)) {}

  const QuadrotorTaskConfig& config() const { return c_; }
  std::string name() const override { return "quadrotor"; }
  int64_t nx() const override { return 6; }
  int64_t ny() const override { return 0; }
  int64_t nu() const override { return 3; }
  std::vector<std::string> algorithms() const override { return {"bc", "stable_bc", "dart"}; }
  std::vector<int64_t> default_demos() const override { return {5, 10, 20, 40, 60, 100}; }
  std::vector<int> test_cases() const override { return {1}; }
  std::string test_name(int test_case) const override;
  std::string metric_name() const override { return "success rate"; }
  bool lower_is_better() const override { return false; }

  /// Only successful expert flights are kept; demonstration d is flown from
  /// stream d (retrying new starts after a failure), so the data is nested.
  datasets::Dataset collect(int64_t demos, uint64_t seed, std::ostream* log) const override;
  training::TrainRunConfig train_config(const std::string& algorithm) const override;
  EvalResult evaluate(models::ExportedPolicy& policy, const EvalOptions& options) const override;

  bool nested_demos() const override { return true; }
  bool collects_own_data(const std::string& algorithm) const override { return algorithm == "dart"; }
  datasets::Dataset collect_own(const std::string& algorithm, const std::vector<int64_t>& rounds,
                                uint64_t seed, const std::string& work_dir, int64_t learner_epochs,
                                std::ostream* log) const override;

  /// DART's rounds for `demos` demonstrations: the paper's demo counts below
  /// it, then demos itself.
  std::vector<int64_t> collection_rounds(const std::string& algorithm, int64_t demos) const override;

 private:
  QuadrotorTaskConfig c_;
};

}  // namespace stablebc::tasks
