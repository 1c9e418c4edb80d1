#include "stablebc/runner/grid_settings.h"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "stablebc/common/error.h"
#include "stablebc/common/json_keys.h"
#include "stablebc/training/train_settings.h"

namespace stablebc::experiments {

std::string reproduce_settings_json(const std::string& task, const GridSettings& o) {
  const nlohmann::json j = {{"task", task},
                            {"demos", o.demos},
                            {"reps", o.reps},
                            {"algorithms", o.algorithms},
                            {"seed", o.seed},
                            {"epochs", o.epochs},
                            {"rollouts", o.rollouts},
                            {"training", nlohmann::json::parse(o.training)},
                            {"subject_draw", tasks::to_string(o.subject_draw)}};
  return j.dump(2) + "\n";
}

namespace {

// `text` as a JSON object; InputError naming `source` otherwise (`not_object`
// says what was expected).
nlohmann::json json_object(const std::string& text, const std::string& source, const char* not_object) {
  refuse_duplicate_keys(text, source);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(fmt::format("{}: not JSON ({})", source, e.what()));
  }
  if (!j.is_object()) throw InputError(source + ": " + not_object);
  return j;
}

// The overlay as an object of settings; UsageError for keys that name the run.
nlohmann::json training_object(const std::string& text, const std::string& source) {
  const auto j = json_object(text, source, "training settings must be a JSON object");
  for (const auto& key : training::run_naming_keys())
    if (j.contains(key))
      throw UsageError(fmt::format("{}: '{}' names the run; it cannot be set for a whole reproduction", source, key));
  return j;
}

}  // namespace

std::string canonical_training(const std::string& training, const std::string& source) {
  return training_object(training, source).dump();
}

std::string apply_reproduce_settings(GridSettings& o, const std::string& text, const std::string& source) {
  const auto j = json_object(text, source, "expected a JSON object of settings");
  std::string task;
  for (const auto& [key, value] : j.items()) {
    auto fail = [&](const char* expected) {
      return InputError(fmt::format("{}: key '{}' must be {}, got {}", source, key, expected, value.dump()));
    };
    auto positive_ints = [&] {
      if (!value.is_array() || value.empty()) throw fail("a list of positive integers");
      std::vector<int64_t> v;
      for (const auto& x : value) {
        if (!x.is_number_integer() || x.get<int64_t>() <= 0) throw fail("a list of positive integers");
        v.push_back(x.get<int64_t>());
      }
      return v;
    };
    auto count = [&](bool allow_zero) {
      if (!value.is_number_integer() || value.get<int64_t>() < (allow_zero ? 0 : 1))
        throw fail(allow_zero ? "an integer >= 0" : "a positive integer");
      return value.get<int64_t>();
    };
    if (key == "task") {
      if (!value.is_string()) throw fail("a task name");
      task = value.get<std::string>();
    } else if (key == "demos") {
      o.demos = positive_ints();
    } else if (key == "reps") {
      o.reps = count(false);
    } else if (key == "algorithms") {
      if (!value.is_array()) throw fail("a list of algorithm names");
      o.algorithms.clear();
      for (const auto& a : value) {
        if (!a.is_string()) throw fail("a list of algorithm names");
        o.algorithms.push_back(a.get<std::string>());
      }
    } else if (key == "seed") {
      if (!value.is_number_unsigned()) throw fail("a non-negative integer");
      o.seed = value.get<uint64_t>();
    } else if (key == "epochs") {
      o.epochs = count(true);
    } else if (key == "rollouts") {
      o.rollouts = count(true);
    } else if (key == "training") {
      o.training = training_object(value.dump(), source + ": key 'training'").dump();
    } else if (key == "subject_draw") {
      if (!value.is_string()) throw fail("with_replacement or without_replacement");
      try {
        o.subject_draw = tasks::parse_draw(value.get<std::string>());
      } catch (const UsageError&) {
        throw fail("with_replacement or without_replacement");
      }
    } else {
      throw InputError(fmt::format("{}: unknown key '{}'", source, key));
    }
  }
  return task;
}

std::vector<GridDifference> run_defining_differences(const GridSettings& was, const GridSettings& now) {
  const auto a = nlohmann::json::parse(reproduce_settings_json("", was));
  const auto b = nlohmann::json::parse(reproduce_settings_json("", now));
  std::vector<GridDifference> out;
  const std::pair<const char*, const char*> keys[] = {{"seed", "--seed"},
                                                      {"epochs", "--epochs"},
                                                      {"rollouts", "--rollouts"},
                                                      {"training", "the training settings (--set)"},
                                                      {"subject_draw", "--subject-draw"}};
  for (const auto& [key, flag] : keys)
    if (a.at(key) != b.at(key)) out.push_back({key, flag, a.at(key).dump(), b.at(key).dump()});
  return out;
}

}  // namespace stablebc::experiments
