// The air-hockey task: players' recordings, drawing seconds of rows, bad
// data, and an exported policy's rollouts with the video.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "stablebc/models/policy.h"
#include "stablebc/models/torchscript_export.h"
#include "stablebc/common/error.h"
#include "stablebc/runner/reproduce.h"
#include "stablebc/reports/summary_report.h"
#include "stablebc/tasks/air_hockey_task.h"
#include "tests/support/small_grid.h"
#include "tests/support/test_support.h"

namespace stablebc {
namespace {

using stablebc::testing::TempDir;

TEST(AirHockeyTask, RecordsTwentyRowsASecondOneEpisodePerRally) {
  const tasks::AirHockeyTask task;
  const auto data = task.record_subject(3, 20, 7, nullptr);
  ASSERT_EQ(data.size(), 400);
  EXPECT_EQ(data.nx(), 2);
  EXPECT_EQ(data.ny(), 4);
  EXPECT_EQ(data.nu(), 2);
  EXPECT_NO_THROW(task.validate_data(data, "d.csv"));
  // y2, y3 of a row are y0, y1 of the row before (within a rally).
  for (int64_t r = 1; r < data.size(); ++r)
    if (data.episode[r] == data.episode[r - 1]) {
      EXPECT_DOUBLE_EQ(data.y[r][2].item<double>(), data.y[r - 1][0].item<double>());
      EXPECT_DOUBLE_EQ(data.y[r][3].item<double>(), data.y[r - 1][1].item<double>());
    }
  // Same seed, same recording; another player, another one.
  const auto again = task.record_subject(3, 20, 7, nullptr);
  EXPECT_TRUE(torch::equal(data.u, again.u));
  EXPECT_FALSE(torch::equal(data.u, task.record_subject(4, 20, 7, nullptr).u));
  EXPECT_THROW_WITH(task.record_subject(10, 5, 7, nullptr), UsageError, "players 1..10", "11");
}

TEST(AirHockeyTask, DrawsSecondsOfRowsAndNamesTheShortfall) {
  const tasks::AirHockeyTask task;
  const auto data = task.record_subject(0, 30, 1, nullptr);
  for (auto draw : {tasks::Draw::kWithReplacement, tasks::Draw::kWithoutReplacement}) {
    const auto part = task.take_amount({data}, 15, 9, draw, "p1.csv");
    EXPECT_EQ(part.size(), 300);
    EXPECT_TRUE(torch::equal(part.x, task.take_amount({data}, 15, 9, draw, "p1.csv").x));
    EXPECT_FALSE(torch::equal(part.x, task.take_amount({data}, 15, 10, draw, "p1.csv").x));
    EXPECT_THROW_WITH(task.take_amount({data}, 60, 9, draw, "p1.csv"), InputError, "p1.csv", "60 s", "1200 rows",
                      "holds 600 rows (30.0 s)");
  }
  EXPECT_EQ(task.subjects(), 10);
  EXPECT_EQ(task.subjects_for(15, 3), std::vector<int64_t>({3}));
  EXPECT_EQ(task.subjects_for(1200, 3).size(), 10u);
}

// The row of `data` equal to row r of `part` (all columns), or -1.
int64_t source_row(const datasets::Dataset& data, const datasets::Dataset& part, int64_t r) {
  const auto s = torch::cat({data.x, data.y, data.u}, 1), p = torch::cat({part.x, part.y, part.u}, 1)[r];
  const auto hit = (s == p).all(1).nonzero();
  return hit.size(0) > 0 ? hit[0][0].item<int64_t>() : -1;
}

TEST(AirHockeyTask, WithReplacementDrawsAnEqualShareOfEachRecordingAsTheReference) {
  const tasks::AirHockeyTask task;
  const auto a = task.record_subject(0, 10, 1, nullptr), b = task.record_subject(1, 10, 1, nullptr);
  // 8 s from two players: 80 rows of each (k rows per person), repeats allowed.
  const auto part = task.take_amount({a, b}, 8, 3, tasks::Draw::kWithReplacement, "pool");
  ASSERT_EQ(part.size(), 160);
  int64_t repeats = 0;
  std::set<int64_t> seen;
  for (int64_t r = 0; r < 160; ++r) {
    const auto& from = r < 80 ? a : b;
    const int64_t row = source_row(from, part, r);
    ASSERT_GE(row, 0) << "row " << r << " is not a row of its player's recording";
    repeats += !seen.insert((r < 80 ? 0 : 1000) + row).second;
    // Episode ids: the first player's as recorded, the second's shifted past them.
    const int64_t shift = r < 80 ? 0 : *std::max_element(a.episode.begin(), a.episode.end()) + 1;
    EXPECT_EQ(part.episode[static_cast<size_t>(r)], from.episode[static_cast<size_t>(row)] + shift);
  }
  // 80 draws from 200 rows repeat a row with probability ~1 (birthday bound).
  EXPECT_GT(repeats, 0);
  // Without replacement the pool gives distinct rows.
  const auto distinct = task.take_amount({a, b}, 8, 3, tasks::Draw::kWithoutReplacement, "pool");
  const auto all = datasets::concat(a, b);
  std::set<int64_t> rows;
  for (int64_t r = 0; r < distinct.size(); ++r) rows.insert(source_row(all, distinct, r));
  EXPECT_EQ(static_cast<int64_t>(rows.size()), distinct.size());
  EXPECT_THROW_WITH(task.take_amount({a, b}, 25, 3, tasks::Draw::kWithReplacement, "pool"), InputError, "pool",
                    "250 rows", "holds 200 rows");
}

TEST(AirHockeyTask, PixelsOutsideTheImageAreNamed) {
  const tasks::AirHockeyTask task;
  auto data = task.record_subject(0, 2, 1, nullptr);
  data.y.index_put_({5, 1}, 900.0);
  EXPECT_THROW_WITH(task.validate_data(data, "d.csv"), InputError, "d.csv", "row 6", "y1", "900",
                    "385x203");
}

// Its policy's weights come from torch's default generator, seeded per test.
class AirHockeyPolicy : public stablebc::testing::SeededTest {};

TEST_F(AirHockeyPolicy, EvaluatesBothMetricsOnTheSameRolloutsAndRecordsAVideo) {
  TempDir dir;
  const tasks::AirHockeyTask task;
  models::Policy policy(models::PolicyOptions(2, 4, 2).hidden({8}));
  models::export_policy(policy, {"bc", "single_integrator", "air_hockey"}, dir.file("p.pt"));
  models::ExportedPolicy exported(dir.file("p.pt"));
  tasks::EvalOptions o;
  o.rollouts = 3;
  o.seed = 4;
  o.video_path = dir.file("out/roll.avi");
  o.plot_path = dir.file("roll.png");
  const auto hits = task.evaluate(exported, o);
  ASSERT_EQ(hits.scores.size(), 3u);
  // An untrained policy barely moves the paddle: it keeps fewer rallies going
  // than a demonstrator from the same launches, and hits are whole numbers.
  auto player = o;
  player.video_path.clear();
  player.plot_path.clear();
  const auto demonstrator = task.evaluate_subject(7, player);
  EXPECT_LT(hits.mean, demonstrator.mean);
  for (double h : hits.scores) EXPECT_EQ(h, std::floor(h));
  EXPECT_GT(std::filesystem::file_size(o.video_path), 1000u);
  EXPECT_FALSE(std::filesystem::exists(dir.file("out/.roll.partial.avi")));
  EXPECT_GT(std::filesystem::file_size(o.plot_path), 1000u);
  o.test_case = 2;
  o.video_path.clear();
  const auto changes = task.evaluate(exported, o);
  ASSERT_EQ(changes.details.size(), hits.details.size());
  EXPECT_DOUBLE_EQ(changes.details[0].second, hits.details[0].second);  // the same rollouts
  for (double c : changes.scores) EXPECT_GE(c, 0);
  o.test_case = 4;
  EXPECT_THROW_WITH(task.evaluate(exported, o), UsageError, "test cases 1", "got 4");
  o.test_case = 1;
  o.video_path = dir.file("roll.mp4");
  EXPECT_THROW_WITH(task.evaluate(exported, o), UsageError, ".avi", "roll.mp4");
}

TEST(AirHockeyTask, PlayersCanBeScoredLikePolicies) {
  const tasks::AirHockeyTask task;
  tasks::EvalOptions o;
  o.rollouts = 4;
  o.seed = 2;
  const auto r = task.evaluate_subject(7, o);
  ASSERT_EQ(r.scores.size(), 4u);
  EXPECT_GT(r.mean, 1.0);  // the demonstrators keep rallies going in the test protocol too
  EXPECT_THROW_WITH(task.evaluate_subject(-1, o), UsageError, "players 1..10", "got 0");
}

TEST(AirHockeyTask, ReproducesPerPlayerAndPooledAmountsWithTheAnova) {
  TempDir dir;
  tasks::AirHockeyTaskConfig config;
  config.recording_seconds = 12;  // short recordings: 240 rows per player
  config.combined_seconds = 100;  // drawn from all ten recordings
  const tasks::AirHockeyTask task(config);
  auto o = stablebc::testing::small_grid(dir.file("exp"));
  o.demos = {5, 10, 100};
  o.reps = 3;
  o.algorithms.clear();  // the task's own: BC and Stable-BC
  o.rollouts = 2;
  o.epochs = 2;
  std::ostringstream log;
  const auto records = experiments::reproduce(task, o, log);
  ASSERT_EQ(records.size(), 18u);  // bc, stable_bc x 3 amounts x 3 repetitions
  for (int k = 1; k <= 10; ++k) {
    EXPECT_TRUE(std::filesystem::exists(o.out_dir + "/data/subject" + std::to_string(k) + ".csv")) << k;
    EXPECT_TRUE(std::filesystem::exists(o.out_dir + "/data/subject" + std::to_string(k) + "_report.txt")) << k;
  }
  for (const auto& r : records) {
    EXPECT_EQ(r.train_rows, r.key.amount * 20) << r.key.id();
    EXPECT_EQ(r.tests.size(), 3u);
  }
  experiments::write_summary(task, o.out_dir, records, "", log);
  std::ifstream in(o.out_dir + "/summary.md");
  const std::string md((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(md.find("Repeated-measures ANOVA: stable_bc vs bc x seconds of data in {5, 10}"), std::string::npos);
  EXPECT_NE(md.find("F(1, 2)"), std::string::npos);  // 3 subjects
}

}  // namespace
}  // namespace stablebc
