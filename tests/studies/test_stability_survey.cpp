#include <gtest/gtest.h>
#include <torch/torch.h>

#include <filesystem>
#include <sstream>

#include "stablebc/common/atomic_file.h"
#include "stablebc/common/error.h"
#include "stablebc/datasets/csv_format.h"
#include "stablebc/dynamics/dynamics.h"
#include "stablebc/reports/paper_report.h"
#include "stablebc/runner/reproduce.h"
#include "stablebc/runner/run_record.h"
#include "stablebc/studies/stability_survey.h"
#include "stablebc/reports/stability_table.h"
#include "stablebc/models/torchscript_export.h"
#include "stablebc/tasks/intersection_task.h"
#include "stablebc/training/stability_report.h"
#include "tests/support/small_grid.h"
#include "tests/support/test_support.h"

namespace stablebc::experiments {
namespace {

using stablebc::testing::TempDir;
using stablebc::testing::write_file;
namespace fs = std::filesystem;

const char* kHeader =
    "algorithm,demos,rep,final_loss,rows,stable_fraction,discrete_stable_fraction,max_real_eig_median,"
    "max_real_eig_p90,a2_norm_median\n";

TEST(StabilityTable, RoundTripsSortedRows) {
  TempDir dir;
  StabilityRow a{{"stable_bc", 5, 1}, 0.125, 40, 1.0, 0.975, -0.0625, -0.01, 0.2};
  StabilityRow b{{"bc", 5, 0}, 0.5, 40, 0.55, 0.5, -0.1, 0.03, 0.6};
  write_stability_csv(dir.file("s.csv"), {a, b});
  const auto rows = read_stability_csv(dir.file("s.csv"));
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].key.id(), "bc/demos5_rep0");  // sorted by algorithm first
  EXPECT_EQ(rows[1].key.id(), "stable_bc/demos5_rep1");
  EXPECT_EQ(rows[1].final_loss, 0.125);
  EXPECT_EQ(rows[1].rows, 40);
  EXPECT_EQ(rows[1].discrete_stable_fraction, 0.975);
  EXPECT_EQ(rows[1].max_real_eig_p90, -0.01);
  EXPECT_EQ(rows[0].a2_norm_median, 0.6);
}

TEST(StabilityTable, BadFilesNameTheFileAndLine) {
  TempDir dir;
  const auto f = dir.file("s.csv");
  EXPECT_THROW_WITH(read_stability_csv(dir.file("missing.csv")), InputError, "missing.csv");
  write_file(f, "algorithm,demos\n");
  EXPECT_THROW_WITH(read_stability_csv(f), InputError, "s.csv", "header");
  write_file(f, std::string(kHeader) + "bc,5,0,0.1,40,0.5,0.5,-0.1,0.1\n");
  EXPECT_THROW_WITH(read_stability_csv(f), InputError, "s.csv:2", "expected 10 columns, found 9");
  write_file(f, std::string(kHeader) + "bc,5,0,0.1,40,0.5,0.5,-0.1,0.1,0.2\nbc,5,1,nan,40,0.5,0.5,-0.1,0.1,0.2\n");
  EXPECT_THROW_WITH(read_stability_csv(f), InputError, "s.csv:3: column 4", "'nan' is not finite");
  write_file(f, std::string(kHeader) + "bc,2.5,0,0.1,40,0.5,0.5,-0.1,0.1,0.2\n");
  EXPECT_THROW_WITH(read_stability_csv(f), InputError, "s.csv:2: column 2", "'2.5' is not an integer");
  write_file(f, std::string(kHeader) + "bc,5,0,0.1,40,0.5,0.5,-0.1,0.1,0.2\nbc,5,0,0.1,40,0.5,0.5,-0.1,0.1,0.2\n");
  EXPECT_THROW_WITH(read_stability_csv(f), InputError, "s.csv:3", "a second row for run bc/demos5_rep0");
  write_file(f, std::string(kHeader) + "bc,5,0,0.1,40,1.5,0.5,-0.1,0.1,0.2\n");
  EXPECT_THROW_WITH(read_stability_csv(f), InputError, "s.csv:2", "outside [0, 1]");
  write_file(f, std::string(kHeader) + "bc,0,0,0.1,40,0.5,0.5,-0.1,0.1,0.2\n");
  EXPECT_THROW_WITH(read_stability_csv(f), InputError, "s.csv:2", "demos > 0");
}

