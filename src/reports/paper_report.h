#pragma once
/// \file
/// The paper as a whole, from run records (and stability surveys) alone: `stablebc report --from DIR`
/// reads every task folder of DIR (`DIR/<task>/experiment.json` and its
/// records; or DIR itself if it is one task's folder) and writes
/// DIR/report.md and DIR/report.html (one self-contained page) with the
/// claims table (reports/claims.h), per task the configuration, coverage
/// of each profile, code versions, CPU time, the summary table with its tests,
/// the figure (`DIR/figures/<task>.png`), the stability survey where the folder
/// has one (studies/stability_survey.h) and, where the paper published a
/// curve, how far the runs are from it. The same records give the same files.
#include <cstddef>
#include <iosfwd>
#include <string>

namespace stablebc::experiments {

struct ReportOptions {
  std::string from;           ///< the results folder
  std::string reference_dir;  ///< where the paper's published curves are; empty: none
};

struct ReportResult {
  std::string markdown_path, html_path;
  size_t tasks = 0, records = 0;
  size_t claims = 0, holding = 0, holding_where_run = 0, partly = 0, not_shown = 0, failing = 0, not_run = 0;
};

/// InputError naming the folder when it holds no results, or the file of a
/// bad record or marker.
ReportResult write_report(const ReportOptions& options, std::ostream& log);

}  // namespace stablebc::experiments
