// The whole paper in one command: the quick profile is a subset of the paper's
// runs (so a run is shared by both), the plan is printed before anything runs,
// and an interrupted profile resumes to the records of an uninterrupted one.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "stablebc/runner/profile.h"
#include "stablebc/runner/run_record.h"
#include "stablebc/studies/reproduce_all.h"
#include "stablebc/tasks/visual_task.h"
#include "tests/support/test_support.h"

namespace stablebc::experiments {
namespace {

using stablebc::testing::TempDir;
namespace fs = std::filesystem;

TEST(Profile, QuickIsASubsetOfThePapersRuns) {
  const auto& quick = find_profile("quick");
  const auto& paper = find_profile("paper");
  ASSERT_EQ(quick.grids.size(), paper.grids.size());
  for (size_t i = 0; i < quick.grids.size(); ++i) {
    const auto &q = quick.grids[i], &p = paper.grids[i];
    EXPECT_EQ(q.task, p.task);
    EXPECT_LE(q.reps, p.reps);
    for (const auto& a : q.algorithms)
      EXPECT_NE(std::find(p.algorithms.begin(), p.algorithms.end(), a), p.algorithms.end()) << q.task << " " << a;
    for (auto d : q.demos) EXPECT_NE(std::find(p.demos.begin(), p.demos.end(), d), p.demos.end()) << q.task;
    // DART's rounds end at the grid's counts: the paper's smallest counts, in
    // order, give the same first rounds and so the same first episodes.
    if (q.task == "quadrotor") {
      EXPECT_TRUE(std::equal(q.demos.begin(), q.demos.end(), p.demos.begin()));
    }
  }
  EXPECT_THROW(find_profile("full"), std::exception);
}

TEST(Profile, NestedDataIsThePrefixOfALargerCollection) {
  // A run at D takes the first D episodes of its repetition's largest
  // collection: the quick and the paper grids (largest 500 and 1000 points)
  // must hand it the same ones.
  const tasks::VisualTask task;
  const auto small = task.collect(40, 7, nullptr), large = task.collect(90, 7, nullptr);
  const auto prefix = datasets::first_episodes(large, small.num_episodes());
  EXPECT_TRUE(torch::equal(small.x, prefix.x));
  EXPECT_TRUE(torch::equal(small.y, prefix.y));
  EXPECT_TRUE(torch::equal(small.u, prefix.u));
}

std::string record_text_without_timing(const std::string& path, const RunKey& key) {
  auto r = load_record(path, "intersection", key);
  r.collect_seconds = r.train_seconds = r.eval_seconds = 0;
  return fmt::format("{} {} {} {} {} {}", r.config_json, r.data_seed, r.train_seed, r.final_loss,
                     r.tests.at(1).scores.front(), r.command);
}

TEST(Profile, PlansFirstAndAnInterruptedProfileResumesToTheSameRecords) {
  TempDir dir;
  const Profile tiny{"tiny", "a test", {{"intersection", {2, 3}, {"bc", "stable_bc"}, 2}}};
  AllOptions o;
  o.epochs = 3;
  o.rollouts = 2;
  o.jobs = 2;
  o.out_dir = dir.file("whole");
  std::ostringstream plan;
  o.plan_only = true;
  reproduce_all(tiny, o, plan);
  EXPECT_NE(plan.str().find("8 runs,    0 finished"), std::string::npos) << plan.str();
  EXPECT_FALSE(fs::exists(dir.file("whole/intersection")));
  o.plan_only = false;
  std::ostringstream log;
  reproduce_all(tiny, o, log);
  EXPECT_NE(log.str().find("[all] 8/8 runs of profile tiny"), std::string::npos) << log.str();
  // The claims report over the whole folder comes last.
  EXPECT_TRUE(fs::exists(dir.file("whole/report.html")));
  // Every claim of the paper and of the arm, those of the tasks not in the profile not run.
  EXPECT_NE(log.str().find("[report] 20 claims: "), std::string::npos) << log.str();
  EXPECT_NE(log.str().find(" 19 not run;"), std::string::npos) << log.str();

  // Stopped after three runs (as by a kill: the records written so far stay), then run again.
  auto cut = o;
  cut.out_dir = dir.file("cut");
  cut.jobs = 1;
  cut.on_run = [](size_t done, size_t) {
    if (done == 3) throw std::runtime_error("stopped");
  };
  std::ostringstream first;
  EXPECT_THROW(reproduce_all(tiny, cut, first), std::runtime_error);
  cut.on_run = nullptr;
  std::ostringstream second;
  reproduce_all(tiny, cut, second);
  EXPECT_NE(second.str().find("8 runs, 3 finished"), std::string::npos) << second.str();
  for (const char* alg : {"bc", "stable_bc"})
    for (int64_t demos : {2, 3})
      for (int64_t rep : {0, 1}) {
        const RunKey key{alg, demos, rep};
        const auto name = fmt::format("intersection/runs/{}/demos{}_rep{}.json", alg, demos, rep);
        EXPECT_EQ(record_text_without_timing(dir.file("whole/" + name), key),
                  record_text_without_timing(dir.file("cut/" + name), key))
            << name;
      }
}

}  // namespace
}  // namespace stablebc::experiments
