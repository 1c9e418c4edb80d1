// The training settings' schema: a run's config.json fed back reproduces the
// run bit for bit; unknown keys and bad values are refused by name; the flags
// and the file reader are one table; committed records come out as written.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "stablebc/common/atomic_file.h"
#include "stablebc/common/error.h"
#include "stablebc/tasks/intersection_task.h"
#include "stablebc/tasks/quadrotor_task.h"
#include "stablebc/training/train_run.h"
#include "tests/support/test_support.h"

namespace stablebc {
namespace {

using stablebc::testing::TempDir;

// Trains `config` on `data` in `dir`/a, then trains again in `dir`/b from
// nothing but a/config.json over the library's defaults; both must agree bitwise.
void expect_config_reproduces_run(training::TrainRunConfig config, const datasets::Dataset& data,
                                  const TempDir& dir) {
  config.trainer.log_every = 0;
  config.out_dir = dir.file("a");
  const auto first = training::run_training(config, data, nullptr);

  training::TrainRunConfig again;  // nothing of the task: everything comes from the file
  training::apply_config_json(again, read_text_file(dir.file("a/config.json")), "a/config.json");
  again.trainer.log_every = 0;
  again.out_dir = dir.file("b");
  const auto second = training::run_training(again, data, nullptr);

  EXPECT_EQ(first.config_json, second.config_json);
  ASSERT_EQ(first.history.size(), second.history.size());
  for (size_t e = 0; e < first.history.size(); ++e) {
    EXPECT_EQ(first.history[e].total, second.history[e].total) << "epoch " << e + 1;
    EXPECT_EQ(first.history[e].eig, second.history[e].eig) << "epoch " << e + 1;
  }
  const auto pa = first.policy->parameters(), pb = second.policy->parameters();
  ASSERT_EQ(pa.size(), pb.size());
  for (size_t k = 0; k < pa.size(); ++k) EXPECT_TRUE(torch::equal(pa[k], pb[k])) << "parameter " << k;
  EXPECT_EQ(read_text_file(dir.file("a/config.json")), read_text_file(dir.file("b/config.json")));
}

TEST(ConfigJson, FedBackReproducesAnIntersectionRunBitForBit) {
  TempDir dir;
  const tasks::IntersectionTask task;
  auto config = task.train_config("ccil_stable_bc");
  config.trainer.epochs = 6;
  config.seed = 42;
  const auto data = task.training_data("ccil_stable_bc", task.collect(3, 5, nullptr), config.seed);
  expect_config_reproduces_run(config, data, dir);
}

TEST(ConfigJson, FedBackReproducesAModelBasedQuadrotorRunBitForBit) {
  // Fixed normalisation, an output map, a validation split, weight decay and the model-based form.
  TempDir dir;
  const tasks::QuadrotorTask task;
  auto config = task.train_config("stable_bc");
  config.trainer.epochs = 4;
  config.seed = 7;
  torch::manual_seed(3);
  const int64_t n = 40;
  std::vector<int64_t> episode(n), t(n);
  for (int64_t r = 0; r < n; ++r) episode[r] = r / 10, t[r] = r % 10;
  const auto x = torch::rand({n, 6}, torch::kFloat64) * 5;
  const auto u = torch::stack({9.81 + 0.5 * torch::randn({n}, torch::kFloat64),
                               0.1 * torch::randn({n}, torch::kFloat64), 0.1 * torch::randn({n}, torch::kFloat64)},
                              1);
  const auto data = datasets::make_dataset(x, torch::empty({n, 0}, torch::kFloat64), u, episode, t);
  expect_config_reproduces_run(config, data, dir);
}

TEST(ConfigJson, RefusesUnknownKeysAndBadValuesByName) {
  training::TrainRunConfig c;
  EXPECT_THROW_WITH(training::apply_config_json(c, R"({"lr": 0.001, "lambda3": 1})", "my.json"), InputError,
                    "my.json", "unknown key 'lambda3'");
  EXPECT_THROW_WITH(training::apply_config_json(c, R"({"epochs": "ten"})", "my.json"), InputError, "my.json",
                    "'epochs'");
  EXPECT_THROW_WITH(training::apply_config_json(c, R"({"epochs": 2.5})", "my.json"), InputError, "'epochs'",
                    "integer");
  EXPECT_THROW_WITH(training::apply_config_json(c, R"({"activation": "gelu"})", "my.json"), InputError,
                    "'activation'", "gelu");
  EXPECT_THROW_WITH(training::apply_config_json(c, R"({"normalization": "fixed"})", "my.json"), InputError,
                    "fixed", "input_mean");
  EXPECT_THROW_WITH(training::apply_config_json(c, R"({"lambda2_eig": -1})", "my.json"), InputError,
                    "'lambda2_eig'", ">= 0");
  EXPECT_THROW_WITH(training::apply_config_json(c, R"({"loss": "dart"})", "my.json"), InputError, "'loss'",
                    "bc or stable_bc");
  EXPECT_THROW_WITH(training::apply_config_json(c, "[1, 2]", "my.json"), InputError, "my.json", "object");
  EXPECT_THROW_WITH(training::apply_config_json(c, "{\"lr\": ", "my.json"), InputError, "my.json", "not JSON");
  // A network that cannot fit the machine is refused before anything is allocated.
  EXPECT_THROW_WITH(training::apply_config_json(c, R"({"hidden": [10000000, 10000000, 10000000]})", "my.json"),
                    InputError, "my.json: key 'hidden' is 3 hidden layers", "more than half of this machine's");
  std::string layers;
  for (int i = 0; i < 1001; ++i) layers += i ? ",1" : "1";
  EXPECT_THROW_WITH(training::apply_config_json(c, "{\"hidden\": [" + layers + "]}", "my.json"), InputError,
                    "is 1001 hidden layers; at most 1000 are allowed");
  // A key given twice is refused, not read as its last value (a nested one too).
  EXPECT_THROW_WITH(training::apply_config_json(c, R"({"epochs": 10, "lr": 0.1, "epochs": 20})", "my.json"),
                    InputError, "my.json: key 'epochs' is given twice");
  EXPECT_THROW_WITH(training::apply_config_json(c, R"({"hidden": [8], "x": {"a": 1, "a": 2}})", "my.json"),
                    InputError, "key 'a' is given twice");
  // A subset applies over what is there and leaves the rest.
  training::TrainRunConfig d;
  d.trainer.epochs = 123;
  training::apply_config_json(d, R"({"lr": 0.003, "hidden": [8, 4]})", "my.json");
  EXPECT_EQ(d.trainer.lr, 0.003);
  EXPECT_EQ(d.hidden, (std::vector<int64_t>{8, 4}));
  EXPECT_EQ(d.trainer.epochs, 123);
}

TEST(SettingsSchema, EveryFlagIsASettingTheFileReaderTakes) {
  // The flags and config.json are one table: a flag's key with its printed
  // default is a valid settings file that leaves the defaults as they were.
  const training::TrainRunConfig defaults;
  for (const auto& flag : training::setting_flags()) {
    training::TrainRunConfig c;
    const std::string value = flag.is_switch ? "stable_bc" : flag.default_text;
    ASSERT_NO_THROW(training::apply_config_json(c, training::settings_from_values({{flag.key, value}}), flag.flag))
        << flag.flag << " " << value;
    EXPECT_EQ(training::config_json(c, 0, 0, 0), training::config_json(defaults, 0, 0, 0)) << flag.flag;
  }
}

TEST(SettingsSchema, TypedValuesAliasesAndRepeats) {
  const auto j = training::settings_from_assignments({"lambda1=0.5", "hidden=128,128", "stability=discrete"});
  EXPECT_EQ(j, R"({"hidden":[128,128],"lambda1_a2":0.5,"stability":"discrete"})");
  EXPECT_THROW_WITH(training::settings_from_assignments({"lr=1", "lr=2"}), UsageError, "'lr'", "twice");
  EXPECT_THROW_WITH(training::settings_from_assignments({"lambda2=1", "lambda=2"}), UsageError, "'lambda2_eig'");
  training::TrainRunConfig c;
  training::apply_config_json(c, training::settings_from_values({{"hidden", "32"}}), "--hidden");
  EXPECT_EQ(c.hidden, (std::vector<int64_t>{32}));
  EXPECT_THROW_WITH(training::apply_config_json(c, training::settings_from_values({{"seed", "-1"}}), "--seed"),
                    InputError, "--seed", "'seed'", "-1");
  EXPECT_THROW_WITH(training::apply_config_json(c, R"({"dynamics": "unicycle"})", "my.json"), InputError,
                    "'dynamics'", "single_integrator");
  EXPECT_THROW_WITH(training::apply_config_json(c, R"({"grad_clip": -1})", "my.json"), InputError, "'grad_clip'",
                    ">= 0");
}

TEST(SettingsSchema, FlagsAreCheckedByTheSameTableAndNameThemselves) {
  const auto flags = training::setting_flags();
  auto flag = [&](const std::string& key) {
    for (const auto& f : flags)
      if (f.key == key) return f;
    ADD_FAILURE() << "no flag for " << key;
    return training::SettingFlag{};
  };
  training::TrainRunConfig c;
  EXPECT_THROW_WITH(training::apply_flag(c, flag("epochs"), "-1"), UsageError, "--epochs:", "positive integer",
                    "-1");
  EXPECT_THROW_WITH(training::apply_flag(c, flag("epochs"), "99999999999999999999"), UsageError,
                    "99999999999999999999");
  EXPECT_THROW_WITH(training::apply_flag(c, flag("activation"), "gelu"), UsageError, "--activation:", "gelu",
                    "relu or tanh");
  EXPECT_THROW_WITH(training::apply_flag(c, flag("lambda2_eig"), "nan"), UsageError, "--lambda2:", "nan");
  training::apply_flag(c, flag("loss_form"), "");  // --model-based
  EXPECT_TRUE(c.model_based);
  training::apply_flag(c, flag("hidden"), "32,16");
  EXPECT_EQ(c.hidden, (std::vector<int64_t>{32, 16}));
  training::apply_flag(c, flag("grad_clip"), "0.5");
  EXPECT_EQ(c.trainer.grad_clip, 0.5);
  EXPECT_EQ(flag("grad_clip").flag, "--grad-clip");
  EXPECT_EQ(flag("hidden").type_name, "LIST");
}

TEST(SettingsSchema, GradClipIsWrittenWhenSetAndReadBack) {
  training::TrainRunConfig c;
  const auto off = nlohmann::json::parse(training::config_json(c, 4, 10, 0));
  EXPECT_FALSE(off.contains("grad_clip"));  // as every record made before it existed
  training::apply_config_json(c, R"({"grad_clip": 0.5})", "my.json");
  EXPECT_EQ(c.trainer.grad_clip, 0.5);
  const auto on = training::config_json(c, 4, 10, 0);
  EXPECT_EQ(nlohmann::json::parse(on).at("grad_clip"), 0.5);
  training::TrainRunConfig back;
  training::apply_config_json(back, on, "config.json");
  EXPECT_EQ(back.trainer.grad_clip, 0.5);
}

TEST(ConfigJson, EveryCommittedRecordsConfigComesOutAsItWasWritten) {
  // The schema writes config.json as the code before it did: each record of
  // the paper's grid (results/paper), read in and written out again, is the
  // same document.
  size_t seen = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(STABLEBC_SOURCE_DIR "/results/paper")) {
    if (entry.path().extension() != ".json" || entry.path().parent_path().parent_path().filename() != "runs")
      continue;
    const auto record = nlohmann::json::parse(read_text_file(entry.path().string()));
    const auto& config = record.at("config");
    training::TrainRunConfig c;
    training::apply_config_json(c, config.dump(), entry.path().string());
    training::resolve_loss_form(c);
    const auto again = nlohmann::json::parse(training::config_json(
        c, config.at("batch_size").get<int64_t>(), config.at("train_rows").get<int64_t>(),
        config.at("validation_rows").get<int64_t>()));
    EXPECT_EQ(again, config) << entry.path();
    ++seen;
  }
  EXPECT_EQ(seen, 660u);
}

}  // namespace
}  // namespace stablebc
