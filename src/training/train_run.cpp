#include "stablebc/training/train_run.h"

#include <fmt/format.h>
#include <torch/torch.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <ostream>

#include "stablebc/datasets/batching.h"
#include "stablebc/models/torchscript_export.h"
#include "stablebc/common/atomic_file.h"
#include "stablebc/common/error.h"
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

void resolve_algorithm(TrainRunConfig& c) {
  if (c.algorithm == "bc") {
    c.trainer.loss.form = loss::LossForm::kBC;
  } else if (c.algorithm == "stable_bc") {
    c.trainer.loss.form = c.model_based ? loss::LossForm::kModelBased : loss::LossForm::kModelFree;
  } else {
    throw InputError("unknown algorithm '" + c.algorithm + "' (expected bc or stable_bc)");
  }
}

std::string config_json(const TrainRunConfig& c, int64_t batch_size, int64_t n_train,
                        int64_t n_val) {
  const auto& t = c.trainer;
  nlohmann::json j = {
      {"task", c.task},
      {"algorithm", c.algorithm_label.empty() ? c.algorithm : c.algorithm_label},
      {"loss", c.algorithm},
      {"loss_form", loss::to_string(t.loss.form)},
      {"dynamics", c.dynamics},
      {"hidden", c.hidden},
      {"activation", models::to_string(c.activation)},
      {"normalization", c.input_mean.empty() ? to_string(c.normalization) : "fixed"},
      {"input_mean", c.input_mean},
      {"input_std", c.input_std},
      {"output_scale", c.output_scale},
      {"output_offset", c.output_offset},
      {"lambda1_a2", t.loss.lambda_a2},
      {"lambda2_eig", t.loss.lambda_eig},
      {"eig_reduction", loss::to_string(t.loss.eigen.reduction)},
      {"lr", t.lr},
      {"weight_decay", t.weight_decay},
      {"epochs", t.epochs},
      {"batch_size", batch_size},
      {"val_fraction", c.val_fraction},
      {"encoder", c.encoder_path},
      {"seed", c.seed},
      {"train_rows", n_train},
      {"validation_rows", n_val},
  };
  return j.dump(2) + "\n";
}

TrainRunResult run_training(TrainRunConfig c, const datasets::Dataset& raw, std::ostream* log) {
  resolve_algorithm(c);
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
  policy->reset_parameters(models::make_generator(c.seed));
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
  const std::string label = c.algorithm_label.empty() ? c.algorithm : c.algorithm_label;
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
