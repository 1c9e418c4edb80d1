#include "stablebc/reports/summary_report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <ostream>
#include <set>
#include <sstream>
#include <tuple>

#include "stablebc/algorithms/algorithm.h"
#include "stablebc/common/atomic_file.h"
#include "stablebc/common/error.h"
#include "stablebc/datasets/csv_fields.h"
#include "stablebc/reports/cells.h"
#include "stablebc/runner/experiment_folder.h"
#include "stablebc/reports/markdown.h"
#include "stablebc/plot/gnuplot.h"
#include "stablebc/stats/rm_anova.h"
#include "stablebc/stats/summary.h"

namespace stablebc::experiments {
namespace {

// Algorithms in the order the task lists them, then any others.
std::vector<std::string> ordered_algorithms(const tasks::Task& task, const std::vector<SummaryRow>& rows) {
  std::vector<std::string> out;
  for (const auto& a : task.algorithms())
    if (std::any_of(rows.begin(), rows.end(), [&](const SummaryRow& r) { return r.algorithm == a; }))
      out.push_back(a);
  return out;
}

// The paper's repeated-measures ANOVA (algorithm x data amount, subjects as
// the repeated unit) of one pair of algorithms, over the amounts that use one
// subject each, for each test, on the repetitions complete in every cell.
std::string anova_markdown(const tasks::Task& task, const std::vector<std::string>& algs,
                           const std::set<int>& tests, const std::vector<int64_t>& amounts, const Cells& cells) {
  MarkdownTable rows({"test", "effect", "F", "p", "p < 0.05"});
  for (int t : tests) {
    const auto anova = anova_over_amounts(cells, algs, amounts, t);
    if (!anova) continue;
    const auto& r = anova->result;
    auto line = [&](const char* effect, const stats::FTest& f) {
      if (f.df <= 0) return;
      rows.row({fmt::format("{} ({})", t, task.test_metric(t)), effect,
                fmt::format("F({:.0f}, {:.0f}) = {:.2f}", f.df, f.error_df, f.f), fmt::format("{:.3g}", f.p),
                f.p < 0.05 ? "yes" : "no"});
    };
    line("algorithm", r.a);
    line("data amount", r.b);
    line("algorithm x data amount", r.ab);
  }
  if (rows.empty()) return "";
  std::string levels;
  for (int64_t d : amounts) levels += (levels.empty() ? "" : ", ") + std::to_string(d);
  return fmt::format("\n## Repeated-measures ANOVA: {} vs {} x {} in {{{}}} (repetitions = subjects)\n\n",
                     algs[1], algs[0], task.data_unit(), levels) +
         rows.str();
}

// One ANOVA per algorithm against the first algorithm it is compared with
// (the paper's two-level algorithm factor), for tasks whose repetitions are subjects.
std::string anovas_markdown(const tasks::Task& task, const std::vector<std::string>& present,
                            const std::set<int>& tests, const std::set<int64_t>& demos, const Cells& cells) {
  const auto* subjects = task.subject_recordings();
  if (!subjects) return "";
  std::vector<int64_t> amounts;
  for (int64_t d : demos)
    if (subjects->subjects_for(d, 0).size() == 1) amounts.push_back(d);
  if (amounts.empty()) return "";
  std::string s;
  for (const auto& a : present) {
    const auto& against = algorithms::find_algorithm(a).compared_with;
    if (!against.empty() && std::find(present.begin(), present.end(), against.front()) != present.end())
      s += anova_markdown(task, {against.front(), a}, tests, amounts, cells);
  }
  return s;
}

// The published curves, method -> test -> "demos value" lines.
std::map<std::string, std::map<int, std::string>> read_paper_curves(const std::string& path) {
  std::map<std::string, std::map<int, std::string>> paper;
  if (path.empty()) return paper;
  for (const auto& p : read_paper_curve(path)) paper[p.method][p.test_case] += fmt::format("{} {}\n", p.demos, p.value);
  return paper;
}

}  // namespace

std::vector<PaperPoint> read_paper_curve(const std::string& path) {
  std::vector<PaperPoint> points;
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open the paper curve");
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (datasets::trim(line).empty() || line[0] == '#' || line.rfind("method", 0) == 0) continue;
    const auto f = datasets::split_fields(line);
    if (f.size() != 4) throw_input_error(path, number, 0, "expected 4 fields (method,test_case,demos,cost)");
    points.push_back({f[0], static_cast<int>(datasets::parse_integer(path, number, 2, f[1])),
                      datasets::parse_number(path, number, 3, f[2]), datasets::parse_number(path, number, 4, f[3])});
  }
  return points;
}

