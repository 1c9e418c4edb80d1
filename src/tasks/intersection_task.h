#pragma once
/// \file
/// The intersection task of the paper (spec section 1) for the command line
/// and the experiment runner: algorithms bc, stable_bc, ccil, ccil_stable_bc
/// (the paper's comparison), CCIL with a learned dynamics model
/// (src/augment/ccil_learned.h) and bc_state_noise.
#include "stablebc/envs/intersection.h"
#include "stablebc/tasks/task.h"

namespace stablebc::tasks {

class IntersectionTask final : public Task {
 public:
  explicit IntersectionTask(envs::IntersectionConfig env = {});

  datasets::Dataset collect(int64_t demos, uint64_t seed, std::ostream* log) const override;
  training::TrainRunConfig train_defaults() const override;
  EvalResult evaluate(models::ExportedPolicy& policy, const EvalOptions& options) const override;

 private:
  envs::IntersectionConfig env_;
};

}  // namespace stablebc::tasks
