// A grid's settings (experiment.json): one typed struct, read and written
// by one pair of functions, compared in the settings that define its runs.
#include <gtest/gtest.h>

#include <string>

#include "stablebc/common/error.h"
#include "stablebc/runner/grid_settings.h"
#include "tests/support/test_support.h"

namespace stablebc::experiments {
namespace {

TEST(ReproduceSettings, RoundTripAndRefuseUnknownKeys) {
  GridSettings o;
  o.demos = {5, 20};
  o.reps = 3;
  o.algorithms = {"bc", "ccil"};
  o.seed = 9;
  o.epochs = 40;
  o.rollouts = 7;
  const auto text = reproduce_settings_json("intersection", o);
  GridSettings back;
  EXPECT_EQ(apply_reproduce_settings(back, text, "e.json"), "intersection");
  EXPECT_EQ(back.demos, o.demos);
  EXPECT_EQ(back.reps, 3);
  EXPECT_EQ(back.algorithms, o.algorithms);
  EXPECT_EQ(back.seed, 9u);
  EXPECT_EQ(back.epochs, 40);
  EXPECT_EQ(back.rollouts, 7);
  EXPECT_EQ(reproduce_settings_json("intersection", back), text);
  EXPECT_THROW_WITH(apply_reproduce_settings(back, R"({"jobz": 2})", "e.json"), InputError, "e.json",
                    "unknown key 'jobz'");
  EXPECT_THROW_WITH(apply_reproduce_settings(back, R"({"demos": [5, 0]})", "e.json"), InputError,
                    "'demos'", "positive");
  EXPECT_THROW_WITH(apply_reproduce_settings(back, R"({"reps": 0})", "e.json"), InputError, "'reps'");
  EXPECT_THROW_WITH(apply_reproduce_settings(back, R"({"reps": 2, "seed": 1, "reps": 3})", "e.json"), InputError,
                    "e.json: key 'reps' is given twice");
}

TEST(GridSettings, RunDefiningDifferencesNameTheSettingAndBothValues) {
  GridSettings a, b;
  b.demos = {5};  // the amounts, repetitions and algorithms may change: each run is its own record
  b.reps = 3;
  b.algorithms = {"bc"};
  EXPECT_TRUE(run_defining_differences(a, b).empty());
  b.seed = 4;
  b.training = R"({"lr":0.01})";
  const auto d = run_defining_differences(a, b);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0].key, "seed");
  EXPECT_EQ(d[0].flag, "--seed");
  EXPECT_EQ(d[0].was, "0");
  EXPECT_EQ(d[0].now, "4");
  EXPECT_EQ(d[1].key, "training");
  EXPECT_EQ(d[1].now, R"({"lr":0.01})");
}

TEST(GridSettings, TrainingSettingsAreCanonicalAndCannotNameTheRun) {
  EXPECT_EQ(canonical_training(R"({ "lr": 0.01,  "epochs": 3 })", "t"), R"({"epochs":3,"lr":0.01})");
  EXPECT_THROW_WITH(canonical_training(R"({"seed": 3})", "t"), UsageError, "'seed'", "names the run");
  EXPECT_THROW_WITH(canonical_training("[1]", "t"), InputError, "t");
}

}  // namespace
}  // namespace stablebc::experiments
