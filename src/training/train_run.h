#pragma once
/// \file
/// One training run from a dataset to deployable files: build the policy, split
/// the data, train, export. Shared by `stablebc train`, the demo and the
/// experiment runners. Writes into out_dir:
///   policy.pt        TorchScript policy (models/torchscript_export.h)
///   checkpoint.pt    trainer checkpoint (resume with `resume = true`)
///   config.json      the resolved configuration
///   loss_curve.csv   one row per epoch (training/trainer.h)
#include <iosfwd>
#include <string>
#include <vector>

#include "stablebc/datasets/dataset.h"
#include "stablebc/models/policy.h"
#include "stablebc/training/train_settings.h"
#include "stablebc/training/trainer.h"

namespace stablebc::training {

enum class InputNormalization { kNone, kData };  ///< kData: per-column mean/std of the training rows
InputNormalization parse_normalization(const std::string& name);
std::string to_string(InputNormalization n);

/// The training loss; which form of Stable-BC (paper Eq. 7 or 11) is `model_based`.
enum class Loss { kBC, kStableBC };
Loss parse_loss(const std::string& name);  ///< "bc" | "stable_bc"; InputError otherwise
std::string to_string(Loss loss);

struct TrainRunConfig {
  std::string task = "generic";             ///< recorded in the exported policy
  Loss loss = Loss::kBC;                    ///< the loss trained with
  std::string algorithm;                    ///< recorded name (e.g. ccil); empty: the loss's name
  bool model_based = false;                 ///< Stable-BC form (paper Eq. 7 instead of Eq. 11)
  std::string dynamics = "single_integrator";
  std::vector<int64_t> hidden = {64, 64};   ///< hidden layer widths
  models::Activation activation = models::Activation::kReLU;
  InputNormalization normalization = InputNormalization::kData;
  std::vector<double> input_mean, input_std;      ///< fixed normalisation (overrides kData)
  std::vector<double> output_scale, output_offset;  ///< output map; empty = identity
  double val_fraction = 0.0;                ///< episodes held out for validation
  /// A frozen autoencoder (models/autoencoder.h): the policy is trained on
  /// (x, E(y)) and exported with the encoder inside, so it takes (x, y).
  std::string encoder_path;
  /// What the data was (JSON: file, layout, keys, the file's metadata;
  /// sources/data_source.h), written to config.json as "data"; empty: nothing.
  std::string data_origin;
  uint64_t seed = 0;                        ///< weights, split and shuffling
  TrainerOptions trainer;                   ///< optimiser, epochs, lambdas, logging
  std::string out_dir = "results/train";
  bool resume = false;                      ///< continue from out_dir/checkpoint.pt
};

struct TrainRunResult {
  std::vector<EpochRecord> history;
  models::Policy policy{nullptr};
  std::string policy_path;
  std::string config_json;  ///< what was written to config.json
};

/// Applies the loss and model_based to trainer.loss.form.
void resolve_loss_form(TrainRunConfig& config);

TrainRunResult run_training(TrainRunConfig config, const datasets::Dataset& data,
                            std::ostream* log);

// config_json and apply_config_json: train_settings.h.

}  // namespace stablebc::training
