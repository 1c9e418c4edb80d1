#include "stablebc/training/train_settings.h"

#include <unistd.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <utility>

#include "stablebc/common/error.h"
#include "stablebc/common/json_keys.h"
#include "stablebc/dynamics/dynamics.h"
#include "stablebc/training/train_run.h"

namespace stablebc::training {
namespace {

using Json = nlohmann::json;

// A value that fails its check: what was expected ("a positive number"),
// or a whole message from a parser that says it better.
struct BadValue {
  explicit BadValue(std::string what_was_expected, std::string whole_message = "")
      : expected(std::move(what_was_expected)), message(std::move(whole_message)) {}
  std::string expected;
  std::string message;  ///< replaces "must be <expected>" when set
};

std::string describe(const BadValue& bad, const std::string& got) {
  return bad.message.empty() ? "must be " + bad.expected + ", got " + got : bad.message;
}

// ---- value readers: each checks the JSON type and range, throws BadValue ----

double number(const Json& v) {
  if (!v.is_number()) throw BadValue{"a number"};
  const double x = v.get<double>();
  if (!std::isfinite(x)) throw BadValue{"a finite number"};
  return x;
}
double positive(const Json& v) {
  const double x = number(v);
  if (!(x > 0)) throw BadValue{"a positive number"};
  return x;
}
double non_negative(const Json& v) {
  if (!v.is_number() || !std::isfinite(v.get<double>()) || !(v.get<double>() >= 0))
    throw BadValue{"a finite number >= 0"};
  return v.get<double>();
}
double in_range(const Json& v, double lo, double hi, bool hi_open) {
  const double x = number(v);
  if (!(x >= lo && (hi_open ? x < hi : x <= hi)))
    throw BadValue{fmt::format("in {}{}, {}{}", "[", lo, hi, hi_open ? ")" : "]")};
  return x;
}
int64_t integer(const Json& v, int64_t min) {
  if (!v.is_number_integer() || v.get<int64_t>() < min)
    throw BadValue{min == 1 ? "a positive integer" : fmt::format("an integer >= {}", min)};
  return v.get<int64_t>();
}
std::string text(const Json& v) {
  if (!v.is_string()) throw BadValue{"a string"};
  return v.get<std::string>();
}
std::vector<double> numbers(const Json& v) {
  if (!v.is_array()) throw BadValue{"a list of numbers"};
  std::vector<double> out;
  for (const auto& x : v) {
    if (!x.is_number()) throw BadValue{"a list of numbers"};
    out.push_back(x.get<double>());
  }
  return out;
}
// A name parsed by the library's own parser, whose message says what it takes.
template <class Parse>
auto named(const Json& v, Parse parse) {
  const auto name = text(v);
  try {
    return parse(name);
  } catch (const std::exception& e) {
    throw BadValue{"", e.what()};  // "unknown activation 'gelu' (expected relu or tanh)"
  }
}

// ---- the schema --------------------------------------------------------------

enum class Role {
  kSetting,  ///< written to config.json, read back, settable in a reproduction
  kRunName,  ///< written and read, but names the run: a reproduction cannot set it
  kData,     ///< written (the run's data), ignored when read
  kControl,  ///< how a run reports (progress, checkpoints): read, never written
};

struct Field {
  const char* key;      ///< in config.json
  Role role;
  const char* flag;     ///< "" for none; several names comma-separated
  const char* aliases;  ///< --set names besides the key, comma-separated
  const char* help;
  std::function<Json(const TrainRunConfig&)> get;
  std::function<void(TrainRunConfig&, const Json&)> set;
  bool written_at_default = true;  ///< false: omitted from config.json at its default (added after the paper's records)
  bool is_switch = false;          ///< its flag takes no value; given, it sets `switch_value`
  const char* switch_value = "";
};

// A network's hidden layers must fit the machine: its weights, their
// gradients and Adam's two moments (float32), refused before anything is
// allocated. A network this large is a typo, not a policy.
void check_network_fits(const std::vector<int64_t>& w) {
  // Each layer also costs its modules and autograd's nodes (measured: 20,000
  // layers of width 1 took 580 MB), and no policy here has more than a few.
  constexpr size_t kMaxLayers = 1000;
  if (w.size() > kMaxLayers)
    throw BadValue{"", fmt::format("is {} hidden layers; at most {} are allowed", w.size(), kMaxLayers)};
  double weights = 0;
  for (size_t i = 0; i < w.size(); ++i)
    weights += static_cast<double>(w[i]) * (1.0 + (i + 1 < w.size() ? static_cast<double>(w[i + 1]) : 0.0));
  const double need = 16.0 * weights;
  const double memory = static_cast<double>(::sysconf(_SC_PHYS_PAGES)) * static_cast<double>(::sysconf(_SC_PAGESIZE));
  if (memory > 0 && need > memory / 2)
    throw BadValue{"", fmt::format("is {} hidden layers whose weights alone, with their gradients and Adam's state, "
                                   "would take {:.1f} GB, more than half of this machine's {:.1f} GB",
                                   w.size(), need / 1e9, memory / 1e9)};
}

std::vector<int64_t> widths(const Json& v) {
  if (v.is_number_integer() && v.get<int64_t>() > 0) return {v.get<int64_t>()};  // one layer, as `--hidden 64`
  if (!v.is_array() || v.empty()) throw BadValue{"a list of positive integers"};
  std::vector<int64_t> out;
  for (const auto& w : v) {
    if (!w.is_number_integer() || w.get<int64_t>() < 1) throw BadValue{"a list of positive integers"};
    out.push_back(w.get<int64_t>());
  }
  check_network_fits(out);
  return out;
}

std::string dynamics_name(const Json& v) {
  const auto name = text(v);
  const auto known = dynamics::dynamics_list();
  if (std::find(known.begin(), known.end(), name) == known.end()) {
    std::string list;
    for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
    throw BadValue{"one of " + list};
  }
  return name;
}

// One line per setting. `get` reads the member, `set` checks and writes it.
const std::vector<Field>& fields() {
  using C = TrainRunConfig;
  static const std::vector<Field> table = {
      {"task", Role::kRunName, "", "", "",  //
       [](const C& c) { return Json(c.task); }, [](C& c, const Json& v) { c.task = text(v); }},
      {"algorithm", Role::kRunName, "", "", "",
       [](const C& c) { return Json(c.algorithm.empty() ? to_string(c.loss) : c.algorithm); },
       [](C& c, const Json& v) { c.algorithm = text(v); }},
      {"loss", Role::kRunName, "", "", "", [](const C& c) { return Json(to_string(c.loss)); },
       [](C& c, const Json& v) {
         try {
           c.loss = parse_loss(text(v));
         } catch (const InputError&) {
           throw BadValue{"bc or stable_bc"};
         }
       }},
      {"loss_form", Role::kRunName, "--model-based", "",
       "Stable-BC in its model-based form (paper Eq. 7); with no y columns both forms coincide",
       [](const C& c) { return Json(loss::to_string(c.trainer.loss.form)); },
       [](C& c, const Json& v) {
         const auto form = named(v, loss::parse_loss_form);
         if (form != loss::LossForm::kBC) c.model_based = form == loss::LossForm::kModelBased;
       },
       true, /*is_switch=*/true, "stable_bc_model_based"},
      {"dynamics", Role::kSetting, "--dynamics", "", "Robot dynamics x_dot = f(x, u)",
       [](const C& c) { return Json(c.dynamics); }, [](C& c, const Json& v) { c.dynamics = dynamics_name(v); }},
      {"hidden", Role::kSetting, "--hidden", "", "Hidden layer widths",
       [](const C& c) { return Json(c.hidden); }, [](C& c, const Json& v) { c.hidden = widths(v); }},
      {"activation", Role::kSetting, "--activation", "", "Hidden activation (relu or tanh)",
       [](const C& c) { return Json(models::to_string(c.activation)); },
       [](C& c, const Json& v) { c.activation = named(v, models::parse_activation); }},
      // "fixed": input_mean and input_std hold the normalisation (checked after all keys).
      {"normalization", Role::kSetting, "--normalize", "",
       "Input normalisation: per-column mean/std of the data, or none",
       [](const C& c) { return Json(c.input_mean.empty() ? to_string(c.normalization) : "fixed"); },
       [](C& c, const Json& v) {
         if (text(v) == "fixed") return;
         c.normalization = named(v, parse_normalization);
         c.input_mean.clear();
         c.input_std.clear();
       }},
      {"input_mean", Role::kSetting, "", "", "", [](const C& c) { return Json(c.input_mean); },
       [](C& c, const Json& v) { c.input_mean = numbers(v); }},
      {"input_std", Role::kSetting, "", "", "", [](const C& c) { return Json(c.input_std); },
       [](C& c, const Json& v) { c.input_std = numbers(v); }},
      {"output_scale", Role::kSetting, "", "", "", [](const C& c) { return Json(c.output_scale); },
       [](C& c, const Json& v) { c.output_scale = numbers(v); }},
      {"output_offset", Role::kSetting, "", "", "", [](const C& c) { return Json(c.output_offset); },
       [](C& c, const Json& v) { c.output_offset = numbers(v); }},
      {"lambda1_a2", Role::kSetting, "--lambda1", "lambda1", "Weight of ||A2||_F (model-free)",
       [](const C& c) { return Json(c.trainer.loss.lambda_a2); },
       [](C& c, const Json& v) { c.trainer.loss.lambda_a2 = non_negative(v); }},
      {"lambda2_eig", Role::kSetting, "--lambda2,--lambda", "lambda2,lambda", "Weight of the eigenvalue term",
       [](const C& c) { return Json(c.trainer.loss.lambda_eig); },
       [](C& c, const Json& v) { c.trainer.loss.lambda_eig = non_negative(v); }},
      {"eig_reduction", Role::kSetting, "--reduction", "", "Batch reduction of the eigenvalue term (sum or mean)",
       [](const C& c) { return Json(loss::to_string(c.trainer.loss.eigen.reduction)); },
       [](C& c, const Json& v) { c.trainer.loss.eigen.reduction = named(v, loss::parse_reduction); }},
      {"stability", Role::kSetting, "--stability", "",
       "Stability criterion: continuous (Re eig(A) < 0, the paper's) or discrete (|eig(I + dt A)| < 1 - margin)",
       [](const C& c) { return Json(loss::to_string(c.trainer.loss.eigen.stability)); },
       [](C& c, const Json& v) { c.trainer.loss.eigen.stability = named(v, loss::parse_stability); }},
      {"stability_dt", Role::kSetting, "--stability-dt", "", "Discrete criterion: the control step dt",
       [](const C& c) { return Json(c.trainer.loss.eigen.dt); },
       [](C& c, const Json& v) { c.trainer.loss.eigen.dt = positive(v); }},
      {"stability_margin", Role::kSetting, "--margin", "", "Discrete criterion: the radius is 1 - margin",
       [](const C& c) { return Json(c.trainer.loss.eigen.margin); },
       [](C& c, const Json& v) { c.trainer.loss.eigen.margin = in_range(v, 0, 1, /*hi_open=*/true); }},
      {"lr", Role::kSetting, "--lr", "", "Adam learning rate", [](const C& c) { return Json(c.trainer.lr); },
       [](C& c, const Json& v) { c.trainer.lr = positive(v); }},
      {"weight_decay", Role::kSetting, "--weight-decay", "", "Adam weight decay",
       [](const C& c) { return Json(c.trainer.weight_decay); },
       [](C& c, const Json& v) { c.trainer.weight_decay = non_negative(v); }},
      {"grad_clip", Role::kSetting, "--grad-clip", "",
       "Clip the gradient's total L2 norm over all weights to this before each step (0: off)",
       [](const C& c) { return Json(c.trainer.grad_clip); },
       [](C& c, const Json& v) { c.trainer.grad_clip = non_negative(v); }, /*written_at_default=*/false},
      {"epochs", Role::kSetting, "--epochs", "", "Training epochs", [](const C& c) { return Json(c.trainer.epochs); },
       [](C& c, const Json& v) { c.trainer.epochs = integer(v, 1); }},
      {"batch_size", Role::kSetting, "--batch-size", "", "Rows per step (0: training rows / 10)",
       [](const C& c) { return Json(c.trainer.batch_size); },
       [](C& c, const Json& v) { c.trainer.batch_size = integer(v, 0); }},
      {"val_fraction", Role::kSetting, "--val-fraction", "", "Fraction of episodes held out for validation",
       [](const C& c) { return Json(c.val_fraction); },
       [](C& c, const Json& v) { c.val_fraction = in_range(v, 0, 0.95, /*hi_open=*/false); }},
      {"encoder", Role::kRunName, "", "", "", [](const C& c) { return Json(c.encoder_path); },
       [](C& c, const Json& v) { c.encoder_path = text(v); }},
      {"seed", Role::kRunName, "--seed", "", "Seed for weights, split and shuffling",
       [](const C& c) { return Json(c.seed); },
       [](C& c, const Json& v) {
         if (!v.is_number_unsigned()) throw BadValue{"an integer from 0 to 18446744073709551615"};
         c.seed = v.get<uint64_t>();
       }},
      {"log_every", Role::kControl, "--log-every", "", "Epochs between progress lines (0: quiet)",
       [](const C& c) { return Json(c.trainer.log_every); },
       [](C& c, const Json& v) { c.trainer.log_every = integer(v, 0); }},
      {"checkpoint_every", Role::kControl, "--checkpoint-every", "", "Epochs between checkpoints (0: at the end)",
       [](const C& c) { return Json(c.trainer.checkpoint_every); },
       [](C& c, const Json& v) { c.trainer.checkpoint_every = integer(v, 0); }},
      {"train_rows", Role::kData, "", "", "", nullptr, nullptr},
      {"validation_rows", Role::kData, "", "", "", nullptr, nullptr},
      {"data", Role::kData, "", "", "", nullptr, nullptr},  // the data file read, when not the native CSV
  };
  return table;
}

const Field* find_field(const std::string& key) {
  for (const auto& f : fields())
    if (key == f.key) return &f;
  return nullptr;
}

Json parse_object(const std::string& text, const std::string& source) {
  refuse_duplicate_keys(text, source);
  Json j;
  try {
    j = Json::parse(text);
  } catch (const Json::parse_error& e) {
    throw InputError(fmt::format("{}: not JSON ({})", source, e.what()));
  }
  if (!j.is_object()) throw InputError(source + ": expected a JSON object of settings");
  return j;
}

// What a typed value means: JSON where it reads as JSON, else a list of
// numbers ("128,128"), else the text itself ("continuous").
Json typed_value(const std::string& value) {
  Json v = Json::parse(value, nullptr, /*allow_exceptions=*/false);
  if (!v.is_discarded()) return v;
  if (value.find(',') != std::string::npos) {
    Json list = Json::array();
    std::stringstream in(value);
    for (std::string part; std::getline(in, part, ',');) {
      const auto x = Json::parse(part, nullptr, /*allow_exceptions=*/false);
      if (x.is_discarded() || !x.is_number()) return value;
      list.push_back(x);
    }
    return list;
  }
  return value;
}

// The combinations one key cannot check alone.
void check_together(const TrainRunConfig& c, const Json& j, const std::string& source) {
  if (j.contains("normalization") && j.at("normalization") == "fixed" && c.input_mean.empty())
    throw InputError(source + ": normalization 'fixed' needs input_mean and input_std");
}

}  // namespace

std::string setting_key(const std::string& name) {
  for (const auto& f : fields()) {
    std::stringstream in(f.aliases);
    for (std::string alias; std::getline(in, alias, ',');)
      if (alias == name) return f.key;
  }
  return name;
}

std::vector<SettingFlag> setting_flags() {
  static const TrainRunConfig defaults;
  std::vector<SettingFlag> out;
  for (const auto& f : fields()) {
    if (!*f.flag) continue;
    SettingFlag s{f.key, f.flag, f.help, "", "", f.is_switch};
    if (!f.is_switch) {
      const auto v = f.get(defaults);
      s.type_name = v.is_array() ? "LIST" : v.is_string() ? "NAME" : v.is_number_float() ? "NUMBER" : "INT";
      if (v.is_string()) {
        s.default_text = v.get<std::string>();
      } else if (v.is_array()) {
        for (const auto& x : v) s.default_text += (s.default_text.empty() ? "" : ",") + x.dump();
      } else {
        s.default_text = v.dump();
      }
    }
    out.push_back(std::move(s));
  }
  return out;
}

std::string config_json(const TrainRunConfig& c, int64_t batch_size, int64_t n_train, int64_t n_val) {
  static const TrainRunConfig defaults;
  Json j = Json::object();
  for (const auto& f : fields()) {
    if (f.role == Role::kControl || f.role == Role::kData) continue;
    auto v = f.get(c);
    if (!f.written_at_default && v == f.get(defaults)) continue;
    j[f.key] = std::move(v);
  }
  j["batch_size"] = batch_size;  // the one the trainer used (resolved from 0)
  j["train_rows"] = n_train;
  j["validation_rows"] = n_val;
  if (!c.data_origin.empty()) j["data"] = Json::parse(c.data_origin);
  return j.dump(2) + "\n";
}

void apply_config_json(TrainRunConfig& c, const std::string& json_text, const std::string& source) {
  const auto j = parse_object(json_text, source);
  for (const auto& [key, value] : j.items()) {
    const auto* f = find_field(key);
    if (!f) throw InputError(fmt::format("{}: unknown key '{}'", source, key));
    if (!f->set) continue;  // the data's, not a setting
    try {
      f->set(c, value);
    } catch (const BadValue& bad) {
      throw InputError(fmt::format("{}: key '{}' {}", source, key, describe(bad, value.dump())));
    }
  }
  check_together(c, j, source);
}

std::string settings_from_values(const std::vector<std::pair<std::string, std::string>>& values,
                                 const std::string& base) {
  Json j = parse_object(base, "settings");
  std::set<std::string> given;
  for (const auto& [name, value] : values) {
    const std::string key = setting_key(name);
    if (!given.insert(key).second) throw UsageError(fmt::format("setting '{}' given twice", key));
    j[key] = typed_value(value);
  }
  return j.dump();
}

std::string settings_from_assignments(const std::vector<std::string>& assignments, const std::string& base) {
  std::vector<std::pair<std::string, std::string>> values;
  for (const auto& a : assignments) {
    const auto eq = a.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == a.size())
      throw UsageError("--set expects KEY=VALUE, got '" + a + "'");
    values.emplace_back(a.substr(0, eq), a.substr(eq + 1));
  }
  return settings_from_values(values, base);
}

void apply_flag(TrainRunConfig& c, const SettingFlag& flag, const std::string& text) {
  const auto* f = find_field(flag.key);
  const std::string name = flag.flag.substr(0, flag.flag.find(','));
  if (!f || !f->set) throw UsageError(name + ": not a setting");
  try {
    f->set(c, f->is_switch ? Json(f->switch_value) : typed_value(text));
  } catch (const BadValue& bad) {
    throw UsageError(fmt::format("{}: {}", name, describe(bad, text)));
  }
}

std::vector<std::string> run_naming_keys() {
  std::vector<std::string> out;
  for (const auto& f : fields())
    if (f.role == Role::kRunName || f.role == Role::kData) out.emplace_back(f.key);
  return out;
}

}  // namespace stablebc::training