TEST(StabilityTable, WindowsLineEndsAndAByteOrderMarkRead) {
  TempDir dir;
  std::string text = "\xEF\xBB\xBF" + std::string(kHeader) + "bc,5,0,0.1,40,0.5,0.5,-0.1,0.1,0.2\n";
  for (size_t at = text.find('\n'); at != std::string::npos; at = text.find('\n', at + 2)) text.insert(at, "\r");
  write_file(dir.file("s.csv"), text);
  const auto rows = read_stability_csv(dir.file("s.csv"));
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].a2_norm_median, 0.2);
}

TEST(StabilityTable, OnlyRowsOfRecordedRunsWithTheirFinalLossAreCurrent) {
  RunRecord same, retrained;
  same.key = {"bc", 5, 0};
  same.final_loss = 0.25;
  retrained.key = {"bc", 5, 1};
  retrained.final_loss = 0.5;
  const std::vector<StabilityRow> rows = {{{"bc", 5, 0}, 0.25, 40, 0.5, 0.5, -0.1, 0, 0},
                                          {{"bc", 5, 1}, 0.75, 40, 0.5, 0.5, -0.1, 0, 0},
                                          {{"bc", 5, 2}, 0.25, 40, 0.5, 0.5, -0.1, 0, 0}};
  size_t left_out = 0;
  const auto current = current_rows(rows, {same, retrained}, &left_out);
  ASSERT_EQ(current.size(), 1u);
  EXPECT_EQ(current[0].key.id(), "bc/demos5_rep0");
  EXPECT_EQ(left_out, 2u);
}

// Two BC repetitions and one Stable-BC at 5 demonstrations, with these
// median norms of A2.
std::vector<StabilityRow> three_runs(double a2_bc0, double a2_bc1, double a2_stable) {
  return {{{"bc", 5, 0}, 0, 40, 0.5, 0.5, -0.1, 0, a2_bc0},
          {{"bc", 5, 1}, 0, 40, 0.7, 0.7, -0.3, 0, a2_bc1},
          {{"stable_bc", 5, 0}, 0, 40, 1.0, 1.0, -0.05, 0, a2_stable}};
}

TEST(StabilityTable, MarkdownAveragesOverRepetitions) {
  tasks::IntersectionTask task;
  const auto rows = three_runs(0, 0, 0);
  const auto md = stability_markdown(task, rows);
  // mean 60 %, SEM of (50, 70) = 10; median eig mean -0.2, SEM 0.1
  EXPECT_NE(md.find("| BC | 5 | 60.0 +- 10.0 | -0.200 +- 0.100 | 2 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| Stable-BC | 5 | 100.0 +- 0.0 | -0.050 +- 0.000 | 1 |"), std::string::npos) << md;
  EXPECT_EQ(stability_markdown(task, {}), "");
  EXPECT_EQ(md.find("norm of A2"), std::string::npos) << md;  // no policy depends on y here
}

TEST(StabilityTable, TheSensitivityToTheEnvironmentIsShownWhereThereIsOne) {
  tasks::IntersectionTask task;
  const auto rows = three_runs(0.02, 0.04, 0.01);
  const auto md = stability_markdown(task, rows);
  EXPECT_NE(md.find("| median max Re eig(A1) | median norm of A2 | runs |"), std::string::npos) << md;
  EXPECT_NE(md.find("| BC | 5 | 60.0 +- 10.0 | -0.200 +- 0.100 | 0.03 +- 0.01 | 2 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| Stable-BC | 5 | 100.0 +- 0.0 | -0.050 +- 0.000 | 0.01 +- 0 | 1 |"), std::string::npos) << md;
}

