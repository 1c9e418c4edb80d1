#pragma once
/// \file
/// A training checkpoint: policy weights and buffers, the optimiser state, the
/// last finished epoch, the loss history and a fingerprint of the configuration
/// (a checkpoint of another run is refused). Written atomically.
#include <string>
#include <vector>

#include "stablebc/models/policy.h"
#include "stablebc/training/trainer.h"

namespace torch::optim {
class Optimizer;
}

namespace stablebc::training {

struct CheckpointState {
  int64_t epoch = 0;
  std::vector<EpochRecord> history;
};

void save_checkpoint(const std::string& path, const std::string& fingerprint,
                     models::Policy& policy, torch::optim::Optimizer& optimizer,
                     const CheckpointState& state);

/// Loads into `policy` and `optimizer`; throws InputError naming the file when it
/// is unreadable or its fingerprint differs from `fingerprint`.
CheckpointState load_checkpoint(const std::string& path, const std::string& fingerprint,
                                models::Policy& policy, torch::optim::Optimizer& optimizer);

}  // namespace stablebc::training
