#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>
#include <nlohmann/json.hpp>

#include "stablebc/common/error.h"
#include "stablebc/common/folder_lock.h"
#include "stablebc/runner/blas_kernels.h"
#include "stablebc/runner/experiment_folder.h"
#include "stablebc/runner/grid_run.h"
#include "stablebc/runner/reproduce.h"
#include "stablebc/runner/run_grid.h"
#include "stablebc/runner/run_pool.h"
#include "stablebc/reports/summary_report.h"
#include "stablebc/runner/run_record.h"
#include "stablebc/tasks/air_hockey_task.h"
#include "stablebc/tasks/intersection_task.h"
#include "stablebc/tasks/quadrotor_task.h"
#include "stablebc/common/atomic_file.h"
#include "stablebc/tasks/task.h"
#include "stablebc/tasks/visual_task.h"
#include "tests/support/small_grid.h"
#include "tests/support/test_support.h"

namespace stablebc::experiments {
namespace {

using stablebc::testing::TempDir;
namespace fs = std::filesystem;

using stablebc::testing::small_grid;
ReproduceOptions tiny(const std::string& out) { return small_grid(out); }
std::string read(const std::string& path) { return read_text_file(path); }

// A run whose training resumed from its checkpoint (here: killed after its
// last epoch, before its record) counts the earlier process's training time.
TEST(Reproduce, AResumedTrainingCountsTheTimeBeforeTheResume) {
  TempDir dir;
  const std::string out = dir.file("exp");
  tasks::IntersectionTask task;
  auto o = tiny(out);
  o.algorithms = {"bc"};
  o.reps = 1;
  o.jobs = 1;
  o.epochs = 1000;
  std::ostringstream log;
  reproduce(task, o, log);
  const auto curve = read(out + "/runs/bc/demos2_rep0/loss_curve.csv");
  const auto last = curve.substr(curve.rfind('\n', curve.size() - 2) + 1);
  const double trained_before = std::stod(last.substr(last.rfind(',') + 1));
  ASSERT_GT(trained_before, 0.0);
  fs::remove(out + "/runs/bc/demos2_rep0.json");
  const auto again = reproduce(task, o, log);
  ASSERT_EQ(again.size(), 1u);
  EXPECT_GE(again[0].train_seconds, trained_before - 0.001);  // the curve keeps 3 decimals
}

TEST(Reproduce, WritesRecordsSummaryAndFigureAndResumes) {
  TempDir dir;
  const std::string out = dir.file("exp");
  tasks::IntersectionTask task;
  std::ostringstream log;
  const auto records = reproduce(task, tiny(out), log);
  ASSERT_EQ(records.size(), 4u);
  write_summary(task, out, records, "", log);
  EXPECT_TRUE(fs::exists(out + "/runs/stable_bc/demos2_rep1.json"));
  EXPECT_TRUE(fs::exists(out + "/data/demos2_rep0.csv"));
  const auto csv = read(out + "/summary.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "alg,demos,test_case,mean,sem,n");
  EXPECT_NE(csv.find("stable_bc,2,3,"), std::string::npos);
  EXPECT_NE(read(out + "/summary.md").find("| stable_bc - bc | 2 | 1 |"), std::string::npos);
  EXPECT_TRUE(fs::exists(out + "/figures/intersection_vs_demos.png"));

  // A second call finds every run finished and repeats none.
  const auto stamp = fs::last_write_time(out + "/runs/bc/demos2_rep0.json");
  std::ostringstream again;
  const auto second = reproduce(task, tiny(out), again);
  EXPECT_NE(again.str().find("4 already finished, 0 to do"), std::string::npos) << again.str();
  EXPECT_EQ(fs::last_write_time(out + "/runs/bc/demos2_rep0.json"), stamp);
  ASSERT_EQ(second.size(), 4u);

  // Finished runs are only reused with the settings that made them.
  auto longer = tiny(out);
  longer.epochs = 4;
  EXPECT_THROW_WITH(reproduce(task, longer, again), InputError, "--epochs 3", "asks for 4");

  // Same seeds, same numbers: algorithms share data and test starts per repetition.
  const auto a = load_record(out + "/runs/bc/demos2_rep0.json", "intersection", {"bc", 2, 0});
  const auto b = load_record(out + "/runs/stable_bc/demos2_rep0.json", "intersection", {"stable_bc", 2, 0});
  EXPECT_EQ(a.data_seed, b.data_seed);
  EXPECT_EQ(a.eval_seed, b.eval_seed);
  // Records name the BLAS kernels that computed them (the process's own).
  EXPECT_EQ(a.blas, blas_kernels());
}

TEST(Reproduce, SchedulesTheSmallestAmountFirstAndTheCostlierAlgorithmFirstWithinIt) {
  std::vector<RunKey> runs{{"bc", 20, 0}, {"stable_bc", 20, 0}, {"bc", 5, 0},
                           {"stable_bc", 5, 1}, {"bc", 5, 1},  {"stable_bc", 5, 0}};
  const tasks::IntersectionTask task;
  schedule_runs(RunCosts(task), runs);
  std::vector<std::string> ids;
  for (const auto& k : runs) ids.push_back(k.id());
  EXPECT_EQ(ids, (std::vector<std::string>{"stable_bc/demos5_rep1", "stable_bc/demos5_rep0", "bc/demos5_rep0",
                                           "bc/demos5_rep1", "stable_bc/demos20_rep0", "bc/demos20_rep0"}));
}

TEST(BlasKernels, NameTheLibraryAndItsCore) {
  const auto s = blas_kernels();
  if (s.rfind("OpenBLAS", 0) == 0)
    EXPECT_NE(s.find(", core "), std::string::npos) << s;
  else
    EXPECT_EQ(s, "not OpenBLAS");
}

TEST(BlasKernels, TwoJobsAskingAtOnceReadTheSameName) {
  // openblas_get_config rewrites one static buffer per call; reproduce's jobs
  // ask from their own threads when they save a record.
  const auto expected = blas_kernels();
  std::atomic<int> differing{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&] {
      for (int i = 0; i < 2000; ++i) differing += blas_kernels() != expected;
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(differing.load(), 0);
}

TEST(Reproduce, OneJobAndTwoJobsGiveTheSameRecords) {
  TempDir dir;
  const tasks::IntersectionTask task;
  std::ostringstream log;
  auto one = tiny(dir.file("one"));
  one.jobs = 1;
  one.algorithms = {"bc", "stable_bc", "ccil"};
  auto two = one;
  two.jobs = 2;
  two.out_dir = dir.file("two");
  auto a = reproduce(task, one, log);
  auto b = reproduce(task, two, log);
  write_summary(task, one.out_dir, a, "", log);
  write_summary(task, two.out_dir, b, "", log);
  ASSERT_EQ(a.size(), 6u);
  ASSERT_EQ(a.size(), b.size());
  auto by_id = [](std::vector<RunRecord>& v) {
    std::sort(v.begin(), v.end(), [](const RunRecord& x, const RunRecord& y) { return x.key.id() < y.key.id(); });
  };
  by_id(a);
  by_id(b);
  for (size_t i = 0; i < a.size(); ++i) {
    SCOPED_TRACE(a[i].key.id());
    EXPECT_EQ(a[i].key.id(), b[i].key.id());
    EXPECT_EQ(a[i].data_seed, b[i].data_seed);
    EXPECT_EQ(a[i].train_seed, b[i].train_seed);
    EXPECT_EQ(a[i].final_loss, b[i].final_loss);
    EXPECT_EQ(a[i].train_rows, b[i].train_rows);
    EXPECT_EQ(a[i].config_json, b[i].config_json);
    for (const auto& [test, m] : a[i].tests) EXPECT_EQ(m.scores, b[i].tests.at(test).scores) << "test " << test;
  }
  EXPECT_EQ(read(dir.file("one/summary.csv")), read(dir.file("two/summary.csv")));
}

TEST(Reproduce, RefusesAnotherTasksFolderAndCorruptRecords) {
  TempDir dir;
  tasks::IntersectionTask task;
  std::ostringstream log;
  const std::string other = dir.file("other");
  fs::create_directories(other);
  stablebc::testing::write_file(other + "/experiment.json", "{\"task\": \"quadrotor\"}");
  EXPECT_THROW_WITH(reproduce(task, tiny(other), log), InputError, "task 'quadrotor'", "another --out");

  const std::string stray = dir.file("stray");
  fs::create_directories(stray);
  stablebc::testing::write_file(stray + "/notes.txt", "mine");
  EXPECT_THROW_WITH(reproduce(task, tiny(stray), log), InputError, "not a stablebc results folder");

  const std::string out = dir.file("exp");
  fs::create_directories(out + "/runs/bc");
  stablebc::testing::write_file(out + "/experiment.json",
                                "{\"task\": \"intersection\", \"seed\": 0, \"epochs\": 3, \"rollouts\": 3}");
  stablebc::testing::write_file(out + "/runs/bc/demos2_rep1.json", "{\"task\": \"intersection\", \"alg");
  EXPECT_THROW_WITH(reproduce(task, tiny(out), log), InputError, "demos2_rep1.json", "corrupt run record");
}

// One run's failure (here a damaged checkpoint in its folder) costs that run:
// the others finish and keep their records, the log names the failed run, and
// the first failure is rethrown once they are done. Three failures in a row
// stop the pool: the cause is then not one run's.
TEST(Reproduce, AFailedRunCostsOnlyThatRunAndThreeInARowStop) {
  TempDir dir;
  tasks::IntersectionTask task;
  const std::string out = dir.file("exp");
  auto o = tiny(out);
  o.jobs = 1;  // the failures in a row below, one at a time
  o.reps = 1;
  std::ostringstream log;
  ASSERT_EQ(reproduce(task, o, log).size(), 2u);
  auto damage = [&](const std::string& run) { stablebc::testing::damage_checkpoint(out + "/runs/" + run); };
  damage("stable_bc/demos2_rep1");
  o.reps = 3;
  std::ostringstream one;
  EXPECT_THROW_WITH(reproduce(task, o, one), InputError, "stable_bc/demos2_rep1/checkpoint.pt");
  EXPECT_NE(one.str().find("stable_bc/demos2_rep1 failed, no record saved: "), std::string::npos) << one.str();
  EXPECT_NE(one.str().find("1 of 4 runs failed, 3 finished with their records saved"), std::string::npos) << one.str();
  EXPECT_FALSE(fs::exists(out + "/runs/stable_bc/demos2_rep1.json"));
  for (const char* run : {"stable_bc/demos2_rep2", "bc/demos2_rep1", "bc/demos2_rep2"})
    EXPECT_TRUE(fs::exists(out + "/runs/" + std::string(run) + ".json")) << run;

  // The same command goes on from them (the failed run and two more
  // repetitions, every one damaged): three fail, two are not started.
  o.reps = 5;
  for (const char* run : {"stable_bc/demos2_rep3", "stable_bc/demos2_rep4", "bc/demos2_rep3", "bc/demos2_rep4"})
    damage(run);
  std::ostringstream three;
  EXPECT_THROW_WITH(reproduce(task, o, three), GridStopped, "task intersection: 3 runs failed in a row",
                    "checkpoint.pt");
  EXPECT_NE(three.str().find("5 already finished, 5 to do"), std::string::npos) << three.str();
  EXPECT_NE(three.str().find("3 runs failed in a row: stopping"), std::string::npos) << three.str();
  EXPECT_NE(three.str().find("3 of 5 runs failed, 2 not started, 0 finished"), std::string::npos)
      << three.str();
}

// A reproduction whose runs failed summarises those it saved, marked as
// partial; with none saved it writes no summary and says why, and the
// failure is the run's.
TEST(Reproduce, FailedRunsLeaveTheSummaryOfTheSavedOnes) {
  TempDir dir;
  tasks::IntersectionTask task;
  auto o = tiny(dir.file("exp"));
  o.reps = 1;
  o.algorithms = {"bc"};
  std::ostringstream log;
  ASSERT_EQ(reproduce(task, o, log).size(), 1u);  // a results folder, no summary
  fs::remove(o.out_dir + "/runs/bc/demos2_rep0.json");
  stablebc::testing::damage_checkpoint(o.out_dir + "/runs/bc/demos2_rep0");
  std::ostringstream none;
  EXPECT_THROW_WITH(reproduce_and_summarise(task, o, none), InputError, "checkpoint.pt");
  EXPECT_NE(none.str().find("none of the grid's 1 run has a record: no summary"), std::string::npos) << none.str();
  EXPECT_FALSE(fs::exists(o.out_dir + "/summary.md"));
  fs::remove_all(o.out_dir + "/runs/bc/demos2_rep0");
  o.reps = 2;
  stablebc::testing::damage_checkpoint(o.out_dir + "/runs/bc/demos2_rep1");
  std::ostringstream one;
  EXPECT_THROW_WITH(reproduce_and_summarise(task, o, one), InputError, "checkpoint.pt");
  EXPECT_NE(one.str().find("Partial: the summary of the 1 run saved; 1 of the grid's 2 have no record yet"),
            std::string::npos)
      << one.str();
  EXPECT_NE(read(o.out_dir + "/summary.md").find("> Partial: the summary of the 1 run saved;"), std::string::npos);
}

// A run whose shared data failed to be made or read fails the runs sharing
// it at once (it would fail the same way again), with the reason.
TEST(Reproduce, TheRunsSharingDataThatFailedAreNotRunAgain) {
  TempDir dir;
  tasks::IntersectionTask task;
  const std::string out = dir.file("exp");
  auto o = tiny(out);
  o.jobs = 1;
  o.reps = 1;
  std::ostringstream log;
  ASSERT_EQ(reproduce(task, o, log).size(), 2u);
  stablebc::testing::write_file(out + "/data/demos2_rep1.csv", "x0,u0\n1,2,3\n");
  o.reps = 2;
  std::ostringstream again;
  EXPECT_THROW_WITH(reproduce(task, o, again), InputError, "demos2_rep1.csv");
  const auto text = again.str();
  const auto first = text.find(" failed, no record saved: ");
  ASSERT_NE(first, std::string::npos) << text;
  EXPECT_NE(text.find("/demos2_rep1.csv", first), std::string::npos) << text;
  EXPECT_NE(text.find("/demos2_rep1 not run, no record saved: its data (demos2_rep1) failed for "), std::string::npos)
      << text;
  EXPECT_NE(text.find("2 of 2 runs failed, 0 finished"), std::string::npos) << text;

  // Runs under way together when their data fails fail the same way, but as
  // one failure of the data, not three in a row (which would stop the pool).
  o.algorithms = {"bc", "stable_bc", "ccil"};
  o.reps = 1;
  o.jobs = 3;
  const std::string par = dir.file("par");
  o.out_dir = par;
  ASSERT_EQ(reproduce(task, o, log).size(), 3u);
  stablebc::testing::write_file(par + "/data/demos2_rep1.csv", "x0,u0\n1,2,3\n");
  o.reps = 2;
  std::ostringstream together;
  EXPECT_THROW_WITH(reproduce(task, o, together), InputError, "demos2_rep1.csv");
  EXPECT_EQ(together.str().find("in a row"), std::string::npos) << together.str();
  EXPECT_NE(together.str().find("3 of 3 runs failed, 0 finished"), std::string::npos) << together.str();
}

// Data a killed run made before its record is found by the files' presence,
// for the plans and ETAs: each plan's files, and the task's preparation
// where it has one (the visual task's autoencoder, saved last).
TEST(Reproduce, DataOnDiskCountsAsMadeByEachPlansFiles) {
  TempDir dir;
  const RunKey bc{"bc", 2, 1}, dart{"dart", 2, 1};
  tasks::IntersectionTask intersection;  // fresh demonstrations per (amount, repetition)
  auto o = tiny(dir.file("fresh"));
  const RunGrid fresh(intersection, o);
  fs::create_directories(o.out_dir + "/data");
  EXPECT_FALSE(fresh.shared_item_made(bc));
  stablebc::testing::write_file(o.out_dir + "/data/demos2_rep0.csv", "");
  EXPECT_FALSE(fresh.shared_item_made(bc));  // another repetition's
  stablebc::testing::write_file(o.out_dir + "/data/demos2_rep1.csv", "");
  EXPECT_TRUE(fresh.shared_item_made(bc));

  tasks::QuadrotorTask quadrotor;  // a nested pool per repetition, and DART's own rounds
  auto q = tiny(dir.file("nested"));
  q.algorithms = {"bc", "dart"};
  const RunGrid pools(quadrotor, q);
  ExperimentFolder(q.out_dir).claim("quadrotor", pools.options());  // a folder to share data from, below
  fs::create_directories(q.out_dir + "/data");
  stablebc::testing::write_file(q.out_dir + "/data/expert_rep1.csv", "");
  EXPECT_TRUE(pools.shared_item_made(bc));
  EXPECT_FALSE(pools.shared_item_made(dart));  // its own rounds, not the expert's pool
  stablebc::testing::write_file(q.out_dir + "/data/" + pools.shared_item(dart) + ".csv", "");
  EXPECT_TRUE(pools.shared_item_made(dart));
  // Or in the folder the runs would take it from (--data-from): the
  // expert's pool, not DART's own rounds (which depend on its settings).
  auto q2 = tiny(dir.file("second"));
  q2.algorithms = {"bc", "dart"};
  q2.shared_data = q.out_dir;
  const RunGrid second(quadrotor, q2);
  EXPECT_TRUE(second.shared_item_made(bc));
  EXPECT_FALSE(second.shared_item_made(dart));

  // The arm's pools are robomimic HDF5 files.
  const auto arm = tasks::make_task("arm");
  auto a = tiny(dir.file("arm"));
  const RunGrid hdf5(*arm, a);
  fs::create_directories(a.out_dir + "/data");
  stablebc::testing::write_file(a.out_dir + "/data/expert_rep1.csv", "");
  EXPECT_FALSE(hdf5.shared_item_made(bc));
  stablebc::testing::write_file(a.out_dir + "/data/expert_rep1.hdf5", "");
  EXPECT_TRUE(hdf5.shared_item_made(bc));

  tasks::AirHockeyTask air_hockey;  // a recording per subject, pooled per (amount, repetition)
  auto h = tiny(dir.file("subjects"));
  h.demos = {15};
  const RunGrid subjects(air_hockey, h);
  fs::create_directories(h.out_dir + "/data");
  const RunKey played{"bc", 15, 1};
  const std::string id = subjects.shared_item(played);  // subjects_<k>_<l>...
  ASSERT_EQ(id.rfind("subjects_", 0), 0u) << id;
  std::vector<std::string> numbers;
  std::stringstream in(id.substr(9));
  for (std::string n; std::getline(in, n, '_');) numbers.push_back(n);
  ASSERT_FALSE(numbers.empty()) << id;
  for (const auto& n : numbers) {
    EXPECT_FALSE(subjects.shared_item_made(played)) << "before subject " << n;
    stablebc::testing::write_file(h.out_dir + "/data/subject" + n + ".csv", "");
  }
  EXPECT_TRUE(subjects.shared_item_made(played));

  tasks::VisualTask visual;
  auto v = tiny(dir.file("visual"));
  v.algorithms = {"bc"};
  const RunGrid nested(visual, v);
  fs::create_directories(v.out_dir + "/data");
  EXPECT_FALSE(nested.shared_item_made(bc));
  stablebc::testing::write_file(v.out_dir + "/data/expert_rep1.csv", "");
  EXPECT_FALSE(nested.shared_item_made(bc));  // its encoder is not trained yet
  fs::create_directories(v.out_dir + "/data/demos2_rep1_prepared");
  EXPECT_FALSE(nested.shared_item_made(bc));  // nor by a killed training's folder
  stablebc::testing::write_file(v.out_dir + "/data/demos2_rep1_prepared/autoencoder.pt", "");
  EXPECT_TRUE(nested.shared_item_made(bc));
}

// The pool's progress counts data on disk as made, as the runs will load it:
// after the first run (repetition 1, which made its data), nothing is left
// to make, repetition 2's demonstrations being there already.
TEST(Reproduce, TheProgressCountsDataOnDiskAsMade) {
  TempDir dir;
  tasks::IntersectionTask task;
  auto o = tiny(dir.file("exp"));
  o.jobs = 1;
  o.reps = 1;
  std::ostringstream log;
  ASSERT_EQ(reproduce(task, o, log).size(), 2u);
  fs::copy_file(o.out_dir + "/data/demos2_rep0.csv", o.out_dir + "/data/demos2_rep2.csv");
  o.reps = 3;
  std::ostringstream more;
  ASSERT_EQ(reproduce(task, o, more).size(), 6u);
  const auto at = more.str().find("[reproduce] 3/6 done");
  ASSERT_NE(at, std::string::npos) << more.str();
  const std::string line = more.str().substr(at, more.str().find('\n', at) - at);
  EXPECT_NE(line.find("demos2_rep1"), std::string::npos) << line;
  EXPECT_EQ(line.find("data item"), std::string::npos) << line;
}

TEST(Reproduce, RecordsKeepPathsInsideTheResultsFolderRelative) {
  const auto config = nlohmann::json::parse(record_config(
      R"({"encoder": "/tmp/x/visual/data/demos5_rep0_prepared/autoencoder.pt", "task": "visual", "other": "/elsewhere/a",
          "epochs": 3})",
      "/tmp/x/visual"));
  EXPECT_EQ(config.at("encoder"), "data/demos5_rep0_prepared/autoencoder.pt");
  EXPECT_EQ(config.at("other"), "/elsewhere/a");
  EXPECT_EQ(config.at("task"), "visual");
  EXPECT_EQ(config.at("epochs"), 3);
  // A folder whose name is a prefix of another's is not inside it.
  EXPECT_EQ(nlohmann::json::parse(record_config(R"({"encoder": "/tmp/x/visual2/a.pt"})", "/tmp/x/visual")).at("encoder"),
            "/tmp/x/visual2/a.pt");
}

TEST(RunRecord, RoundTripAndMismatch) {
  TempDir dir;
  RunRecord r;
  r.task = "intersection";
  r.key = {"ccil", 5, 3};
  r.data_seed = 1ull << 63;
  r.config_json = "{\"lr\": 0.0001}";
  r.tests[2] = {-12.5, 0.25, 2, {-12.25, -12.75}, {{"zeta", 0.5}, {"alpha", 3.0}, {"time_to_goal", std::nan("")}}};
  r.tests[3] = {1.0, 0.0, 1, {1.0}, {}};
  r.blas = "OpenBLAS 0.3.21, core Haswell";
  save_record(r, dir.file("r.json"));
  const auto back = load_record(dir.file("r.json"), "intersection", {"ccil", 5, 3});
  EXPECT_EQ(back.blas, r.blas);
  ASSERT_EQ(back.tests.at(2).details.size(), 3u);  // in the evaluation's order
  EXPECT_EQ(back.tests.at(2).details[0], r.tests.at(2).details[0]);
  EXPECT_EQ(back.tests.at(2).details[1], r.tests.at(2).details[1]);
  EXPECT_EQ(back.tests.at(2).details[2].first, "time_to_goal");
  EXPECT_TRUE(std::isnan(back.tests.at(2).details[2].second));  // written as null, read back as NaN
  EXPECT_TRUE(back.tests.at(3).details.empty());
  EXPECT_EQ(read_text_file(dir.file("r.json")).find("\"details\": []"), std::string::npos);  // none written when empty
  EXPECT_EQ(back.data_seed, r.data_seed);
  EXPECT_EQ(back.tests.at(2).scores, r.tests.at(2).scores);
  EXPECT_THROW_WITH(load_record(dir.file("r.json"), "intersection", {"ccil", 5, 4}), InputError,
                    "is for ccil/demos5_rep3");
  EXPECT_THROW_WITH(load_record(dir.file("r.json"), "visual", {"ccil", 5, 3}), InputError,
                    "task 'intersection'");
}

TEST(Summary, TheEvaluationsFurtherFiguresAreSummarisedPerCell) {
  // Two repetitions of one cell with details (one NaN, left out), another
  // cell without: a table of mean +- SEM in the evaluations' order; none
  // when no record has details.
  const auto task = tasks::make_task("intersection");
  const auto record = [](const std::string& alg, int64_t rep, std::vector<std::pair<std::string, double>> details) {
    RunRecord r;
    r.task = "intersection";
    r.key = {alg, 5, rep};
    r.tests[1] = {1.0, 0.0, 1, {1.0}, std::move(details)};
    return r;
  };
  const std::vector<RunRecord> records = {record("bc", 0, {{"zeta_m", 0.25}, {"alpha", std::nan("")}}),
                                          record("bc", 1, {{"zeta_m", 0.75}, {"alpha", 4.0}}),
                                          record("stable_bc", 0, {})};
  const auto md = summary_markdown(*task, summarize(records), records);
  EXPECT_NE(md.find("## Further figures of the evaluations"), std::string::npos) << md;
  EXPECT_NE(md.find("| algorithm | demos | test | zeta_m | alpha |"), std::string::npos) << md;
  EXPECT_NE(md.find("| bc | 5 | 1 | 0.5 +- 0.25 | 4 +- 0 |"), std::string::npos) << md;
  EXPECT_EQ(md.find("| stable_bc | 5 | 1 |"), md.rfind("| stable_bc | 5 | 1 |")) << md;  // only in the main table
  const std::vector<RunRecord> plain = {record("bc", 0, {})};
  EXPECT_EQ(summary_markdown(*task, summarize(plain), plain).find("Further figures"), std::string::npos);
}

TEST(RunRecord, AnEditedOrDamagedRecordIsRefused) {
  TempDir dir;
  RunRecord r;
  r.task = "intersection";
  r.key = {"bc", 5, 0};
  r.config_json = "{}";
  r.tests[1] = {-12.5, 0.25, 2, {-12.25, -12.75}, {}};
  save_record(r, dir.file("r.json"));
  std::string text = read(dir.file("r.json"));
  const auto at = text.find("-12.25");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 6, "-10.25");  // still valid JSON, another metric
  std::ofstream(dir.file("r.json")) << text;
  EXPECT_THROW_WITH(load_record(dir.file("r.json"), "intersection", {"bc", 5, 0}), InputError,
                    "r.json", "fails its content hash");
}

TEST(RunRecord, ATestMustBeNumberedFromOneAndHoldItsNScores) {
  TempDir dir;
  RunRecord r;
  r.task = "intersection";
  r.key = {"bc", 5, 0};
  r.config_json = "{}";
  r.tests[-7] = {-12.5, 0.25, 2, {-12.25, -12.75}, {}};  // hashed as written: only the checks below refuse it
  save_record(r, dir.file("neg.json"));
  EXPECT_THROW_WITH(load_record(dir.file("neg.json"), "intersection", {"bc", 5, 0}), InputError, "neg.json",
                    "test key '-7' is not a test number from 1");
  r.tests.clear();
  r.tests[1] = {-12.5, 0.25, 3, {-12.25, -12.75}, {}};
  save_record(r, dir.file("n.json"));
  EXPECT_THROW_WITH(load_record(dir.file("n.json"), "intersection", {"bc", 5, 0}), InputError, "n.json",
                    "test 1 says n = 3 but holds 2 scores");
  EXPECT_THROW_WITH(load_record(dir.file("none.json"), "intersection", {"bc", 5, 0}), InputError, "none.json",
                    "cannot open run record (No such file or directory)");
}

TEST(Reproduce, ARecordOfAnotherGridIsNotCountedAsFinished) {
  TempDir dir;
  tasks::IntersectionTask task;
  std::ostringstream log;
  auto a = tiny(dir.file("a"));
  a.reps = 1;
  a.algorithms = {"bc"};
  reproduce(task, a, log);
  auto b = a;
  b.out_dir = dir.file("b");
  b.epochs = 2;
  b.rollouts = 2;
  reproduce(task, b, log);
  // a's record copied over b's: same name, another grid's run.
  fs::copy_file(dir.file("a/runs/bc/demos2_rep0.json"), dir.file("b/runs/bc/demos2_rep0.json"),
                fs::copy_options::overwrite_existing);
  EXPECT_THROW_WITH(reproduce(task, b, log), InputError, "b/runs/bc/demos2_rep0.json",
                    "run record of another grid: made with --epochs 3 --rollouts 3 where this folder's "
                    "experiment.json gives --epochs 2 --rollouts 2");
  EXPECT_THROW_WITH(ExperimentFolder(b.out_dir).records(ExperimentFolder(b.out_dir).read()), InputError, "another grid");
  // Another seed changes the command too; a record whose seeds were edited (and rehashed) is refused by them.
  auto r = load_record(dir.file("a/runs/bc/demos2_rep0.json"), "intersection", {"bc", 2, 0});
  r.train_seed += 1;
  save_record(r, dir.file("a/runs/bc/demos2_rep0.json"));
  EXPECT_THROW_WITH(ExperimentFolder(a.out_dir).records(ExperimentFolder(a.out_dir).read()), InputError, "seeds (train",
                    "are not those of this folder's seed 0");
  // A grown grid (more amounts, repetitions, algorithms) keeps its records.
  auto grown = b;
  fs::remove(dir.file("b/runs/bc/demos2_rep0.json"));
  reproduce(task, b, log);
  grown.demos = {2, 3};
  grown.reps = 2;
  std::ostringstream again;
  EXPECT_NO_THROW(reproduce(task, grown, again));
  EXPECT_NE(again.str().find("1 already finished"), std::string::npos) << again.str();
}

TEST(Reproduce, ASecondRunOnTheSameFolderIsRefusedWhileTheFirstHoldsIt) {
  TempDir dir;
  const FolderLock first(dir.file("out"), "the first reproduce");
  tasks::IntersectionTask task;
  std::ostringstream log;
  EXPECT_THROW_WITH(reproduce(task, tiny(dir.file("out")), log), InputError, "is in use by",
                    "the first reproduce");
  EXPECT_FALSE(fs::exists(dir.file("out/experiment.json")));
}

}  // namespace
}  // namespace stablebc::experiments
