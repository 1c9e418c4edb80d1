#pragma once
/// \file
/// The training settings as one schema. Every setting of a run (its key in
/// config.json, the TrainRunConfig member it fills, the check of its value,
/// its command-line flag and help text) is declared once, in the table in
/// train_settings.cpp; that table writes and reads config.json, gives the
/// `train` command its flags and reads `reproduce --set KEY=VALUE`. Adding a
/// setting is one line there and its use. The defaults are the struct's
/// (train_run.h, trainer.h) or a task's (tasks/task.h: train_config).
#include <cstdint>
#include <string>
#include <vector>

namespace stablebc::training {

struct TrainRunConfig;

/// A setting as the command line offers it (in the order of the help text).
struct SettingFlag {
  std::string key;           ///< its key in config.json
  std::string flag;          ///< e.g. "--lambda2,--lambda": the first name, then aliases
  std::string help;          ///< one line (or a few) for --help
  std::string default_text;  ///< the library's default, as it would be typed
  std::string type_name;     ///< what its value is, for --help: INT, NUMBER, NAME or LIST
  bool is_switch = false;    ///< a flag without a value (--model-based)
};

/// Every setting that has a flag.
std::vector<SettingFlag> setting_flags();

/// Applies a flag's value as typed on the command line (read as
/// settings_from_values reads it; a switch ignores `text`). UsageError naming
/// the flag and the text for a bad value ("--epochs: must be a positive
/// integer, got -1").
void apply_flag(TrainRunConfig& config, const SettingFlag& flag, const std::string& text);

/// The resolved configuration as JSON text (what a run writes as
/// config.json): every recorded setting, the batch size the trainer used and
/// the run's row counts. Settings added after the paper's grid (grad_clip)
/// are written only when they are not at their default, so older records
/// stay as they were and a missing key means the default.
std::string config_json(const TrainRunConfig& config, int64_t batch_size, int64_t n_train, int64_t n_val);

/// Applies settings in config_json's format (a run's config.json, or any
/// subset of its keys) over `config`: each key present replaces its setting.
/// train_rows and validation_rows describe the run's data and are not
/// settings. InputError naming `source` and the key for an unknown key, a
/// value of the wrong type or an impossible combination. Fed back with the
/// same data, a run's config.json reproduces the run bit for bit.
void apply_config_json(TrainRunConfig& config, const std::string& json_text, const std::string& source);

/// Values typed on a command line as (key, text) pairs, e.g. ("hidden",
/// "128,128"), as a settings object (JSON text) over `base`: a text is read
/// as JSON (a number, a list, a string in quotes), else as a comma-separated
/// list of numbers, else as a bare string. A key may be a setting's alias
/// (lambda1, lambda2, lambda). UsageError for a key given twice.
std::string settings_from_values(const std::vector<std::pair<std::string, std::string>>& values,
                                 const std::string& base = "{}");

/// The config.json key a typed name stands for: the key itself, or the key
/// of which it is an alias (lambda1 -> lambda1_a2, lambda2 and lambda -> lambda2_eig).
std::string setting_key(const std::string& name);

/// `KEY=VALUE` assignments (`reproduce --set`, `sweep --set`) the same way.
/// UsageError naming a malformed assignment or a key given twice.
std::string settings_from_assignments(const std::vector<std::string>& assignments, const std::string& base = "{}");

/// The keys that say which run a config is (task, algorithm, loss, seed,
/// ...) rather than how it trains: a reproduction's settings cannot set them.
std::vector<std::string> run_naming_keys();

}  // namespace stablebc::training
