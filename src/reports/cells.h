#pragma once
/// \file
/// The run records of an experiment as cells (algorithm, data amount, test)
/// of per-repetition scores, and the paired comparisons the reports make on
/// them: a paired t-test between two algorithms over the repetitions both
/// have, and the repeated-measures ANOVA over data amounts with the
/// repetitions as subjects.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "stablebc/runner/run_record.h"
#include "stablebc/stats/rm_anova.h"
#include "stablebc/stats/summary.h"

namespace stablebc::experiments {

/// (algorithm, demos, test) -> repetition -> the run's mean score.
using Cells = std::map<std::tuple<std::string, int64_t, int>, std::map<int64_t, double>>;

Cells by_cell(const std::vector<RunRecord>& records);

/// The scores of one cell in repetition order; empty if the cell has none.
std::vector<double> cell_values(const Cells& cells, const std::string& algorithm, int64_t demos, int test);

/// Paired t-test of `algorithm` against `baseline` at (demos, test) over the
/// repetitions both have; nullopt when fewer than 2 are shared.
struct PairedComparison {
  stats::TTest test;
  std::vector<double> a, b;  ///< the paired scores
};
std::optional<PairedComparison> compare_paired(const Cells& cells, const std::string& algorithm,
                                               const std::string& baseline, int64_t demos, int test);

/// The two-way repeated-measures ANOVA (algorithms x amounts, repetitions as
/// subjects) on the repetitions complete in every cell; nullopt when fewer
/// than 2 are.
struct Anova {
  stats::RmAnova2 result;
  size_t subjects = 0;
  std::vector<double> algorithm_means;  ///< per algorithm, over the subjects and amounts tested
};
std::optional<Anova> anova_over_amounts(const Cells& cells, const std::vector<std::string>& algorithms,
                                        const std::vector<int64_t>& amounts, int test);

}  // namespace stablebc::experiments