namespace {

// The evaluations' further figures (a record's details), mean +- SEM over
// repetitions per algorithm, amount and test: what a success rate alone
// does not say (the arm's final distance, clearance and touches). Empty when
// no record has any (every record before 0.6).
std::string details_markdown(const std::vector<std::string>& algs, const std::vector<RunRecord>& records) {
  std::vector<std::string> names;  // in the order the evaluations give them
  // (algorithm, amount, test) -> name -> one value per repetition (NaN left out)
  std::map<std::tuple<std::string, int64_t, int>, std::map<std::string, std::vector<double>>> values;
  for (const auto& r : records)
    for (const auto& [test, m] : r.tests)
      for (const auto& [name, value] : m.details) {
        if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
        if (std::isfinite(value)) values[{r.key.algorithm, r.key.amount, test}][name].push_back(value);
      }
  if (names.empty()) return "";
  std::vector<std::string> header = {"algorithm", "demos", "test"};
  header.insert(header.end(), names.begin(), names.end());
  MarkdownTable table(header);
  for (const auto& a : algs)
    for (const auto& [cell, by_name] : values) {
      if (std::get<0>(cell) != a) continue;
      std::vector<std::string> row = {a, std::to_string(std::get<1>(cell)), std::to_string(std::get<2>(cell))};
      for (const auto& name : names) {
        const auto it = by_name.find(name);
        row.push_back(it == by_name.end() ? "-" : mean_sem_significant(stats::mean(it->second), stats::sem(it->second)));
      }
      table.row(row);
    }
  return "\n## Further figures of the evaluations (mean +- SEM over repetitions)\n\n" + table.str();
}

}  // namespace

std::vector<SummaryRow> summarize(const std::vector<RunRecord>& records) {
  std::vector<SummaryRow> rows;
  for (const auto& [cell, by_rep] : by_cell(records)) {
    std::vector<double> v;
    for (const auto& [rep, x] : by_rep) v.push_back(x);
    rows.push_back({std::get<0>(cell), std::get<1>(cell), std::get<2>(cell), stats::mean(v),
                    stats::sem(v), static_cast<int64_t>(v.size())});
  }
  return rows;
}

std::string summary_csv(const std::vector<SummaryRow>& rows) {
  std::string s = "alg,demos,test_case,mean,sem,n\n";
  for (const auto& r : rows)
    s += fmt::format("{},{},{},{:.6g},{:.6g},{}\n", r.algorithm, r.demos, r.test_case, r.mean, r.sem, r.n);
  return s;
}

