#pragma once
/// \file
/// The intersection task of the paper (spec section 1) for the command line
/// and the experiment runner: algorithms bc, stable_bc, ccil, ccil_stable_bc.
#include "stablebc/augment/ccil.h"
#include "stablebc/augment/ccil_learned.h"
#include "stablebc/envs/intersection.h"
#include "stablebc/tasks/task.h"

namespace stablebc::tasks {

class IntersectionTask final : public Task {
 public:
  explicit IntersectionTask(envs::IntersectionConfig env = {}, augment::CcilOptions ccil = {})
      : env_(env), ccil_(ccil) {}

  std::string name() const override { return "intersection"; }
  int64_t nx() const override { return 2; }
  int64_t ny() const override { return 2; }
  int64_t nu() const override { return 2; }
  /// ccil*: the reference's augmentation with the known car dynamics;
  /// ccil_learned*: CCIL with a learned dynamics model (src/augment/ccil_learned.h).
  std::vector<std::string> algorithms() const override {
    return {"bc", "stable_bc", "ccil", "ccil_stable_bc", "ccil_learned", "ccil_learned_stable_bc"};
  }
  std::vector<std::string> default_algorithms() const override {
    return {"bc", "stable_bc", "ccil", "ccil_stable_bc"};
  }
  std::vector<int64_t> default_demos() const override { return {2, 5, 10, 20}; }
  std::vector<int> test_cases() const override { return {1, 2, 3}; }
  std::string test_name(int test_case) const override;
  std::string metric_name() const override { return "total cost"; }
  bool lower_is_better() const override { return true; }

  datasets::Dataset collect(int64_t demos, uint64_t seed, std::ostream* log) const override;
  training::TrainRunConfig train_config(const std::string& algorithm) const override;
  datasets::Dataset training_data(const std::string& algorithm, const datasets::Dataset& demos,
                                  uint64_t seed) const override;
  EvalResult evaluate(models::ExportedPolicy& policy, const EvalOptions& options) const override;

 private:
  envs::IntersectionConfig env_;
  augment::CcilOptions ccil_;
  augment::LearnedCcilOptions ccil_learned_;
};

}  // namespace stablebc::tasks
