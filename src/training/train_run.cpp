#include "stablebc/training/train_run.h"

#include <fmt/format.h>
#include <torch/types.h>

#include <cmath>
#include <filesystem>
#include <ostream>

#include "stablebc/datasets/batching.h"
#include "stablebc/models/torchscript_export.h"
#include "stablebc/common/atomic_file.h"
#include "stablebc/common/error.h"
#include "stablebc/common/seed.h"
#include "stablebc/dynamics/dynamics.h"

namespace stablebc::training {

InputNormalization parse_normalization(const std::string& name) {
  if (name == "none") return InputNormalization::kNone;
  if (name == "data") return InputNormalization::kData;
  throw InputError("unknown normalisation '" + name + "' (expected none or data)");
}

std::string to_string(InputNormalization n) {
  return n == InputNormalization::kNone ? "none" : "data";
}

Loss parse_loss(const std::string& name) {
  if (name == "bc") return Loss::kBC;
  if (name == "stable_bc") return Loss::kStableBC;
  throw InputError("unknown loss '" + name + "' (expected bc or stable_bc)");
}

std::string to_string(Loss loss) { return loss == Loss::kBC ? "bc" : "stable_bc"; }

void resolve_loss_form(TrainRunConfig& c) {
  if (c.loss == Loss::kBC) c.trainer.loss.form = loss::LossForm::kBC;
  else c.trainer.loss.form = c.model_based ? loss::LossForm::kModelBased : loss::LossForm::kModelFree;
}

TrainRunResult run_training(TrainRunConfig c, const datasets::Dataset& raw, std::ostream* log) {
  resolve_loss_form(c);
  // With an encoder the policy learns on the codes of y.
  models::Autoencoder encoder{nullptr};
  datasets::Dataset data = raw;
  if (!c.encoder_path.empty()) {
    encoder = models::load_autoencoder(c.encoder_path);
    if (encoder->options().input() != raw.ny())
      throw InputError(fmt::format("{}: the autoencoder takes {} pixels, the data has {} y columns",
                                   c.encoder_path, encoder->options().input(), raw.ny()));
    torch::NoGradGuard no_grad;
    encoder->eval();
    data.y = encoder->encode(raw.y.to(torch::kFloat32)).to(torch::kFloat64).contiguous();
  }
  const auto dyn = dynamics::make_dynamics(c.dynamics, data.nx());
  if (dyn->nx() != data.nx() || dyn->nu() != data.nu())
    throw InputError(fmt::format("dynamics '{}' has nx={}, nu={} but the data has nx={}, nu={}",
                                 c.dynamics, dyn->nx(), dyn->nu(), data.nx(), data.nu()));
  const auto split = datasets::split_by_episode(data, c.val_fraction, c.seed);

  models::Policy policy(models::PolicyOptions(data.nx(), data.ny(), data.nu())
                            .hidden(c.hidden)
                            .activation(c.activation));
  policy->reset_parameters(models::make_generator(derive_seed(c.seed, SeedPurpose::kWeights)));
  const int64_t ns = data.nx() + data.ny();
  if (!c.input_mean.empty() || !c.input_std.empty()) {
    if (static_cast<int64_t>(c.input_mean.size()) != ns || static_cast<int64_t>(c.input_std.size()) != ns)
      throw InputError(fmt::format("input normalisation needs {} means and stds, got {} and {}", ns,
                                   c.input_mean.size(), c.input_std.size()));
    policy->set_input_normalization(torch::tensor(c.input_mean), torch::tensor(c.input_std));
  } else if (c.normalization == InputNormalization::kData) {
    const auto stats = datasets::column_stats(split.train.state());
    policy->set_input_normalization(stats.mean, stats.std);
  }
  if (!c.output_scale.empty() || !c.output_offset.empty()) {
    if (static_cast<int64_t>(c.output_scale.size()) != data.nu() ||
        static_cast<int64_t>(c.output_offset.size()) != data.nu())
      throw InputError(fmt::format("output map needs {} scales and offsets", data.nu()));
    policy->set_output_affine(torch::tensor(c.output_scale), torch::tensor(c.output_offset));
  }

  ensure_directory(c.out_dir);
  c.trainer.seed = c.seed;
  c.trainer.checkpoint_path = c.out_dir + "/checkpoint.pt";
  const std::string label = c.algorithm.empty() ? to_string(c.loss) : c.algorithm;
  if (c.trainer.label == "train") c.trainer.label = label;
  Trainer trainer(policy, dyn.get(), c.trainer, log);
  const int64_t batch = trainer.resolved_batch_size(split.train.size());
  TrainRunResult result;
  result.config_json = config_json(c, batch, split.train.size(), split.validation.size());
  // A resumed run writes its config only once the checkpoint has been accepted,
  // so a refused resume leaves the folder describing what is in it.
  const bool resuming = c.resume && std::filesystem::exists(c.trainer.checkpoint_path);
  if (!resuming) write_text_atomically(c.out_dir + "/config.json", result.config_json);
  result.history = trainer.fit(split.train, split.validation, c.resume);
  if (resuming) write_text_atomically(c.out_dir + "/config.json", result.config_json);
  write_text_atomically(c.out_dir + "/loss_curve.csv", history_csv(result.history));
  result.policy_path = c.out_dir + "/policy.pt";
  models::export_policy(policy, {label, c.dynamics, c.task, encoder ? encoder.get() : nullptr},
                        result.policy_path);
  result.policy = policy;
  return result;
}

}  // namespace stablebc::training
