#pragma once
/// \file
/// The stability survey's file, `<task folder>/stability.csv`: for every
/// recorded run whose policy was there, how locally stable the policy is on
/// the expert's demonstrations of its (amount, repetition) (see
/// studies/stability_survey.h, which makes it). The report reads it and
/// draws its table from this file alone, so it needs no policy file.
///
///     algorithm,demos,rep,final_loss,rows,stable_fraction,discrete_stable_fraction,
///     max_real_eig_median,max_real_eig_p90,a2_norm_median
///
/// `final_loss` is the run record's: a row whose run was trained again (another
/// final loss) is stale and made again.
#include <cstdint>
#include <string>
#include <vector>

#include "stablebc/reports/cells.h"
#include "stablebc/runner/run_record.h"

namespace stablebc::tasks {
class Task;
}

namespace stablebc::experiments {

struct StabilityRow {
  RunKey key;
  double final_loss = 0;
  int64_t rows = 0;
  double stable_fraction = 0;           ///< rows with every Re eig(A1) < 0
  double discrete_stable_fraction = 0;  ///< rows with every |eig(I + dt A1)| < 1
  double max_real_eig_median = 0, max_real_eig_p90 = 0;  ///< of max Re eig(A1) over rows
  double a2_norm_median = 0;            ///< of ||A2||_F over rows
};

/// Sorted by algorithm, amount, repetition.
void write_stability_csv(const std::string& path, std::vector<StabilityRow> rows);
/// InputError naming the file and line (and column) for a wrong header, a
/// wrong number of columns, a value that is not a finite number, an amount,
/// repetition or row count that is not a whole number, a fraction outside
/// [0, 1], or a second row of one run.
std::vector<StabilityRow> read_stability_csv(const std::string& path);

/// The stable shares as cells: (algorithm, amount, kStableShareTest) ->
/// repetition -> stable_fraction, for the claims (reports/claims.h).
Cells stability_share_cells(const std::vector<StabilityRow>& rows);

/// The rows that still describe a recorded run: its record is there with the
/// same final loss. `left_out` (may be null) gets how many are not.
std::vector<StabilityRow> current_rows(const std::vector<StabilityRow>& rows, const std::vector<RunRecord>& records,
                                       size_t* left_out);

/// Mean and SEM over repetitions of the stable-row share (in percent), of
/// the median max Re eig(A1) and of the median ||A2||_F, per algorithm and
/// amount; the task's algorithms in its order, rows of other algorithms
/// left out.
struct StabilityCell {
  std::string algorithm;
  int64_t demos = 0;
  size_t runs = 0;
  double share = 0, share_sem = 0, median = 0, median_sem = 0;
  double a2 = 0, a2_sem = 0;  ///< 0 where the state has no environment part y
};
std::vector<StabilityCell> stability_cells(const tasks::Task& task, const std::vector<StabilityRow>& rows);

/// A markdown section: per algorithm and amount, the mean +- SEM over
/// repetitions of the stable-row share, of the median max Re eig(A1) and,
/// where some policy depends on y, of the median ||A2||_F = ||dpi/dy||;
/// `figure` (a path relative to the page; may be empty) is shown above the table.
std::string stability_markdown(const tasks::Task& task, const std::vector<StabilityRow>& rows,
                               const std::string& figure = "");

/// The same as a figure: both quantities against the data amount, mean and
/// SEM band per algorithm, in the summary figure's colours. Nothing without rows.
void plot_stability(const tasks::Task& task, const std::vector<StabilityRow>& rows, const std::string& png_path);

}  // namespace stablebc::experiments