std::string summary_markdown(const tasks::Task& task, const std::vector<SummaryRow>& rows,
                             const std::vector<RunRecord>& records) {
  std::set<int> tests;
  std::set<int64_t> demos;
  for (const auto& r : rows) tests.insert(r.test_case), demos.insert(r.demos);
  const auto algs = ordered_algorithms(task, rows);
  auto find = [&](const std::string& a, int64_t d, int t) -> const SummaryRow* {
    for (const auto& r : rows)
      if (r.algorithm == a && r.demos == d && r.test_case == t) return &r;
    return nullptr;
  };
  std::string s = fmt::format("# {}: mean +- SEM over repetitions\n\n", task.name());
  for (int t : tests)
    s += fmt::format("- test {} ({}): {}, {} is better\n", t, task.test_name(t), task.test_metric(t),
                     task.test_lower_is_better(t) ? "lower" : "higher");
  s += "\n";
  std::vector<std::string> header = {"algorithm", "demos"};
  for (int t : tests) header.push_back(fmt::format("test {}: {}", t, task.test_name(t)));
  header.emplace_back("reps");
  MarkdownTable table(header);
  for (const auto& a : algs)
    for (int64_t d : demos) {
      int64_t n = 0;
      std::vector<std::string> row = {a, std::to_string(d)};
      for (int t : tests) {
        const auto* r = find(a, d, t);
        row.push_back(r ? mean_sem(r->mean, r->sem, 2) : "-");
        if (r) n = r->n;
      }
      row.push_back(std::to_string(n));
      table.row(row);
    }
  s += table.str();

  // Paired t-tests over the repetitions both have: every algorithm against
  // each it is compared with (algorithms/algorithm.h), where both ran.
  const auto cells = by_cell(records);
  MarkdownTable tt({"comparison", "demos", "test", "mean difference", "favours", "t", "df", "p (two-sided)",
                    "p < 0.05"});
  for (const auto& alg : algs)
    for (const auto& baseline : algorithms::find_algorithm(alg).compared_with) {
      if (std::find(algs.begin(), algs.end(), baseline) == algs.end()) continue;
      for (int64_t d : demos)
        for (int t : tests) {
          const auto c = compare_paired(cells, alg, baseline, d, t);
          if (!c) continue;
          const auto& r = c->test;
          const bool first_better = task.test_lower_is_better(t) ? r.mean_diff < 0 : r.mean_diff > 0;
          tt.row({alg + " - " + baseline, std::to_string(d), std::to_string(t), fmt::format("{:+.3f}", r.mean_diff),
                  r.mean_diff == 0 ? "-" : first_better ? alg : baseline, fmt::format("{:.2f}", r.t),
                  fmt::format("{:.0f}", r.df), fmt::format("{:.3g}", r.p), r.p < 0.05 ? "yes" : "no"});
        }
    }
  if (!tt.empty()) s += "\n## Paired t-tests (over repetitions)\n\n" + tt.str();
  s += anovas_markdown(task, algs, tests, demos, cells);
  s += details_markdown(algs, records);
  return s;
}

const char* algorithm_colour(const tasks::Task& task, const std::string& algorithm) {
  const auto& all = task.algorithms();
  return plot::series_colour(static_cast<size_t>(std::find(all.begin(), all.end(), algorithm) - all.begin()));
}

