// Training settings for a whole reproduction (--set) and the sweep built on
// them: the overlay reaches every run and defines the folder, the sweep's
// points are the runner's own records.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "stablebc/common/error.h"
#include "stablebc/runner/reproduce.h"
#include "stablebc/studies/sweep.h"
#include "stablebc/tasks/intersection_task.h"
#include "tests/support/small_grid.h"
#include "tests/support/test_support.h"

namespace stablebc::experiments {
namespace {

using stablebc::testing::TempDir;
namespace fs = std::filesystem;

using stablebc::testing::read_json;

ReproduceOptions tiny(const std::string& out) {
  auto o = stablebc::testing::small_grid(out);
  o.algorithms = {"stable_bc"};
  return o;
}

TEST(TrainingSettings, AssignmentsBecomeTypedJsonWithThePapersNames) {
  const auto j = nlohmann::json::parse(
      training::settings_from_assignments({"lambda1=0.5", "lambda2=100", "hidden=128,128", "stability=discrete", "lr=1e-3"}));
  EXPECT_EQ(j.at("lambda1_a2"), 0.5);
  EXPECT_EQ(j.at("lambda2_eig"), 100);
  EXPECT_EQ(j.at("hidden"), nlohmann::json::array({128, 128}));
  EXPECT_EQ(j.at("stability"), "discrete");
  EXPECT_DOUBLE_EQ(j.at("lr").get<double>(), 1e-3);
  // Over a base: the assignment wins, the rest stays.
  const auto over = nlohmann::json::parse(training::settings_from_assignments({"lambda=1e-6"}, R"({"lambda2_eig": 3, "lr": 1})"));
  EXPECT_EQ(over.at("lambda2_eig"), 1e-6);
  EXPECT_EQ(over.at("lr"), 1);
  EXPECT_THROW_WITH(training::settings_from_assignments({"lambda2"}), UsageError, "KEY=VALUE", "lambda2");
  EXPECT_THROW_WITH(training::settings_from_assignments({"=3"}), UsageError, "KEY=VALUE");
}

TEST(TrainingSettings, ReachEveryRunAndDefineTheFolder) {
  TempDir dir;
  const std::string out = dir.file("exp");
  tasks::IntersectionTask task;
  std::ostringstream log;
  auto o = tiny(out);
  o.training = training::settings_from_assignments({"lambda1=0.5", "stability=discrete"});
  const auto records = reproduce(task, o, log);
  ASSERT_EQ(records.size(), 2u);
  for (const auto& r : records) {
    const auto c = nlohmann::json::parse(r.config_json);
    EXPECT_EQ(c.at("lambda1_a2"), 0.5);
    EXPECT_EQ(c.at("stability"), "discrete");
    EXPECT_EQ(c.at("lambda2_eig"), 10.0);  // the task's, untouched
    // The record's command carries the settings, in a form --set reads back.
    EXPECT_NE(r.command.find(" --set lambda1_a2=0.5 --set stability=discrete "), std::string::npos) << r.command;
    EXPECT_NE(r.command.find(" --only stable_bc/demos2_rep"), std::string::npos) << r.command;
  }
  EXPECT_EQ(read_json(out + "/experiment.json").at("training").at("lambda1_a2"), 0.5);
  // Other settings in the same folder would mix two experiments.
  auto other = tiny(out);
  other.training = training::settings_from_assignments({"lambda1=1"});
  EXPECT_THROW_WITH(reproduce(task, other, log), InputError, "training", "0.5", "another --out");
  // Keys that name the run, and bad values, stop the reproduction before its first run.
  auto named = tiny(dir.file("named"));
  named.training = R"({"seed": 4})";
  EXPECT_THROW_WITH(reproduce(task, named, log), UsageError, "'seed' names the run");
  auto bad = tiny(dir.file("bad"));
  bad.training = training::settings_from_assignments({"stability_margin=1.5"});
  EXPECT_THROW_WITH(reproduce(task, bad, log), InputError, "stability_margin", "[0, 1)");
  EXPECT_FALSE(fs::exists(dir.file("bad/runs")));
  // The settings file of a results folder carries them back.
  ReproduceOptions again;
  EXPECT_EQ(apply_reproduce_settings(again, read_json(out + "/experiment.json").dump(), "experiment.json"),
            "intersection");
  EXPECT_EQ(nlohmann::json::parse(again.training), nlohmann::json::parse(o.training));
}

TEST(Sweep, EachPointIsTheRunnersOwnReproduction) {
  TempDir dir;
  tasks::IntersectionTask task;
  std::ostringstream log;
  SweepOptions s;
  s.base = tiny(dir.file("sweep"));
  s.parameter = parse_sweep_parameter("lambda2=0,10");
  EXPECT_EQ(s.parameter.key, "lambda2_eig");
  const auto rows = sweep(task, s, log);
  // 2 values + the BC baseline, 3 tests each, one demo count.
  ASSERT_EQ(rows.size(), 9u);
  EXPECT_TRUE(fs::exists(dir.file("sweep/sweep.csv")));
  EXPECT_TRUE(fs::exists(dir.file("sweep/sweep.md")));
  EXPECT_TRUE(fs::exists(dir.file("sweep/figures/sweep_lambda2_eig.png")));
  // The points train on the baseline's data, linked, not collected again.
  EXPECT_TRUE(fs::equivalent(dir.file("sweep/baseline/data/demos2_rep0.csv"),
                             dir.file("sweep/lambda2_eig=0/data/demos2_rep0.csv")));
  EXPECT_NE(log.str().find("reusing data/demos2_rep1.csv"), std::string::npos) << log.str();
  // The point at the task's own value is a plain reproduction with the same seeds.
  std::ostringstream plain_log;
  const auto plain = reproduce(task, tiny(dir.file("plain")), plain_log);
  for (const auto& r : plain) {
    const auto path = fmt::format("{}/runs/stable_bc/demos2_rep{}.json", dir.file("sweep/lambda2_eig=10"), r.key.rep);
    const auto swept = load_record(path, "intersection", r.key);
    EXPECT_EQ(swept.tests.at(1).scores, r.tests.at(1).scores) << path;
    EXPECT_EQ(swept.final_loss, r.final_loss);
  }
  // lambda2 = 0 trains another policy (the eigenvalue term is off).
  const auto zero = load_record(dir.file("sweep/lambda2_eig=0/runs/stable_bc/demos2_rep0.json"), "intersection",
                                {"stable_bc", 2, 0});
  EXPECT_EQ(nlohmann::json::parse(zero.config_json).at("lambda2_eig"), 0.0);
  // A second call repeats nothing; another key in the same folder is refused.
  std::ostringstream again;
  EXPECT_EQ(sweep(task, s, again).size(), 9u);
  EXPECT_NE(again.str().find("2 already finished, 0 to do"), std::string::npos) << again.str();
  EXPECT_EQ(again.str().find(" done, "), std::string::npos) << again.str();  // no run's progress line
  auto other = s;
  other.parameter = parse_sweep_parameter("lambda1=0,1");
  EXPECT_THROW_WITH(sweep(task, other, log), InputError, "sweep of key", "lambda2_eig");
  EXPECT_THROW_WITH(parse_sweep_parameter("lambda2=1,1"), UsageError, "given twice");
  // Numerically equal values are one point.
  EXPECT_THROW_WITH(parse_sweep_parameter("lambda2=-0,0"), UsageError, "the value 0 is the same setting as -0");
  EXPECT_THROW_WITH(parse_sweep_parameter("lambda2=1,2,1.0"), UsageError, "1.0 is the same setting as 1");
  EXPECT_THROW_WITH(parse_sweep_parameter("lambda2=1e0,3,1"), UsageError, "1 is the same setting as 1e0");
  EXPECT_THROW_WITH(parse_sweep_parameter("lambda2"), UsageError, "KEY=V1,V2");
}

}  // namespace
}  // namespace stablebc::experiments
