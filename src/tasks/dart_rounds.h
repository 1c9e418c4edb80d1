#pragma once
/// \file
/// DART (Laskey et al. 2017) for any task that can collect rounds: the
/// expert's executed action is its own action plus N(0, Sigma) noise, the
/// stored label is the expert's action without that noise (a task whose
/// demonstrator is noisy itself, the arm's, keeps its motor noise in the
/// label, as its plain demonstrations do), and after each round Sigma is
/// re-estimated from a learner trained (the task's BC settings) on the data
/// so far: Sigma = mean over the episodes of (1/T) sum_t d_t d_t^T, d_t =
/// u_t - the learner's action at (x_t, y_t) as it would be executed.
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "stablebc/datasets/dataset.h"
#include "stablebc/models/policy.h"

namespace stablebc::tasks {

class Task;

/// The rounds for `demos` demonstrations run alone: the task's amounts below
/// it, then demos itself.
std::vector<int64_t> dart_rounds_for(const std::vector<int64_t>& amounts, int64_t demos);

/// Sigma of `predicted` ([rows, nu], the learner's executed actions) against
/// data.u, row-major nu x nu.
std::vector<double> dart_disagreement(const torch::Tensor& predicted, const datasets::Dataset& data);
/// The lower Cholesky factor (row-major) of a row-major n x n covariance; a
/// 1e-12 jitter keeps it defined for a (nearly) singular one.
std::vector<double> lower_cholesky(const std::vector<double>& sigma, int64_t n);
/// The learner's actions at data's (x, y), float64.
torch::Tensor learner_actions(models::Policy learner, const datasets::Dataset& data);

/// What a task supplies to DART's rounds.
struct DartRounds {
  /// Collects demonstrations [first, first + count) with the executed action's
  /// noise N(0, L L^T) (empty `chol`: none) and returns every one so far;
  /// progress lines under `label` to the log.
  std::function<datasets::Dataset(int64_t first, int64_t count, const std::vector<double>& chol,
                                  const std::string& label)>
      collect;
  /// The learner's actions as the robot would execute them (e.g. clamped to
  /// the actuator bounds); empty: as predicted.
  std::function<void(torch::Tensor& actions)> as_executed;
};

/// The rounds ending at each count of `rounds` (ascending, the last is the
/// total); learners into work_dir/learner_roundK (resumable); learner_epochs
/// > 0 overrides their epochs.
datasets::Dataset run_dart_rounds(const Task& task, const DartRounds& dart, const std::vector<int64_t>& rounds,
                                  uint64_t seed, const std::string& work_dir, int64_t learner_epochs,
                                  std::ostream* log);

}  // namespace stablebc::tasks
