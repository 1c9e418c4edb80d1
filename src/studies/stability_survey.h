#pragma once
/// \file
/// Why the algorithms differ, measured where the expert was: every recorded
/// run of a results folder whose policy is still there
/// (`runs/<alg>/demos<D>_rep<R>/policy.pt`) is inspected
/// (training/stability_report.h) on the demonstrations its (amount,
/// repetition) drew for BC, so the algorithms of a repetition are judged on the
/// same states. The rows go to `<folder>/stability.csv`
/// (reports/stability_table.h), which the report reads; policies are not
/// committed, the survey is. Rows of unchanged runs are kept, so a second
/// survey only inspects what is new; the file is rewritten atomically as it
/// goes, so an interrupted survey keeps what it finished. A run's data file
/// that is missing is collected again, as `reproduce` would (the same seed
/// gives the same data); a run whose policy is missing is skipped.
#include <cstddef>
#include <iosfwd>
#include <string>

namespace stablebc::experiments {

struct SurveyResult {
  std::string csv_path;
  size_t inspected = 0;       ///< runs inspected now
  size_t kept = 0;            ///< rows kept from the file (same run, same final loss)
  size_t without_policy = 0;  ///< records whose policy file is not here
};

/// `folder` is one task's results folder (with experiment.json). InputError
/// naming the file for a missing marker, a bad record, a policy of other
/// dimensions than the task's data, or a bad stability.csv.
SurveyResult survey_stability(const std::string& folder, std::ostream& log);

}  // namespace stablebc::experiments
