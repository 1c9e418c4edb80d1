#pragma once
/// \file
/// The paper's claims as data, and how each is checked against run records:
/// a claim names the algorithms, tests and data amounts it speaks of and the
/// kind of evidence that decides it (paired t-tests over repetitions, or the
/// repeated-measures ANOVA the paper ran for air hockey). A check says what
/// was measured (mean +- SEM, the statistic, p) and whether the claim holds.
#include <cstdint>
#include <string>
#include <vector>

#include "stablebc/reports/cells.h"
#include "stablebc/tasks/task.h"

namespace stablebc::experiments {

struct Claim {
  enum class Kind {
    /// `algorithm` scores better than `baseline` (paired t-test, two-sided
    /// p < 0.05) at each amount and test.
    kBetter,
    /// No paired t-test between `algorithm` and `baseline` reaches p < 0.05.
    kNoDifference,
    /// Repeated-measures ANOVA over `amounts` (repetitions = subjects): the
    /// algorithm's effect is significant and favours `algorithm`.
    kAlgorithmEffect,
    /// The same ANOVA: the data amount's effect is significant.
    kAmountEffect,
    /// Every one of `algorithms` scores better at the largest amount than at
    /// the smallest (paired over repetitions, p < 0.05).
    kImproves,
    /// `algorithm`'s A1 is stable at a share of at least `threshold` of the
    /// expert's states (the stability survey, studies/stability_survey.h): at
    /// each amount, the mean over repetitions and every repetition's share.
    kStableShare,
  };
  std::string task;
  std::string id;         ///< e.g. "intersection-bc-5"
  std::string statement;  ///< the claim, in words
  std::string paper;      ///< what the paper reports for it
  Kind kind = Kind::kBetter;
  std::string algorithm, baseline;     ///< kBetter, kNoDifference, the ANOVAs
  std::vector<std::string> algorithms; ///< kImproves
  std::vector<int> tests;
  /// The data amounts the claim speaks of; empty: every amount the records
  /// have (for the ANOVAs: every amount that uses one subject per run), and
  /// those of the paper profile's grid that have none count as not run.
  std::vector<int64_t> amounts;
  double threshold = 0;  ///< kStableShare: the least share of stable states
};

/// A claim's test id for the stable share of the stability survey's cells.
constexpr int kStableShareTest = 0;

/// Every claim of the paper this project checks, in the paper's order,
/// followed by the hypotheses of the project's own tasks beyond the paper
/// (the arm's, fixed before its grid ran).
const std::vector<Claim>& paper_claims();

enum class Verdict {
  kHolds,          ///< every part significant in the claimed direction
  kHoldsWhereRun,  ///< so, but some amounts the claim names have no runs
  kPartly,         ///< some parts do
  kNotShown,       ///< no part significant either way
  kFails,          ///< the opposite significant (for "do not differ": every part differs)
  kNotRun,         ///< nothing to test
};

struct ClaimCheck {
  Verdict outcome = Verdict::kNotRun;
  /// "holds", "holds in part (k of n)", "not shown (...)" (no part
  /// significant either way), "does not hold" (for a difference: the
  /// opposite is significant), or "not run"; a significant opposite is named.
  std::string verdict;
  std::string measured;        ///< the evidence, one line
  int parts = 0, held = 0;     ///< (amount, test) parts checked and those that hold
  int opposite = 0;            ///< parts significant in the other direction
  int direction = 0;           ///< parts whose means lie in the claimed direction
  std::vector<int64_t> missing;  ///< amounts the claim names that have no runs
  std::vector<int64_t> short_amounts;  ///< paired claims: amounts with a part that does not hold
};

/// Checks `claim` on the cells of its task's records; a kStableShare claim on
/// `stability`, the survey's shares as cells of test kStableShareTest
/// (reports/stability_table.h: stability_share_cells).
ClaimCheck check_claim(const Claim& claim, const tasks::Task& task, const Cells& cells, const Cells& stability = {});

/// "p = 0.012", "p < 0.0001".
std::string format_p(double p);

}  // namespace stablebc::experiments
