#include "stablebc/training/train_run.h"

#include <fmt/format.h>
#include <torch/types.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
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
      {"stability", loss::to_string(t.loss.eigen.stability)},
      {"stability_dt", t.loss.eigen.dt},
      {"stability_margin", t.loss.eigen.margin},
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

namespace {

template <class T>
T value_of(const nlohmann::json& j, const std::string& key, const std::string& source) {
  try {
    return j.at(key).get<T>();
  } catch (const nlohmann::json::exception&) {
    throw InputError(fmt::format("{}: key '{}' has the wrong type ({})", source, key, j.at(key).dump()));
  }
}

}  // namespace

void apply_config_json(TrainRunConfig& c, const std::string& text, const std::string& source) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(fmt::format("{}: not JSON ({})", source, e.what()));
  }
  if (!j.is_object()) throw InputError(source + ": expected a JSON object of settings");
  auto& t = c.trainer;
  for (const auto& [key, value] : j.items()) {
    auto get_string = [&] { return value_of<std::string>(j, key, source); };
    auto get_double = [&] { return value_of<double>(j, key, source); };
    auto get_doubles = [&] { return value_of<std::vector<double>>(j, key, source); };
    auto get_int = [&] {
      if (!value.is_number_integer()) throw InputError(fmt::format("{}: key '{}' must be an integer, got {}", source, key, value.dump()));
      return value.get<int64_t>();
    };
    try {
      if (key == "task") c.task = get_string();
      else if (key == "algorithm") c.algorithm_label = get_string();
      else if (key == "loss") {
        c.algorithm = get_string();
        if (c.algorithm != "bc" && c.algorithm != "stable_bc")
          throw InputError(fmt::format("{}: key 'loss' must be bc or stable_bc, got '{}'", source, c.algorithm));
      }
      else if (key == "loss_form") {
        const auto form = loss::parse_loss_form(get_string());
        if (form != loss::LossForm::kBC) c.model_based = form == loss::LossForm::kModelBased;
      } else if (key == "dynamics") c.dynamics = get_string();
      else if (key == "hidden") {
        c.hidden.clear();
        if (!value.is_array() || value.empty())
          throw InputError(fmt::format("{}: key 'hidden' must be a list of positive integers, got {}", source, value.dump()));
        for (const auto& w : value) {
          if (!w.is_number_integer() || w.get<int64_t>() <= 0)
            throw InputError(fmt::format("{}: key 'hidden' must be a list of positive integers, got {}", source, value.dump()));
          c.hidden.push_back(w.get<int64_t>());
        }
      }
      else if (key == "activation") c.activation = models::parse_activation(get_string());
      else if (key == "normalization") {
        const auto n = get_string();
        if (n != "fixed") c.normalization = parse_normalization(n);
      } else if (key == "input_mean") c.input_mean = get_doubles();
      else if (key == "input_std") c.input_std = get_doubles();
      else if (key == "output_scale") c.output_scale = get_doubles();
      else if (key == "output_offset") c.output_offset = get_doubles();
      else if (key == "lambda1_a2") t.loss.lambda_a2 = get_double();
      else if (key == "lambda2_eig") t.loss.lambda_eig = get_double();
      else if (key == "eig_reduction") t.loss.eigen.reduction = loss::parse_reduction(get_string());
      else if (key == "stability") t.loss.eigen.stability = loss::parse_stability(get_string());
      else if (key == "stability_dt") t.loss.eigen.dt = get_double();
      else if (key == "stability_margin") t.loss.eigen.margin = get_double();
      else if (key == "lr") t.lr = get_double();
      else if (key == "weight_decay") t.weight_decay = get_double();
      else if (key == "epochs") t.epochs = get_int();
      else if (key == "batch_size") t.batch_size = get_int();
      else if (key == "val_fraction") c.val_fraction = get_double();
      else if (key == "encoder") c.encoder_path = get_string();
      else if (key == "seed") {
        if (!value.is_number_unsigned())
          throw InputError(fmt::format("{}: key 'seed' must be a non-negative integer, got {}", source, value.dump()));
        c.seed = value.get<uint64_t>();
      } else if (key == "train_rows" || key == "validation_rows") continue;  // the data's, not settings
      else throw InputError(fmt::format("{}: unknown key '{}'", source, key));
    } catch (const InputError& e) {
      const std::string what = e.what();
      if (what.rfind(source, 0) == 0) throw;
      throw InputError(fmt::format("{}: key '{}': {}", source, key, what));
    }
  }
  const bool fixed = j.contains("normalization") && j.at("normalization") == "fixed";
  if (fixed && c.input_mean.empty())
    throw InputError(source + ": normalization 'fixed' needs input_mean and input_std");
  if (j.contains("normalization") && !fixed) {
    c.input_mean.clear();
    c.input_std.clear();
  }
  if (t.epochs <= 0) throw InputError(fmt::format("{}: key 'epochs' must be positive, got {}", source, t.epochs));
  if (t.batch_size < 0)
    throw InputError(fmt::format("{}: key 'batch_size' must be >= 0, got {}", source, t.batch_size));
  if (!(t.lr > 0)) throw InputError(fmt::format("{}: key 'lr' must be positive, got {}", source, t.lr));
  for (auto [name, v] : {std::pair<const char*, double>{"lambda1_a2", t.loss.lambda_a2},
                         {"lambda2_eig", t.loss.lambda_eig}, {"weight_decay", t.weight_decay}})
    if (!(v >= 0) || !std::isfinite(v))
      throw InputError(fmt::format("{}: key '{}' must be a finite number >= 0, got {}", source, name, v));
  if (!(c.val_fraction >= 0 && c.val_fraction <= 0.95))
    throw InputError(fmt::format("{}: key 'val_fraction' must be in 0..0.95, got {}", source, c.val_fraction));
  if (!(t.loss.eigen.dt > 0) || !std::isfinite(t.loss.eigen.dt))
    throw InputError(fmt::format("{}: key 'stability_dt' must be a positive number, got {}", source, t.loss.eigen.dt));
  if (!(t.loss.eigen.margin >= 0 && t.loss.eigen.margin < 1))
    throw InputError(fmt::format("{}: key 'stability_margin' must be in [0, 1), got {}", source, t.loss.eigen.margin));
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
