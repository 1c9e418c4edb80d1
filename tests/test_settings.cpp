// Settings files: a run's config.json fed back reproduces the run bit for bit;
// unknown keys and bad values are refused by name; a reproduction's settings
// round-trip through experiment.json's format.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <string>

#include "stablebc/common/atomic_file.h"
#include "stablebc/common/error.h"
#include "stablebc/experiments/reproduce.h"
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
  // A subset applies over what is there and leaves the rest.
  training::TrainRunConfig d;
  d.trainer.epochs = 123;
  training::apply_config_json(d, R"({"lr": 0.003, "hidden": [8, 4]})", "my.json");
  EXPECT_EQ(d.trainer.lr, 0.003);
  EXPECT_EQ(d.hidden, (std::vector<int64_t>{8, 4}));
  EXPECT_EQ(d.trainer.epochs, 123);
}

TEST(ReproduceSettings, RoundTripAndRefuseUnknownKeys) {
  experiments::ReproduceOptions o;
  o.demos = {5, 20};
  o.reps = 3;
  o.algorithms = {"bc", "ccil"};
  o.seed = 9;
  o.epochs = 40;
  o.rollouts = 7;
  const auto text = experiments::reproduce_settings_json("intersection", o);
  experiments::ReproduceOptions back;
  EXPECT_EQ(experiments::apply_reproduce_settings(back, text, "e.json"), "intersection");
  EXPECT_EQ(back.demos, o.demos);
  EXPECT_EQ(back.reps, 3);
  EXPECT_EQ(back.algorithms, o.algorithms);
  EXPECT_EQ(back.seed, 9u);
  EXPECT_EQ(back.epochs, 40);
  EXPECT_EQ(back.rollouts, 7);
  EXPECT_EQ(experiments::reproduce_settings_json("intersection", back), text);
  EXPECT_THROW_WITH(experiments::apply_reproduce_settings(back, R"({"jobz": 2})", "e.json"), InputError, "e.json",
                    "unknown key 'jobz'");
  EXPECT_THROW_WITH(experiments::apply_reproduce_settings(back, R"({"demos": [5, 0]})", "e.json"), InputError,
                    "'demos'", "positive");
  EXPECT_THROW_WITH(experiments::apply_reproduce_settings(back, R"({"reps": 0})", "e.json"), InputError, "'reps'");
}

}  // namespace
}  // namespace stablebc
