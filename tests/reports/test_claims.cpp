// The paper's claims checked on synthetic run records whose answer is known,
// and the report made from such records alone.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "stablebc/common/error.h"
#include "stablebc/reports/cells.h"
#include "stablebc/reports/claims.h"
#include "stablebc/reports/paper_report.h"
#include "stablebc/runner/grid_run.h"
#include "stablebc/runner/run_record.h"
#include "stablebc/reports/stability_table.h"
#include "stablebc/stats/rm_anova.h"
#include "stablebc/tasks/task.h"
#include "stablebc/common/atomic_file.h"
#include "tests/support/test_support.h"

namespace stablebc::experiments {
namespace {

using stablebc::testing::TempDir;
namespace fs = std::filesystem;

// A record whose run mean in test t is about means[t]: a small wobble that
// depends on the repetition, test, amount and algorithm keeps the paired
// differences from being constant.
RunRecord record(const std::string& task, const std::string& alg, int64_t demos, int64_t rep,
                 const std::vector<double>& means) {
  RunRecord r;
  r.task = task;
  r.key = {alg, demos, rep};
  r.config_json = "{}";
  r.train_seconds = 10 + rep;
  r.command = "stablebc reproduce --only " + r.key.id();
  r.code = "0.4.0 test";
  for (size_t t = 0; t < means.size(); ++t) {
    const auto k = rep * 7 + static_cast<int64_t>(t) * 3 + demos + 2 * static_cast<int64_t>(alg.size());
    const double wobble = 0.05 * static_cast<double>(k % 5);
    r.tests[static_cast<int>(t) + 1] = {means[t] + wobble, 0.1, 10, std::vector<double>(10, means[t] + wobble), {}};
  }
  return r;
}

const Claim& claim(const std::string& id) {
  for (const auto& c : paper_claims())
    if (c.id == id) return c;
  throw std::runtime_error("no claim " + id);
}

// Intersection at 5 and 20 demos: Stable-BC `gain` below BC in each test
// (test 3 gets `gain3`), 6 repetitions; CCIL + Stable-BC equal to Stable-BC.
std::vector<RunRecord> intersection(double gain, double gain3, std::vector<int64_t> amounts = {5, 20}) {
  std::vector<RunRecord> v;
  for (auto d : amounts)
    for (int64_t rep = 0; rep < 6; ++rep) {
      const double noise = 0.3 * static_cast<double>((rep * 5 + d) % 3);
      v.push_back(record("intersection", "bc", d, rep, {-9 + noise, -11 + noise, -8 + noise}));
      v.push_back(record("intersection", "stable_bc", d, rep, {-9 - gain + noise, -11 - gain + noise, -8 - gain3 + noise}));
      v.push_back(record("intersection", "ccil_stable_bc", d, rep,
                         {-9 - gain + noise + 0.01 * static_cast<double>(rep % 2 ? 1 : -1), -11 - gain + noise,
                          -8 - gain3 + noise + 0.02 * static_cast<double>(rep % 3 - 1)}));
    }
  return v;
}

// The arm's stable-share hypothesis reads the stability survey: it holds at
// an amount when the mean share and every repetition's reach the threshold.
TEST(Claims, StableShareIsCheckedOnTheStabilitySurvey) {
  const auto task = tasks::make_task("arm");
  const auto& c = claim("arm-a1-stable");
  std::vector<StabilityRow> rows;
  for (int64_t d : {5, 10, 20, 50, 100})
    for (int64_t rep = 0; rep < 3; ++rep) {
      StabilityRow r;
      r.key = {"stable_bc", d, rep};
      r.rows = 400;
      r.stable_fraction = d == 10 && rep == 2 ? 0.985 : 0.995;  // one repetition short at 10
      rows.push_back(r);
    }
  const auto check = check_claim(c, *task, {}, stability_share_cells(rows));
  EXPECT_EQ(check.parts, 5);
  EXPECT_EQ(check.held, 4);
  EXPECT_EQ(check.outcome, Verdict::kPartly) << check.verdict;
  EXPECT_NE(check.measured.find("least 98.50%"), std::string::npos) << check.measured;
  // Without a survey: not run, and the message says how to make one.
  const auto none = check_claim(c, *task, {});
  EXPECT_EQ(none.outcome, Verdict::kNotRun);
  EXPECT_NE(none.measured.find("inspect --results"), std::string::npos) << none.measured;
  // Every share below the threshold: does not hold.
  for (auto& r : rows) r.stable_fraction = 0.5;
  EXPECT_EQ(check_claim(c, *task, {}, stability_share_cells(rows)).outcome, Verdict::kFails);
}

TEST(Claims, BetterHoldsWhenEveryPairedTestFavoursTheAlgorithm) {
  const auto task = tasks::make_task("intersection");
  const auto c = check_claim(claim("intersection-bc-5"), *task, by_cell(intersection(2, 2)));
  EXPECT_EQ(c.verdict, "holds");
  EXPECT_EQ(c.parts, 3);
  EXPECT_EQ(c.held, 3);
  EXPECT_TRUE(c.short_amounts.empty());
  EXPECT_NE(c.measured.find("5 demonstrations, test 1: Stable-BC"), std::string::npos) << c.measured;
  EXPECT_NE(c.measured.find("t(5)"), std::string::npos) << c.measured;
}

TEST(Claims, PartlyAndReversedAreSaid) {
  const auto task = tasks::make_task("intersection");
  const auto part = check_claim(claim("intersection-bc-5"), *task, by_cell(intersection(2, 0)));
  EXPECT_EQ(part.verdict, "holds in part (2 of 3)");
  EXPECT_EQ(part.short_amounts, std::vector<int64_t>({5}));
  const auto reversed = check_claim(claim("intersection-bc-5"), *task, by_cell(intersection(-2, -2)));
  EXPECT_EQ(reversed.verdict, "does not hold; the opposite is significant in 3 of 3");
  EXPECT_EQ(reversed.opposite, 3);
  // Right direction, but too small for the noise: not shown, which is not "does not hold".
  const auto small = check_claim(claim("intersection-bc-5"), *task, by_cell(intersection(0.05, 0.05)));
  EXPECT_EQ(small.verdict, "not shown (no test reaches p < 0.05; the claimed direction in 3 of 3)") << small.measured;
  // Over every amount: 6 parts, so the evidence is summarised with the failures named.
  const auto all = check_claim(claim("intersection-bc"), *task, by_cell(intersection(2, 0)));
  EXPECT_EQ(all.verdict, "holds in part (4 of 6)");
  EXPECT_EQ(all.short_amounts, std::vector<int64_t>({5, 20}));  // test 3 at each amount
  EXPECT_NE(all.measured.find("4 of 6 parts (amount, test) hold; not holding: 5 demonstrations, test 3"),
            std::string::npos)
      << all.measured;
}

TEST(Claims, AClaimWithoutItsRunsIsNotRun) {
  const auto task = tasks::make_task("intersection");
  const auto c = check_claim(claim("intersection-bc-5"), *task, by_cell(intersection(2, 2, {20})));
  EXPECT_EQ(c.verdict, "not run");
  EXPECT_EQ(c.measured, "no runs at 5");
  // CCIL has no runs at all here.
  EXPECT_EQ(check_claim(claim("intersection-ccil"), *task, by_cell(intersection(2, 2))).verdict, "not run");
}

TEST(Claims, NoDifferenceHoldsForEqualAlgorithmsOnly) {
  const auto task = tasks::make_task("intersection");
  const auto same = check_claim(claim("intersection-ccil-stable-bc"), *task, by_cell(intersection(2, 2)));
  EXPECT_EQ(same.verdict, "holds where run (2, 10, 50, 100, 200, 500 not run)") << same.measured;
  EXPECT_EQ(same.parts, 6);
  auto records = intersection(2, 2);
  for (auto& r : records)
    if (r.key.algorithm == "ccil_stable_bc") r.tests[2].mean += 1.5;
  const auto differ = check_claim(claim("intersection-ccil-stable-bc"), *task, by_cell(records));
  EXPECT_EQ(differ.verdict, "holds in part (4 of 6)") << differ.measured;
}

// Air hockey, 10 players at 15/60/120 s: Stable-BC more hits, the ANOVA's F
// matching a direct computation.
std::vector<RunRecord> air_hockey(std::vector<int64_t> amounts) {
  std::vector<RunRecord> v;
  for (size_t j = 0; j < amounts.size(); ++j)
    for (int64_t rep = 0; rep < 10; ++rep) {
      const double player = 0.2 * static_cast<double>(rep % 4), more = 0.3 * static_cast<double>(j);
      v.push_back(record("air_hockey", "bc", amounts[j], rep, {1 + player + more, 30 - player, 1}));
      v.push_back(record("air_hockey", "stable_bc", amounts[j], rep, {1.6 + player + more, 22 - player, 1}));
    }
  return v;
}

TEST(Claims, PValuesJustBelowTheThresholdDoNotPrintAsIt) {
  EXPECT_EQ(format_p(0.0499), "p = 0.0499");
  EXPECT_EQ(format_p(0.051), "p = 0.051");
  EXPECT_EQ(format_p(0.012), "p = 0.012");
  EXPECT_EQ(format_p(0.00001), "p < 0.0001");
}

TEST(Claims, TheAnovaClaimsUseThePapersDesign) {
  const auto task = tasks::make_task("air_hockey");
  const auto records = air_hockey({15, 60, 120});
  const auto cells = by_cell(records);
  const auto c = check_claim(claim("air-hockey-hits-algorithm"), *task, cells);
  EXPECT_EQ(c.verdict, "holds") << c.measured;
  // The same F from the ANOVA itself: y[player][algorithm][amount].
  std::vector<std::vector<std::vector<double>>> y(10, std::vector<std::vector<double>>(2));
  for (const auto& r : records) y[r.key.rep][r.key.algorithm == "bc" ? 0 : 1].push_back(r.tests.at(1).mean);
  const auto direct = stats::rm_anova_two_way(y);
  EXPECT_NE(c.measured.find(fmt::format("F(1, 9) = {:.2f}", direct.a.f)), std::string::npos) << c.measured;
  EXPECT_EQ(check_claim(claim("air-hockey-hits-data"), *task, cells).verdict, "holds");
  EXPECT_EQ(check_claim(claim("air-hockey-changes-post-hoc"), *task, cells).verdict, "holds");
  EXPECT_EQ(check_claim(claim("air-hockey-changes-1200"), *task, cells).verdict, "not run");
  // Two of the three amounts: checked on those, and said so.
  const auto two = check_claim(claim("air-hockey-hits-post-hoc"), *task, by_cell(air_hockey({15, 60})));
  EXPECT_EQ(two.verdict, "holds where run (120 not run)");
}

// A claim "at every amount" holds only where run until the paper's grid has
// runs at each of its amounts (the visual task's 100, 250, 500, 1000 points).
TEST(Claims, EveryAmountMeansThePapersAmounts) {
  const auto task = tasks::make_task("visual");
  std::vector<RunRecord> v;
  auto add = [&](int64_t points) {
    for (int64_t rep = 0; rep < 5; ++rep) {
      v.push_back(record("visual", "bc", points, rep, {8.0}));
      v.push_back(record("visual", "stable_bc", points, rep, {7.0}));
    }
  };
  add(100);
  EXPECT_EQ(check_claim(claim("visual-bc"), *task, by_cell(v)).verdict, "holds where run (250, 500, 1000 not run)");
  for (int64_t points : {250, 500, 1000}) add(points);
  EXPECT_EQ(check_claim(claim("visual-bc"), *task, by_cell(v)).verdict, "holds");
}

TEST(Claims, ImprovesComparesTheSmallestAndLargestAmounts) {
  const auto task = tasks::make_task("quadrotor");
  std::vector<RunRecord> v;
  for (int64_t rep = 0; rep < 5; ++rep)
    for (const char* alg : {"bc", "dart", "stable_bc"}) {
      v.push_back(record("quadrotor", alg, 5, rep, {0.3}));
      v.push_back(record("quadrotor", alg, 10, rep, {0.6}));
    }
  EXPECT_EQ(check_claim(claim("quadrotor-improves"), *task, by_cell(v)).verdict,
            "holds where run (20, 40, 60, 100 not run)");
  for (auto& r : v)
    if (r.key.algorithm == "dart" && r.key.amount == 10) r.tests[1].mean = 0.2;
  EXPECT_EQ(check_claim(claim("quadrotor-improves"), *task, by_cell(v)).verdict,
            "holds in part (2 of 3); the opposite is significant in 1 of 3");
}

// A task folder with the profiles' settings (`epochs` 0), or others.
void write_folder(const std::string& dir, const std::string& task, const std::vector<RunRecord>& records,
                  int epochs = 0) {
  fs::create_directories(dir);
  stablebc::testing::write_file(dir + "/experiment.json",
                                fmt::format("{{\"task\": \"{}\", \"seed\": 0, \"rollouts\": {}, \"epochs\": {}}}\n",
                                            task, tasks::make_task(task)->default_rollouts(), epochs));
  GridSettings grid;  // the marker's, as reproduce would read it
  apply_reproduce_settings(grid, read_text_file(dir + "/experiment.json"), "experiment.json");
  for (auto r : records) {  // each made by the command and seeds of that grid
    r.command = run_command(task, grid, r.key);
    r.train_seed = train_seed(grid.seed, r.key.rep);
    r.eval_seed = eval_seed(grid.seed, r.key.rep);
    fs::create_directories(dir + "/runs/" + r.key.algorithm);
    save_record(r, dir + "/runs/" + r.key.id() + ".json");
  }
}

std::string read(const std::string& path) { return read_text_file(path); }

TEST(PaperReport, FromRecordsAloneAndTheSameTwice) {
  TempDir dir;
  write_folder(dir.file("air_hockey"), "air_hockey", air_hockey({15, 60}));
  write_folder(dir.file("intersection"), "intersection", intersection(2, 2));
  stablebc::testing::write_file(dir.file("intersection/runs/bc/notes.json"), "not a record");
  std::ostringstream log;
  ReportOptions o{dir.path(), std::string(STABLEBC_SOURCE_DIR) + "/datasets/reference"};
  const auto r = write_report(o, log);
  EXPECT_EQ(r.tasks, 2u);
  EXPECT_EQ(r.records, 36u + 40u);
  const auto md = read(r.markdown_path), html = read(r.html_path);
  // Intersection comes first (the paper's order), then air hockey.
  EXPECT_LT(md.find("## intersection"), md.find("## air_hockey"));
  EXPECT_NE(md.find("| intersection | Stable-BC has a lower total cost than BC in all three test conditions with 5 "
                    "demonstrations |"),
            std::string::npos);
  EXPECT_NE(md.find("| holds |"), std::string::npos);
  EXPECT_NE(md.find("- profiles covered: quick 18/24, paper 36/320"), std::string::npos) << md;
  // Progress over the whole profile, and the claims of a task not started yet, not run.
  EXPECT_NE(md.find("- profile paper: 76 of 660 runs recorded (intersection 36/320, quadrotor 0/180, visual 0/80, "
                    "air_hockey 40/80)"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| quadrotor | Model-based Stable-BC has a higher success rate than BC"), std::string::npos);
  EXPECT_NE(md.find("| no results folder for this task yet | not run |"), std::string::npos);
  EXPECT_EQ(r.claims, paper_claims().size());
  EXPECT_NE(md.find("### Against the published curve"), std::string::npos);
  EXPECT_NE(md.find("| Stable-BC | 1 | 5 | -12.80 |"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir.file("figures/intersection.png")));
  EXPECT_NE(html.find("data:image/png;base64,iVBORw0KGgo"), std::string::npos);  // the PNG signature
  EXPECT_NE(html.find("<td class=\"holds\">holds</td>"), std::string::npos);

  write_report(o, log);
  EXPECT_EQ(read(r.markdown_path), md);
  EXPECT_EQ(read(r.html_path), html);

  // One task's folder on its own.
  const auto one = write_report({dir.file("intersection"), ""}, log);
  EXPECT_EQ(one.tasks, 1u);
  EXPECT_EQ(one.markdown_path, dir.file("intersection") + "/report.md");
  const auto one_md = read(one.markdown_path);
  EXPECT_EQ(one_md.find("## Progress"), std::string::npos);
  EXPECT_EQ(one_md.find("| air_hockey |"), std::string::npos);
}

// A claim that falls short at some amounts is shown with the stability
// survey's numbers of its two algorithms there; without a survey, no such section.
TEST(PaperReport, ShortClaimsAreShownBesideTheStabilitySurvey) {
  TempDir dir;
  write_folder(dir.file("intersection"), "intersection", intersection(2, 0));
  std::ostringstream log;
  const auto plain = write_report({dir.path(), ""}, log);
  EXPECT_EQ(read(plain.markdown_path).find("falls short"), std::string::npos);
  std::vector<StabilityRow> survey;
  for (int64_t rep = 0; rep < 6; ++rep) {
    survey.push_back({{"bc", 5, rep}, 0, 40, rep % 2 ? 0.5 : 0.7, 0.5, -0.1, 0, 0});
    survey.push_back({{"stable_bc", 5, rep}, 0, 40, 1.0, 1.0, -0.05, 0, 0});
  }
  write_stability_csv(dir.file("intersection/stability.csv"), survey);
  const auto md = read(write_report({dir.path(), ""}, log).markdown_path);
  EXPECT_NE(md.find("### Where a claim falls short, beside the stability survey"), std::string::npos) << md;
  EXPECT_NE(md.find("(holds in part (4 of 6)): at 5: Stable-BC 100.0% stable rows, median max Re eig(A1) -0.050 vs "
                    "BC 60.0% stable rows, median max Re eig(A1) -0.100; 20: Stable-BC not surveyed vs BC not surveyed"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("### intersection: local stability at the expert's states"), std::string::npos);
}

// Records of a folder made with other settings than the profiles' are no
// runs of a profile, however their keys match.
TEST(PaperReport, AFolderWithOtherSettingsCountsForNoProfile) {
  TempDir dir;
  write_folder(dir.file("intersection"), "intersection", intersection(2, 2), /*epochs=*/3);
  std::ostringstream log;
  const auto md = read(write_report({dir.path(), ""}, log).markdown_path);
  EXPECT_NE(md.find("- profile paper: 0 of 660 runs recorded (intersection 0/320 (its folder has other settings), "),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("- profiles covered: quick 0/24, paper 0/320 (this folder's settings are not the profiles': "
                    "epochs 3)"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| holds |"), std::string::npos);  // its claims are still checked
}

TEST(PaperReport, BadFoldersAreNamed) {
  TempDir dir;
  std::ostringstream log;
  EXPECT_THROW_WITH(write_report({dir.file("nowhere"), ""}, log), InputError, "nowhere", "no such folder");
  EXPECT_THROW_WITH(write_report({dir.path(), ""}, log), InputError, "no results here");
  fs::create_directories(dir.file("x"));
  stablebc::testing::write_file(dir.file("x/experiment.json"), "{\"task\": \"juggling\"}");
  EXPECT_THROW_WITH(write_report({dir.path(), ""}, log), InputError, "x/experiment.json", "juggling");
  stablebc::testing::write_file(dir.file("x/experiment.json"), "{not json");
  EXPECT_THROW_WITH(write_report({dir.path(), ""}, log), InputError, "x/experiment.json");
  write_folder(dir.file("x"), "intersection", intersection(2, 2, {5}));
  stablebc::testing::write_file(dir.file("x/runs/bc/demos05_rep0.json"), "{}");
  EXPECT_THROW_WITH(write_report({dir.path(), ""}, log), InputError, "demos05_rep0.json", "not a run record's name");
  fs::remove(dir.file("x/runs/bc/demos05_rep0.json"));
  stablebc::testing::write_file(dir.file("x/runs/bc/demos5_rep0.json"), "{}");
  EXPECT_THROW_WITH(write_report({dir.path(), ""}, log), InputError, "demos5_rep0.json");
  // Two folders of one task would overwrite each other's figure.
  write_folder(dir.file("y"), "intersection", intersection(2, 2, {5}));
  fs::remove_all(dir.file("x"));
  write_folder(dir.file("x"), "intersection", intersection(2, 2, {5}));
  EXPECT_THROW_WITH(write_report({dir.path(), ""}, log), InputError, "both hold results of task 'intersection'");
}

}  // namespace
}  // namespace stablebc::experiments
