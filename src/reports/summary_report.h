#pragma once
/// \file
/// Tables and figures of an experiment from its run records: summary.csv
/// (alg,demos,test_case,mean,sem,n), summary.md (mean +- SEM, paired t-tests
/// against BC and, for tasks with subjects, the repeated-measures ANOVA), and
/// a PNG of each test's metric against the data amount.
#include <string>
#include <vector>

#include "stablebc/runner/reproduce.h"
#include "stablebc/runner/run_record.h"
#include "stablebc/tasks/task.h"

namespace stablebc::experiments {

struct SummaryRow {
  std::string algorithm;
  int64_t demos = 0;
  int test_case = 0;
  double mean = 0, sem = 0;
  int64_t n = 0;
};

/// Mean over repetitions of each run's mean score, with the SEM across repetitions.
std::vector<SummaryRow> summarize(const std::vector<RunRecord>& records);

std::string summary_csv(const std::vector<SummaryRow>& rows);
std::string summary_markdown(const tasks::Task& task, const std::vector<SummaryRow>& rows,
                             const std::vector<RunRecord>& records);

/// One point of a published curve.
struct PaperPoint {
  std::string method;
  int test_case = 0;
  double demos = 0, value = 0;
};
/// A CSV method,test_case,demos,cost ('#' comments, a header line allowed);
/// InputError naming the file and line of a field that is not a number.
std::vector<PaperPoint> read_paper_curve(const std::string& path);

/// Draws the figure; `paper_curve` (may be empty) is a CSV method,test_case,demos,cost
/// whose stable_bc rows are drawn as a dashed reference line.
/// The colour an algorithm is drawn in, by its place in the task's list of
/// algorithms, so that every figure of a task draws it alike.
const char* algorithm_colour(const tasks::Task& task, const std::string& algorithm);

void plot_summary(const tasks::Task& task, const std::vector<SummaryRow>& rows,
                  const std::string& paper_curve, const std::string& png_path);

/// A results folder's summary of `records`: summary.csv, summary.md (also
/// printed on `log`) and `figures/TASK_vs_demos.png`, with `paper_curve` (may
/// be empty) drawn dashed. A `note` (may be empty) goes under summary.md's
/// title, as a quoted paragraph.
void write_summary(const tasks::Task& task, const std::string& folder, const std::vector<RunRecord>& records,
                   const std::string& paper_curve, std::ostream& log, const std::string& note = "");

/// reproduce() and then the summary of its records (write_summary), as a
/// whole reproduction ends; one job of a job list, its job lists or its data
/// alone get none (the gathering run's). Where runs failed (or the caller's
/// on_run stopped the pool), the summary of the runs saved is written before
/// that is rethrown, saying in summary.md and the log how many of the grid's
/// runs it is missing.
std::vector<RunRecord> reproduce_and_summarise(const tasks::Task& task, ReproduceOptions options, std::ostream& log);

}  // namespace stablebc::experiments