void plot_summary(const tasks::Task& task, const std::vector<SummaryRow>& rows,
                  const std::string& paper_curve, const std::string& png_path) {
  std::set<int> tests;
  std::set<int64_t> demos;
  for (const auto& r : rows) tests.insert(r.test_case), demos.insert(r.demos);
  if (rows.empty()) return;
  const auto algs = ordered_algorithms(task, rows);

  // The published curve of each algorithm this run has, dashed in its colour.
  const auto paper = read_paper_curves(paper_curve);
  std::string cmds;
  for (size_t a = 0; a < algs.size(); ++a)
    for (int t : tests) {
      std::string block;
      for (const auto& r : rows)
        if (r.algorithm == algs[a] && r.test_case == t)
          block += fmt::format("{} {} {}\n", r.demos, r.mean, r.sem);
      cmds += plot::datablock(fmt::format("a{}t{}", a, t), block);
    }
  for (size_t a = 0; a < algs.size(); ++a)
    if (paper.count(algs[a]))
      for (const auto& [t, block] : paper.at(algs[a])) cmds += plot::datablock(fmt::format("paper{}t{}", a, t), block);
  std::string xtics;
  for (int64_t d : demos) xtics += (xtics.empty() ? "" : ", ") + std::to_string(d);
  cmds += fmt::format("set multiplot layout 1,{} title {}\n", tests.size(),
                      plot::quoted(fmt::format("{}: results against {} (mean, SEM bars and band over repetitions)",
                                               task.name(), task.data_unit())));
  cmds += fmt::format("set logscale x\nset xtics ({})\nset grid\nset xlabel {}\n"
                      "set style fill transparent solid 0.2 noborder\n",
                      xtics, plot::quoted(task.data_unit()));
  const double lo = static_cast<double>(*demos.begin()) * 0.85;
  const double hi = static_cast<double>(*demos.rbegin()) * 1.15;
  for (int t : tests) {
    // Curves fall with data when lower is better and rise when higher is:
    // the key goes where all of them have left (a rising curve can end low,
    // as the arm's test 4 at 0.06 of 0.25, and hid under a key at the bottom right).
    const bool lower = task.test_lower_is_better(t);
    cmds += fmt::format("set key top {}\nset ylabel {}\n", lower ? "right" : "left",
                        plot::quoted(fmt::format("{} ({} is better)", task.test_metric(t), lower ? "lower" : "higher")));
    cmds += fmt::format("set title {}\nset xrange [{}:{}]\nplot ", plot::quoted(fmt::format("test {}: {}", t, task.test_name(t))), lo, hi);
    std::string series;
    for (size_t a = 0; a < algs.size(); ++a) {
      const char* c = algorithm_colour(task, algs[a]);
      series += fmt::format("$a{}t{} using 1:($2-$3):($2+$3) with filledcurves lc rgb '{}' notitle, "
                            "$a{}t{} using 1:2:3 with yerrorbars lw 1.5 pt 7 lc rgb '{}' notitle, "
                            "$a{}t{} using 1:2 with linespoints lw 2 pt 7 lc rgb '{}' title {}, ",
                            a, t, c, a, t, c, a, t, c,
                            plot::quoted(algorithms::find_algorithm(algs[a]).label));
    }
    for (size_t a = 0; a < algs.size(); ++a)
      if (paper.count(algs[a]) && paper.at(algs[a]).count(t))
        series += fmt::format("$paper{}t{} using 1:2 with lines dt 2 lw 2 lc rgb '{}' title {}, ", a, t, algorithm_colour(task, algs[a]),
                              plot::quoted(algorithms::find_algorithm(algs[a]).label + " (paper)"));
    series.resize(series.size() - 2);
    cmds += series + "\n";
  }
  cmds += "unset multiplot\n";
  // one panel per test; a single panel still needs room for the title
  plot::render_png(png_path, cmds, std::max(760, 420 * static_cast<int>(tests.size())), 460);
}

void write_summary(const tasks::Task& task, const std::string& folder, const std::vector<RunRecord>& records,
                   const std::string& paper_curve, std::ostream& log, const std::string& note) {
  const ExperimentFolder f(folder);
  const auto rows = summarize(records);
  write_text_atomically(f.file("summary.csv"), summary_csv(rows));
  std::string markdown = summary_markdown(task, rows, records);
  if (!note.empty()) {
    const auto title_end = markdown.find("\n\n");
    markdown.insert(title_end == std::string::npos ? markdown.size() : title_end + 2, "> " + note + "\n\n");
  }
  write_text_atomically(f.file("summary.md"), markdown);
  const std::string figure = f.figure(task.name() + "_vs_demos");
  plot_summary(task, rows, paper_curve, figure);
  log << "\n" << markdown << "\n";
  log << fmt::format("[reproduce] {}/summary.csv, {}/summary.md, {}\n", folder, folder, figure);
}

std::vector<RunRecord> reproduce_and_summarise(const tasks::Task& task, ReproduceOptions options, std::ostream& log) {
  if (!options.only.empty() || !options.emit_jobs.empty() || options.data_only) return reproduce(task, options, log);
  const std::string folder = options.out_dir, paper_curve = options.paper_curve;
  options.on_runs_failed = [&](const std::vector<RunRecord>& saved, size_t runs) {
    if (saved.empty()) {
      log << fmt::format("[reproduce] none of the grid's {} run{} has a record: no summary\n", runs, runs == 1 ? "" : "s");
      return;
    }
    const std::string note = fmt::format("Partial: the summary of the {} run{} saved; {} of the grid's {} have no record yet "
                                         "(failed or not run: the reproduction's log names them).",
                                         saved.size(), saved.size() == 1 ? "" : "s",
                                         runs - std::min(runs, saved.size()), runs);
    write_summary(task, folder, saved, paper_curve, log, note);
    log << "[reproduce] " << note << "\n";
    log.flush();
  };
  auto records = reproduce(task, options, log);
  write_summary(task, folder, records, paper_curve, log);
  return records;
}

}  // namespace stablebc::experiments
