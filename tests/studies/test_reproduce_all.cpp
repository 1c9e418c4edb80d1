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

#include "stablebc/common/atomic_file.h"
#include "stablebc/common/error.h"
#include "stablebc/runner/profile.h"
#include "stablebc/runner/run_pool.h"
#include "stablebc/runner/run_record.h"
#include "stablebc/studies/reproduce_all.h"
#include "stablebc/tasks/visual_task.h"
#include "tests/support/small_grid.h"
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

// The tests' profile settings: 3 epochs, 2 rollouts per test, into `out`.
AllOptions small_profile(const std::string& out, int jobs) {
  AllOptions o;
  o.epochs = 3;
  o.rollouts = 2;
  o.jobs = jobs;
  o.out_dir = out;
  return o;
}

TEST(Profile, PlansFirstAndAnInterruptedProfileResumesToTheSameRecords) {
  TempDir dir;
  const Profile tiny{"tiny", "a test", {{"intersection", {2, 3}, {"bc", "stable_bc"}, 2}}};
  auto o = small_profile(dir.file("whole"), 2);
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

// The plan checks every folder and finished record as the task's
// reproduction will, and names each one it would stop at before anything
// runs, rather than after the hours of the tasks before it.
TEST(Profile, ThePlanNamesEveryFolderAndRecordTheReproductionWouldStopAt) {
  TempDir dir;
  const Profile made{"made", "a test", {{"intersection", {2}, {"bc"}, 2}}};
  auto o = small_profile(dir.file("a"), 2);
  std::ostringstream log;
  reproduce_all(made, o, log);
  auto other_seed = o;
  other_seed.out_dir = dir.file("b");
  other_seed.seed = 1;
  reproduce_all(made, other_seed, log);
  const std::string runs = dir.file("a/intersection/runs/bc/");
  fs::copy_file(dir.file("b/intersection/runs/bc/demos2_rep0.json"), runs + "demos2_rep0.json",
                fs::copy_options::overwrite_existing);
  stablebc::testing::write_file(runs + "demos2_rep1.json", "{\"task\": \"intersection\", \"alg");

  const Profile more{"more", "a test", {{"intersection", {2, 3}, {"bc"}, 2}}};
  for (bool plan_only : {true, false}) {
    o.plan_only = plan_only;
    std::ostringstream plan;
    EXPECT_THROW_WITH(reproduce_all(more, o, plan), InputError, "2 folders or records above would stop",
                      "demos2_rep0.json: run record of another grid");
    EXPECT_NE(plan.str().find("[all] refused: " + runs + "demos2_rep0.json: run record of another grid"),
              std::string::npos)
        << plan.str();
    EXPECT_NE(plan.str().find("[all] refused: " + runs + "demos2_rep1.json"), std::string::npos) << plan.str();
    EXPECT_FALSE(fs::exists(runs + "demos3_rep0.json"));  // nothing ran
  }
  // A folder of other settings is one refusal, not one per record.
  o.epochs = 4;
  std::ostringstream plan;
  EXPECT_THROW_WITH(reproduce_all(more, o, plan), InputError, "1 folder or record above", "--epochs 3");
  EXPECT_EQ(plan.str().find("refused: " + runs), std::string::npos) << plan.str();
}

// The plan prices the data still to make by what items of its kind cost in
// the folder (here a record says its demonstrations took 100 s: 50 s a
// demonstration, so those of 3 cost 150 s), and says so where none is known.
TEST(Profile, ThePlanPricesTheDataLeftByTheItemsTheFolderMade) {
  TempDir dir;
  auto o = small_profile(dir.file("out"), 1);
  o.plan_only = true;
  const Profile more{"more", "a test", {{"intersection", {2, 3}, {"bc"}, 1}}};
  std::ostringstream fresh;
  reproduce_all(more, o, fresh);
  EXPECT_NE(fresh.str().find(", 2 data items to make (cost unknown: none made yet)"), std::string::npos)
      << fresh.str();
  EXPECT_NE(fresh.str().find("; and 2 data items not priced (their tasks have made none yet)"), std::string::npos)
      << fresh.str();
  o.plan_only = false;
  std::ostringstream log;
  reproduce_all(Profile{"first", "a test", {{"intersection", {2}, {"bc"}, 1}}}, o, log);
  const std::string path = dir.file("out/intersection/runs/bc/demos2_rep0.json");
  auto record = load_record(path, "intersection", {"bc", 2, 0});
  record.collect_seconds = 100;
  record.train_seconds = 36000;  // as on a machine far slower than the model's
  save_record(record, path);
  o.plan_only = true;
  std::ostringstream plan;
  reproduce_all(more, o, plan);
  EXPECT_NE(plan.str().find(", 1 data item to make (~2m30s)"), std::string::npos) << plan.str();
  // The run left is planned by what the finished one took (RunCosts), not
  // by the model alone: at least its 10 hours, where the model says seconds.
  const std::string lead = "[all] 2 runs, 1 finished; estimated ";
  const auto at = plan.str().find(lead);
  ASSERT_NE(at, std::string::npos) << plan.str();
  const auto begin = at + lead.size();
  const std::string estimate = plan.str().substr(begin, plan.str().find(' ', begin) - begin);
  ASSERT_NE(estimate.find('h'), std::string::npos) << estimate;  // "10h20m", not "45m10s"
  EXPECT_GE(std::stoi(estimate), 10) << estimate;
  EXPECT_NE(plan.str().find("; their data another ~2m30s (1 item, priced by the items these folders made)"),
            std::string::npos)
      << plan.str();

  // A run killed after making its data, before its record: the data is on
  // disk (written whole), the run left will load it, and the plan counts it
  // as made. (Its contents do not matter to the plan, which reads no data.)
  fs::copy_file(dir.file("out/intersection/data/demos2_rep0.csv"), dir.file("out/intersection/data/demos3_rep0.csv"));
  std::ostringstream on_disk;
  reproduce_all(more, o, on_disk);
  EXPECT_EQ(on_disk.str().find("data item"), std::string::npos) << on_disk.str();
  EXPECT_EQ(on_disk.str().find("their data another"), std::string::npos) << on_disk.str();
}

// A task whose run fails keeps its other records and leaves the later tasks
// to run; the report is written, then the first failure is rethrown.
TEST(Profile, ATaskWhoseRunFailsLeavesTheLaterTasksToRun) {
  TempDir dir;
  auto o = small_profile(dir.file("out"), 1);
  std::ostringstream log;
  reproduce_all(Profile{"first", "a test", {{"intersection", {2}, {"bc"}, 1}}}, o, log);
  stablebc::testing::damage_checkpoint(dir.file("out/intersection/runs/bc/demos2_rep1"));
  const Profile two{"two", "a test", {{"intersection", {2}, {"bc"}, 3}, {"arm", {1}, {"bc"}, 1}}};
  std::ostringstream both;
  EXPECT_THROW_WITH(reproduce_all(two, o, both), InputError, "demos2_rep1/checkpoint.pt");
  EXPECT_NE(both.str().find("[all] task intersection stopped: "), std::string::npos) << both.str();
  EXPECT_NE(both.str().find("; the later tasks go on"), std::string::npos) << both.str();
  EXPECT_TRUE(fs::exists(dir.file("out/intersection/runs/bc/demos2_rep2.json")));
  EXPECT_TRUE(fs::exists(dir.file("out/arm/runs/bc/demos1_rep0.json")));
  EXPECT_TRUE(fs::exists(dir.file("out/report.html")));
  EXPECT_NE(both.str().find("[all] profile two: 1 of 2 tasks stopped (intersection)"), std::string::npos)
      << both.str();
  // Its summary is of the runs it saved (repetitions 0 and 2), and says so.
  EXPECT_NE(both.str().find("Partial: the summary of the 2 runs saved; 1 of the grid's 3 have no record yet"),
            std::string::npos)
      << both.str();
  const std::string summary = read_text_file(dir.file("out/intersection/summary.md"));
  const auto row = summary.find("| bc | 2 |");
  ASSERT_NE(row, std::string::npos) << summary;
  const std::string line = summary.substr(row, summary.find('\n', row) - row);
  EXPECT_EQ(line.substr(line.size() - 5), "| 2 |") << line;  // reps
  EXPECT_EQ(both.str().find("profile two finished"), std::string::npos) << both.str();

  // Failures in a row stop the task's runs and the profile: their cause is
  // likely not one run's.
  for (const char* rep : {"3", "4", "5"})
    stablebc::testing::damage_checkpoint(dir.file(std::string("out/intersection/runs/bc/demos2_rep") + rep));
  const Profile longer{"longer", "a test", {{"intersection", {2}, {"bc"}, 6}, {"arm", {1}, {"bc"}, 2}}};
  std::ostringstream stopped;
  EXPECT_THROW_WITH(reproduce_all(longer, o, stopped), GridStopped, "3 runs failed in a row");
  EXPECT_EQ(stopped.str().find("the later tasks go on"), std::string::npos) << stopped.str();
  EXPECT_NE(stopped.str().find("1 of 2 tasks stopped (intersection), 1 not begun"), std::string::npos)
      << stopped.str();
  EXPECT_FALSE(fs::exists(dir.file("out/arm/runs/bc/demos1_rep1.json")));
}

}  // namespace
}  // namespace stablebc::experiments
