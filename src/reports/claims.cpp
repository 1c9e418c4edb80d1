#include "stablebc/reports/claims.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "stablebc/algorithms/algorithm.h"
#include "stablebc/reports/markdown.h"
#include "stablebc/runner/profile.h"
#include "stablebc/stats/summary.h"

namespace stablebc::experiments {

const std::vector<Claim>& paper_claims() {
  using K = Claim::Kind;
  static const std::vector<Claim> claims = {
      {"intersection", "intersection-bc-5",
       "Stable-BC has a lower total cost than BC in all three test conditions with 5 demonstrations",
       "Fig. 3, top row: Stable-BC's curve below BC's in every test (no test statistic reported)", K::kBetter,
       "stable_bc", "bc", {}, {1, 2, 3}, {5}},
      {"intersection", "intersection-bc",
       "Stable-BC has a lower total cost than BC in every test condition at every number of demonstrations",
       "Sec. IV-A summary: \"across all testing environments ... Stable-BC outperforms BC\"", K::kBetter,
       "stable_bc", "bc", {}, {1, 2, 3}, {}},
      {"intersection", "intersection-ccil",
       "Stable-BC has a lower total cost than CCIL in every test condition at every number of demonstrations",
       "Sec. IV-A summary: Stable-BC outperforms CCIL", K::kBetter, "stable_bc", "ccil", {}, {1, 2, 3}, {}},
      {"intersection", "intersection-ccil-stable-bc",
       "CCIL + Stable-BC and Stable-BC do not differ (no paired test reaches p < 0.05)",
       "Sec. IV-A summary: \"the differences between Stable-BC and CCIL + Stable-BC are negligible\"",
       K::kNoDifference, "ccil_stable_bc", "stable_bc", {}, {1, 2, 3}, {}},
      {"quadrotor", "quadrotor-improves",
       "Every method's success rate is higher with the most demonstrations than with the fewest",
       "Sec. IV-B: \"for all methods the success rate increases when the robot is given more expert "
       "demonstrations\"",
       K::kImproves, "", "", {"bc", "dart", "stable_bc"}, {1}, {}},
      {"quadrotor", "quadrotor-bc",
       "Model-based Stable-BC has a higher success rate than BC with few demonstrations (5, 10, 20)",
       "Fig. 4: \"Stable-BC achieves a higher success rate with fewer demonstrations as compared to the "
       "baselines\" (no test statistic reported)",
       K::kBetter, "stable_bc", "bc", {}, {1}, {5, 10, 20}},
      {"quadrotor", "quadrotor-dart",
       "Model-based Stable-BC has a higher success rate than DART with few demonstrations (5, 10, 20)",
       "Fig. 4: Stable-BC \"converges to best-case performance more rapidly\" than DART", K::kBetter,
       "stable_bc", "dart", {}, {1}, {5, 10, 20}},
      {"visual", "visual-bc", "Stable-BC has a lower final-state error than BC at every number of data points",
       "Fig. 5: \"Stable-BC outperforms standard BC when given the same amount of training data\"", K::kBetter,
       "stable_bc", "bc", {}, {1}, {}},
      {"air_hockey", "air-hockey-hits-algorithm",
       "The learning algorithm has an effect on the number of hits, Stable-BC higher (ANOVA over 15, 60, 120 s)",
       "Sec. V: F(1, 9) = 19.03, p < 0.05", K::kAlgorithmEffect, "stable_bc", "bc", {}, {1}, {15, 60, 120}},
      {"air_hockey", "air-hockey-hits-data",
       "The amount of data has an effect on the number of hits (same ANOVA)", "Sec. V: F(2, 18) = 50.79, p < 0.05",
       K::kAmountEffect, "stable_bc", "bc", {}, {1}, {15, 60, 120}},
      {"air_hockey", "air-hockey-hits-post-hoc",
       "Stable-BC gets more consecutive hits than BC with 15, 60 and 120 s of data",
       "Sec. V: higher with 15, 60 and 120 s (p < 0.05)", K::kBetter, "stable_bc", "bc", {}, {1}, {15, 60, 120}},
      {"air_hockey", "air-hockey-hits-1200",
       "With all 1200 s of data the two do not differ in hits",
       "Sec. V: \"both BC and Stable-BC converged to similar performance when given 1200 seconds of data\"",
       K::kNoDifference, "stable_bc", "bc", {}, {1}, {1200}},
      {"air_hockey", "air-hockey-changes-algorithm",
       "The learning algorithm has an effect on direction changes per hit, Stable-BC lower (ANOVA over 15, 60, "
       "120 s)",
       "Sec. V: F(1, 9) = 59.65, p < 0.05", K::kAlgorithmEffect, "stable_bc", "bc", {}, {2}, {15, 60, 120}},
      {"air_hockey", "air-hockey-changes-data",
       "The amount of data has an effect on direction changes per hit (same ANOVA)",
       "Sec. V: F(2, 18) = 9.62, p < 0.05", K::kAmountEffect, "stable_bc", "bc", {}, {2}, {15, 60, 120}},
      {"air_hockey", "air-hockey-changes-post-hoc",
       "Stable-BC changes direction less often than BC with 15, 60 and 120 s of data",
       "Sec. V: fewer at every level (post hoc, p < 0.05)", K::kBetter, "stable_bc", "bc", {}, {2},
       {15, 60, 120}},
      {"air_hockey", "air-hockey-changes-1200", "Stable-BC changes direction less often than BC with 1200 s",
       "Sec. V: t(9) = 4.681, p < 0.05", K::kBetter, "stable_bc", "bc", {}, {2}, {1200}},
      // Beyond the paper: the arm task's hypotheses (issue 32), fixed before its grid ran.
      {"arm", "arm-bc-shifted",
       "Stable-BC has a higher success rate than BC with unseen starts, pushes and unseen goals (tests 2-4) at 5, "
       "10 and 20 demonstrations",
       "not in the paper: the project's hypothesis from Sec. III's claim for \"a robot arm reaching a goal\"",
       K::kBetter, "stable_bc", "bc", {}, {2, 3, 4}, {5, 10, 20}},
      {"arm", "arm-bc-100", "Stable-BC and BC do not differ as trained (test 1) with 100 demonstrations",
       "not in the paper: hypothesis (as the paper's air hockey with all its data)", K::kNoDifference, "stable_bc",
       "bc", {}, {1}, {100}},
      {"arm", "arm-a1-stable", "Stable-BC's A1 = dpi/dq is stable at at least 99% of the expert's states",
       "not in the paper: hypothesis (the paper's Sec. III aim, at an arm's 7 x 7 A1)", K::kStableShare,
       "stable_bc", "", {}, {kStableShareTest}, {}, 0.99},
      {"arm_acceleration", "arm-acceleration-push",
       "Model-based Stable-BC has a higher success rate than BC under pushes (test 3)",
       "not in the paper: hypothesis for the model-based form at A = 14 x 14", K::kBetter, "stable_bc", "bc", {},
       {3}, {}},
  };
  return claims;
}

std::string format_p(double p) {
  if (p < 0.0001) return "p < 0.0001";
  const auto shown = fmt::format("{:.2g}", p);
  // just below the threshold must not print as the threshold itself
  if (p < 0.05 && shown == "0.05") return fmt::format("p = {:.4f}", std::floor(p * 1e4) / 1e4);
  return "p = " + shown;
}

namespace {

std::string value(double x) { return std::fabs(x) < 1 ? fmt::format("{:.3f}", x) : fmt::format("{:.2f}", x); }

std::string label(const std::string& algorithm) { return algorithms::find_algorithm(algorithm).label; }

// Both figures to the precision the mean's size calls for: rates and
// small counts to 3 decimals, costs and counts above 1 to 2.
std::string mean_sem_of(const std::vector<double>& v) {
  const double m = stats::mean(v);
  return mean_sem(m, stats::sem(v), std::fabs(m) < 1 ? 3 : 2);
}

bool better(const tasks::Task& task, int test, double difference) {
  return task.test_lower_is_better(test) ? difference < 0 : difference > 0;
}

// The amounts a claim is checked at: those it names that have runs of all
// its algorithms (every such amount if it names none), and those missing.
std::pair<std::vector<int64_t>, std::vector<int64_t>> amounts_for(const Claim& claim, const tasks::Task& task,
                                                                  const Cells& cells) {
  std::vector<std::string> algs = claim.algorithms;
  if (!claim.algorithm.empty()) algs.push_back(claim.algorithm);
  if (!claim.baseline.empty()) algs.push_back(claim.baseline);
  const bool anova = claim.kind == Claim::Kind::kAlgorithmEffect || claim.kind == Claim::Kind::kAmountEffect;
  // The ANOVAs take the players as subjects: an amount pooled from several is not theirs.
  const auto excluded = [&](int64_t d) {
    return anova && task.subject_recordings() && task.subject_recordings()->subjects_for(d, 0).size() != 1;
  };
  std::set<int64_t> present;
  for (const auto& [cell, reps] : cells) {
    const auto d = std::get<1>(cell);
    const bool all = std::all_of(algs.begin(), algs.end(), [&](const std::string& a) {
      return std::any_of(claim.tests.begin(), claim.tests.end(),
                         [&](int t) { return cells.count({a, d, t}) > 0; });
    });
    if (all && !excluded(d)) present.insert(d);
  }
  if (claim.amounts.empty()) {
    // Every amount: those of the task's full grid without runs are missing (a
    // grid under way holds only "where run").
    std::vector<int64_t> missing;
    if (const auto* g = full_grid(task.name()))
      for (auto d : g->demos)
        if (!present.count(d) && !excluded(d)) missing.push_back(d);
    return {{present.begin(), present.end()}, missing};
  }
  std::vector<int64_t> used, missing;
  for (auto d : claim.amounts) (present.count(d) ? used : missing).push_back(d);
  return {used, missing};
}

void paired_parts(const Claim& claim, const tasks::Task& task, const Cells& cells,
                  const std::vector<int64_t>& amounts, ClaimCheck& check, std::vector<std::string>& lines,
                  std::vector<std::string>& failing) {
  const bool want_difference = claim.kind == Claim::Kind::kBetter;
  for (auto d : amounts)
    for (int t : claim.tests) {
      const auto c = compare_paired(cells, claim.algorithm, claim.baseline, d, t);
      if (!c) continue;
      const auto& r = c->test;
      const bool significant = r.p < 0.05;
      const bool favours = better(task, t, r.mean_diff);
      const bool holds = want_difference ? significant && favours : !significant;
      ++check.parts;
      if (holds) ++check.held;
      if (want_difference && significant && !favours) ++check.opposite;
      if (favours) ++check.direction;
      const auto line = fmt::format("{} {}, test {}: {} {} vs {} {}, t({:.0f}) = {:.2f}, {}", d, task.data_unit(), t,
                                    label(claim.algorithm), mean_sem_of(c->a), label(claim.baseline), mean_sem_of(c->b),
                                    r.df, r.t, format_p(r.p));
      lines.push_back(line);
      if (!holds) failing.push_back(line);
      if (!holds && (check.short_amounts.empty() || check.short_amounts.back() != d)) check.short_amounts.push_back(d);
    }
}

void anova_parts(const Claim& claim, const tasks::Task& task, const Cells& cells,
                 const std::vector<int64_t>& amounts, ClaimCheck& check, std::vector<std::string>& lines,
                 std::vector<std::string>& failing) {
  const bool algorithm_effect = claim.kind == Claim::Kind::kAlgorithmEffect;
  if (!algorithm_effect && amounts.size() < 2) return;
  for (int t : claim.tests) {
    const auto anova = anova_over_amounts(cells, {claim.baseline, claim.algorithm}, amounts, t);
    if (!anova) continue;
    const auto& f = algorithm_effect ? anova->result.a : anova->result.b;
    // the direction over the same subjects the F test used
    const double mean_baseline = anova->algorithm_means[0], mean_algorithm = anova->algorithm_means[1];
    ++check.parts;
    const bool favours = !algorithm_effect || better(task, t, mean_algorithm - mean_baseline);
    const bool holds = f.p < 0.05 && favours;
    if (holds) ++check.held;
    if (algorithm_effect && f.p < 0.05 && !favours) ++check.opposite;
    if (favours) ++check.direction;
    std::string line = fmt::format("test {}: F({:.0f}, {:.0f}) = {:.2f}, {} ({} subjects; {} {}); {} {} vs {} {}",
                                   t, f.df, f.error_df, f.f, format_p(f.p), anova->subjects, task.data_unit(),
                                   fmt::join(amounts, ", "), label(claim.algorithm), value(mean_algorithm),
                                   label(claim.baseline), value(mean_baseline));
    lines.push_back(line);
    if (!holds) failing.push_back(line);
  }
}

void improvement_parts(const Claim& claim, const tasks::Task& task, const Cells& cells,
                       const std::vector<int64_t>& amounts, ClaimCheck& check, std::vector<std::string>& lines,
                       std::vector<std::string>& failing) {
  if (amounts.size() < 2) return;
  const int64_t lo = amounts.front(), hi = amounts.back();
  for (const auto& alg : claim.algorithms)
    for (int t : claim.tests) {
      const auto ilo = cells.find({alg, lo, t}), ihi = cells.find({alg, hi, t});
      if (ilo == cells.end() || ihi == cells.end()) continue;
      std::vector<double> a, b;
      for (const auto& [rep, x] : ihi->second)
        if (ilo->second.count(rep)) a.push_back(x), b.push_back(ilo->second.at(rep));
      if (a.size() < 2) continue;
      const auto r = stats::paired_t_test(a, b);
      const bool favours = better(task, t, r.mean_diff), holds = r.p < 0.05 && favours;
      ++check.parts;
      if (holds) ++check.held;
      if (r.p < 0.05 && !favours) ++check.opposite;
      if (favours) ++check.direction;
      const auto line = fmt::format("{}: {} at {} vs {} at {} {}, t({:.0f}) = {:.2f}, {}", label(alg), mean_sem_of(a),
                                    hi, mean_sem_of(b), lo, task.data_unit(), r.df, r.t, format_p(r.p));
      lines.push_back(line);
      if (!holds) failing.push_back(line);
    }
}

void stable_share_parts(const Claim& claim, const Cells& cells, const std::vector<int64_t>& amounts,
                        ClaimCheck& check, std::vector<std::string>& lines, std::vector<std::string>& failing) {
  for (auto d : amounts) {
    const auto v = cell_values(cells, claim.algorithm, d, kStableShareTest);
    if (v.empty()) continue;
    const double least = *std::min_element(v.begin(), v.end()), m = stats::mean(v);
    const bool holds = m >= claim.threshold && least >= claim.threshold;
    ++check.parts;
    if (holds) ++check.held, ++check.direction;
    const auto line = fmt::format("{} at {}: {:.2f}% +- {:.2f}% of states stable, least {:.2f}% ({} runs)",
                                  label(claim.algorithm), d, 100 * m, 100 * stats::sem(v), 100 * least, v.size());
    lines.push_back(line);
    if (!holds) failing.push_back(line);
  }
}

}  // namespace

ClaimCheck check_claim(const Claim& claim, const tasks::Task& task, const Cells& records, const Cells& stability) {
  ClaimCheck check;
  const bool survey = claim.kind == Claim::Kind::kStableShare;
  const Cells& cells = survey ? stability : records;
  const auto [amounts, missing] = amounts_for(claim, task, cells);
  check.missing = missing;
  std::vector<std::string> lines, failing;
  switch (claim.kind) {
    case Claim::Kind::kBetter:
    case Claim::Kind::kNoDifference: paired_parts(claim, task, cells, amounts, check, lines, failing); break;
    case Claim::Kind::kAlgorithmEffect:
    case Claim::Kind::kAmountEffect: anova_parts(claim, task, cells, amounts, check, lines, failing); break;
    case Claim::Kind::kImproves: improvement_parts(claim, task, cells, amounts, check, lines, failing); break;
    case Claim::Kind::kStableShare: stable_share_parts(claim, cells, amounts, check, lines, failing); break;
  }
  if (check.parts == 0) {
    check.outcome = Verdict::kNotRun;
    check.verdict = "not run";
    if (survey && amounts.empty())
      check.measured = "no stability survey of its runs (`stablebc inspect --results` makes one)";
    else if (!missing.empty()) check.measured = fmt::format("no runs at {}", fmt::join(missing, ", "));
    else if (amounts.empty()) check.measured = "no runs of every algorithm it compares";
    else if (amounts.size() < 2 && (claim.kind == Claim::Kind::kAmountEffect || claim.kind == Claim::Kind::kImproves))
      check.measured = fmt::format("runs at one amount only ({})", fmt::join(amounts, ", "));
    else check.measured = "fewer than 2 repetitions shared by the runs it compares";
    return check;
  }
  const bool difference = claim.kind != Claim::Kind::kNoDifference;
  if (check.held == check.parts) {
    check.outcome = missing.empty() ? Verdict::kHolds : Verdict::kHoldsWhereRun;
    check.verdict = missing.empty() ? "holds" : fmt::format("holds where run ({} not run)", fmt::join(missing, ", "));
  } else if (check.held > 0) {
    check.outcome = Verdict::kPartly;
    check.verdict = fmt::format("holds in part ({} of {})", check.held, check.parts);
  } else if (difference && check.opposite == 0 && !survey) {
    check.outcome = Verdict::kNotShown;
    check.verdict = claim.kind == Claim::Kind::kAmountEffect
                        ? "not shown (no test reaches p < 0.05)"
                        : fmt::format("not shown (no test reaches p < 0.05; the claimed direction in {} of {})",
                                      check.direction, check.parts);
  } else {
    check.outcome = Verdict::kFails;
    check.verdict = "does not hold";
  }
  if (check.opposite > 0)
    check.verdict += fmt::format("; the opposite is significant in {} of {}", check.opposite, check.parts);

  // Up to three parts in full; beyond that a count and the parts that fail.
  std::string m;
  const auto& shown = lines.size() <= 3 ? lines : failing;
  if (lines.size() > 3)
    m = fmt::format("{} of {} parts (amount, test) hold", check.held, check.parts) +
        (failing.empty() ? "" : "; not holding: ");
  for (size_t i = 0; i < shown.size() && i < 4; ++i) m += (i ? "; " : "") + shown[i];
  if (lines.size() > 3 && failing.size() > 4) m += fmt::format("; and {} more", failing.size() - 4);
  if (!missing.empty()) m += fmt::format("; not run: {}", fmt::join(missing, ", "));
  check.measured = m;
  return check;
}

}  // namespace stablebc::experiments