// A tiny reproduction, surveyed: each row is what inspecting the run's policy
// on its data gives; a second survey keeps every row; a retrained run (other
// final loss) is inspected again; a run without its policy is counted, not guessed.
TEST(StabilitySurvey, InspectsEveryRunOnItsRepetitionsBcDataAndKeepsWhatIsDone) {
  TempDir dir;
  const std::string out = dir.file("exp");
  tasks::IntersectionTask task;
  auto o = stablebc::testing::small_grid(out);
  o.rollouts = 2;
  std::ostringstream log;
  reproduce(task, o, log);

  const auto first = survey_stability(out, log);
  EXPECT_EQ(first.inspected, 4u);
  EXPECT_EQ(first.kept, 0u);
  const auto rows = read_stability_csv(out + "/stability.csv");
  ASSERT_EQ(rows.size(), 4u);
  const auto data = datasets::load_csv(out + "/data/demos2_rep1.csv", task.csv_options());
  models::ExportedPolicy policy(out + "/runs/stable_bc/demos2_rep1/policy.pt");
  const loss::PolicyFn fn = [&policy](const torch::Tensor& s) { return policy.forward(s); };
  const auto dyn = dynamics::make_dynamics(policy.info().dynamics, data.nx());
  const auto direct = training::stability_report(fn, *dyn, data, task.train_defaults().trainer.loss.eigen.dt);
  const auto& row = rows[3];
  ASSERT_EQ(row.key.id(), "stable_bc/demos2_rep1");
  EXPECT_EQ(row.rows, data.x.size(0));
  EXPECT_EQ(row.stable_fraction, direct.stable_fraction);
  EXPECT_EQ(row.max_real_eig_median, direct.max_real_eig.p50);
  EXPECT_EQ(row.a2_norm_median, direct.a2_norm.p50);
  EXPECT_EQ(row.final_loss, load_record(out + "/runs/stable_bc/demos2_rep1.json", "intersection",
                                        {"stable_bc", 2, 1}).final_loss);

  const auto bytes = read_text_file(out + "/stability.csv");
  const auto second = survey_stability(out, log);
  EXPECT_EQ(second.inspected, 0u);
  EXPECT_EQ(second.kept, 4u);
  EXPECT_EQ(read_text_file(out + "/stability.csv"), bytes);

  auto stale = rows;
  stale[0].final_loss += 1;  // bc/demos2_rep0 "retrained"
  stale[1].final_loss += 1;  // bc/demos2_rep1 retrained too, but its policy is gone
  write_stability_csv(out + "/stability.csv", stale);
  fs::remove(out + "/runs/bc/demos2_rep1/policy.pt");
  const auto third = survey_stability(out, log);
  EXPECT_EQ(third.inspected, 1u);
  EXPECT_EQ(third.kept, 2u);
  EXPECT_EQ(third.without_policy, 1u);
  const auto after = read_stability_csv(out + "/stability.csv");
  ASSERT_EQ(after.size(), 3u);  // the stale row of the policy that is gone is dropped
  EXPECT_EQ(after[0].final_loss, rows[0].final_loss);

  // The report shows the survey beside the records.
  write_report({out, ""}, log);
  const auto md = read_text_file(out + "/report.md");
  EXPECT_NE(md.find("### intersection: local stability at the expert's states"), std::string::npos);
  EXPECT_NE(md.find("(and 1 stability survey, stability.csv)"), std::string::npos);
  EXPECT_NE(md.find("](figures/intersection_stability.png)"), std::string::npos);
  EXPECT_TRUE(fs::exists(out + "/figures/intersection_stability.png"));
  EXPECT_EQ(md.find("left out"), std::string::npos);
  // A row the records no longer back is left out of the report, and counted.
  auto changed = after;
  changed[0].final_loss += 1;
  write_stability_csv(out + "/stability.csv", changed);
  write_report({out, ""}, log);
  EXPECT_NE(read_text_file(out + "/report.md").find("Rows of intersection/stability.csv left out: 1 "),
            std::string::npos);

  EXPECT_THROW_WITH(survey_stability(dir.file("nowhere"), log), InputError, "nowhere", "experiment.json");
}

}  // namespace
}  // namespace stablebc::experiments
