#pragma once
/// \file
/// Trains a policy with the BC or Stable-BC loss: Adam, seeded shuffling,
/// per-epoch logs of every loss term, atomic checkpoints and exact resume.
#include <torch/types.h>

#include <cstdint>
#include <iosfwd>
#include <limits>
#include <string>
#include <vector>

#include "stablebc/common/error.h"
#include "stablebc/datasets/dataset.h"
#include "stablebc/models/policy.h"
#include "stablebc/dynamics/dynamics.h"
#include "stablebc/loss/stable_bc_loss.h"

namespace stablebc::training {

struct TrainerOptions {
  loss::StableBcLossOptions loss;   ///< form, lambdas, reduction
  double lr = 1e-4;                 ///< Adam learning rate
  double weight_decay = 0.0;        ///< Adam L2 weight decay
  double grad_clip = 0.0;           ///< largest total L2 norm of the gradient per step; 0: no clipping
  int64_t epochs = 4000;            ///< passes over the training data
  int64_t batch_size = 0;           ///< rows per step; 0: training rows / 10 (the reference)
  uint64_t seed = 0;                ///< shuffling seed (weights are seeded by the caller)
  int64_t log_every = 100;          ///< epochs between progress lines; 0: silent
  int64_t checkpoint_every = 0;     ///< epochs between checkpoints; 0: only at the end
  std::string checkpoint_path;      ///< empty: no checkpoints
  std::string label = "train";      ///< prefix of progress lines
};

/// One line of the loss curve: means over the epoch's steps.
struct EpochRecord {
  int64_t epoch = 0;                 ///< 1-based
  double total = 0, mse = 0, eig = 0, a2 = 0;
  double val_mse = std::numeric_limits<double>::quiet_NaN();  ///< NaN without validation data
  double unstable_fraction = 0;      ///< samples with an eigenvalue of positive real part
  int64_t skipped_samples = 0;       ///< left out of the eigenvalue term (non-finite or defective A)
  int64_t eigvals_samples = 0;       ///< samples of the epoch whose A went through torch::linalg::eigvals
  int64_t zeroed_gradients = 0;      ///< samples whose eigenvalue gradient was non-finite
  double seconds = 0;                ///< wall time since the start of training
};

/// Training that diverges throws TrainingDiverged (common/error.h).
using stablebc::TrainingDiverged;

/// The epoch records as CSV text (header: epoch,total,mse,eig,a2,val_mse,...).
std::string history_csv(const std::vector<EpochRecord>& history);

/// The policy's training loop. The toolkit's two other networks train in
/// loops of their own on purpose: the autoencoder (training/autoencoder_training.h)
/// is a minibatch MSE fit retrained per repetition, and CCIL's learned dynamics
/// (augment/ccil_learned.h) a full-batch fit with a Lipschitz penalty; neither
/// has the loss terms, validation, per-term divergence report, checkpoints or
/// exact resume that this loop exists for, and folding them in would give it
/// options only they use. All three share the seed scheme, the initialiser
/// (models/initialization.h), the batching (datasets/batching.h) and throw
/// TrainingDiverged on a non-finite loss.
class Trainer {
 public:
  /// `dyn` may be null for BC. Progress lines go to `log` (may be null).
  Trainer(models::Policy policy, const dynamics::Dynamics* dyn, TrainerOptions options,
          std::ostream* log);

  /// Trains on `train` (validation MSE on `validation` if it has rows). With
  /// `resume` and an existing checkpoint, continues from it: the result is the
  /// same, bit for bit, as an uninterrupted run.
  std::vector<EpochRecord> fit(const datasets::Dataset& train,
                               const datasets::Dataset& validation, bool resume = false);

  /// The batch size fit() uses for `n_train` rows.
  int64_t resolved_batch_size(int64_t n_train) const;

 private:
  models::Policy policy_;
  const dynamics::Dynamics* dyn_;
  TrainerOptions options_;
  std::ostream* log_;
};

}  // namespace stablebc::training
