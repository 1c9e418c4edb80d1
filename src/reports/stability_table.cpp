#include "stablebc/reports/stability_table.h"

#include "stablebc/reports/claims.h"

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "stablebc/algorithms/algorithm.h"
#include "stablebc/common/atomic_file.h"
#include "stablebc/common/error.h"
#include "stablebc/datasets/csv_fields.h"
#include "stablebc/reports/markdown.h"
#include "stablebc/reports/summary_report.h"
#include "stablebc/plot/gnuplot.h"
#include "stablebc/stats/summary.h"
#include "stablebc/tasks/task.h"

namespace stablebc::experiments {
namespace {

constexpr const char* kHeader =
    "algorithm,demos,rep,final_loss,rows,stable_fraction,discrete_stable_fraction,max_real_eig_median,"
    "max_real_eig_p90,a2_norm_median";
constexpr int kColumns = 10;

bool before(const StabilityRow& a, const StabilityRow& b) {
  return std::tie(a.key.algorithm, a.key.amount, a.key.rep) < std::tie(b.key.algorithm, b.key.amount, b.key.rep);
}

}  // namespace

void write_stability_csv(const std::string& path, std::vector<StabilityRow> rows) {
  std::sort(rows.begin(), rows.end(), before);
  std::string s = std::string(kHeader) + "\n";
  for (const auto& r : rows)
    s += fmt::format("{},{},{},{:.17g},{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n", r.key.algorithm, r.key.amount,
                     r.key.rep, r.final_loss, r.rows, r.stable_fraction, r.discrete_stable_fraction,
                     r.max_real_eig_median, r.max_real_eig_p90, r.a2_norm_median);
  write_text_atomically(path, s);
}

std::vector<StabilityRow> read_stability_csv(const std::string& path) {
  std::istringstream in(read_text_file(path));
  std::string line;
  std::getline(in, line);
  if (line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // a byte-order mark
  std::string header;
  for (const auto& f : datasets::split_fields(line)) header += (header.empty() ? "" : ",") + f;
  if (header != kHeader)
    throw_input_error(path, 1, 0, fmt::format("expected the header {}, found '{}'", kHeader, datasets::shown(line)));
  std::vector<StabilityRow> rows;
  std::set<std::string> seen;
  for (int number = 2; std::getline(in, line); ++number) {
    if (datasets::trim(line).empty()) continue;
    const auto f = datasets::split_fields(line);
    if (static_cast<int>(f.size()) != kColumns)
      throw_input_error(path, number, 0, fmt::format("expected {} columns, found {}", kColumns, f.size()));
    auto number_at = [&](int column) { return datasets::parse_number(path, number, column + 1, f[column]); };
    auto integer_at = [&](int column) { return datasets::parse_integer(path, number, column + 1, f[column]); };
    StabilityRow r;
    r.key = {f[0], integer_at(1), integer_at(2)};
    r.final_loss = number_at(3);
    r.rows = integer_at(4);
    r.stable_fraction = number_at(5);
    r.discrete_stable_fraction = number_at(6);
    r.max_real_eig_median = number_at(7);
    r.max_real_eig_p90 = number_at(8);
    r.a2_norm_median = number_at(9);
    if (r.key.algorithm.empty() || r.key.amount <= 0 || r.key.rep < 0 || r.rows <= 0)
      throw_input_error(path, number, 0, "needs an algorithm, demos > 0, rep >= 0 and rows > 0");
    for (double v : {r.stable_fraction, r.discrete_stable_fraction})
      if (v < 0 || v > 1) throw_input_error(path, number, 0, fmt::format("fraction {} is outside [0, 1]", v));
    if (!seen.insert(r.key.id()).second)
      throw_input_error(path, number, 0, "a second row for run " + r.key.id());
    rows.push_back(r);
  }
  return rows;
}

std::vector<StabilityRow> current_rows(const std::vector<StabilityRow>& rows, const std::vector<RunRecord>& records,
                                       size_t* left_out) {
  std::map<std::string, double> final_loss;
  for (const auto& r : records) final_loss[r.key.id()] = r.final_loss;
  std::vector<StabilityRow> out;
  for (const auto& r : rows) {
    const auto it = final_loss.find(r.key.id());
    if (it != final_loss.end() && it->second == r.final_loss) out.push_back(r);
  }
  if (left_out != nullptr) *left_out = rows.size() - out.size();
  return out;
}

std::vector<StabilityCell> stability_cells(const tasks::Task& task, const std::vector<StabilityRow>& rows) {
  std::map<std::pair<std::string, int64_t>, std::vector<const StabilityRow*>> cells;
  for (const auto& r : rows) cells[{r.key.algorithm, r.key.amount}].push_back(&r);
  std::vector<StabilityCell> out;
  for (const auto& a : task.algorithms())
    for (const auto& [cell, runs] : cells) {
      if (cell.first != a) continue;
      std::vector<double> share, median, a2;
      for (const auto* r : runs)
        share.push_back(100 * r->stable_fraction), median.push_back(r->max_real_eig_median),
            a2.push_back(r->a2_norm_median);
      out.push_back({a, cell.second, runs.size(), stats::mean(share), stats::sem(share), stats::mean(median),
                     stats::sem(median), stats::mean(a2), stats::sem(a2)});
    }
  return out;
}

std::string stability_markdown(const tasks::Task& task, const std::vector<StabilityRow>& rows,
                               const std::string& figure) {
  const auto cells = stability_cells(task, rows);
  const bool with_a2 = std::any_of(cells.begin(), cells.end(), [](const StabilityCell& c) { return c.a2 > 0; });
  std::vector<std::string> header = {"algorithm", task.data_unit(), "stable rows (%)", "median max Re eig(A1)"};
  if (with_a2) header.emplace_back("median norm of A2");
  header.emplace_back("runs");
  MarkdownTable table(header);
  for (const auto& c : cells) {
    std::vector<std::string> row = {algorithms::find_algorithm(c.algorithm).label, std::to_string(c.demos),
                                    mean_sem(c.share, c.share_sem, 1), mean_sem(c.median, c.median_sem, 3)};
    if (with_a2) row.push_back(mean_sem_significant(c.a2, c.a2_sem));
    row.push_back(std::to_string(c.runs));
    table.row(row);
  }
  if (table.empty()) return "";
  return fmt::format(
      "\n### {}: local stability at the expert's states\n\n"
      "From stability.csv (`stablebc inspect --results`): every policy's closed-loop A1 = df/dx + df/du dpi/dx on "
      "the demonstrations its repetition drew for BC, so the algorithms of a repetition are compared on the same "
      "states. Mean +- SEM over repetitions of the share of rows where every eigenvalue of A1 has a negative real "
      "part, and of the median over rows of max Re eig(A1) (negative: the policy pulls the robot back there){}.\n\n"
      "{}{}",
      task.name(),
      with_a2 ? ", and of the median over rows of the norm of A2, ||dpi/dy||_F (how strongly the action answers the "
                "environment's state)"
              : "",
      figure.empty() ? "" : fmt::format("![{}: local stability against {}]({})\n\n", task.name(), task.data_unit(), figure),
      table.str());
}

void plot_stability(const tasks::Task& task, const std::vector<StabilityRow>& rows, const std::string& png_path) {
  const auto cells = stability_cells(task, rows);
  if (cells.empty()) return;
  std::vector<std::string> algs;
  std::set<int64_t> demos;
  for (const auto& c : cells) {
    if (std::find(algs.begin(), algs.end(), c.algorithm) == algs.end()) algs.push_back(c.algorithm);
    demos.insert(c.demos);
  }
  std::string cmds;
  for (size_t a = 0; a < algs.size(); ++a) {
    std::string block;
    for (const auto& c : cells)
      if (c.algorithm == algs[a])
        block += fmt::format("{} {} {} {} {}\n", c.demos, c.share, c.share_sem, c.median, c.median_sem);
    cmds += plot::datablock(fmt::format("a{}", a), block);
  }
  std::string xtics;
  for (int64_t d : demos) xtics += (xtics.empty() ? "" : ", ") + std::to_string(d);
  cmds += fmt::format("set multiplot layout 1,2 title {}\n",
                      plot::quoted(fmt::format("{}: local stability at the expert's states against {} (mean, SEM band "
                                               "over repetitions)", task.name(), task.data_unit())));
  cmds += fmt::format("set logscale x\nset xtics ({})\nset grid\nset xlabel {}\nset xrange [{}:{}]\n"
                      "set style fill transparent solid 0.2 noborder\n"
                      "set key outside below horizontal\n",  // below the axes: on them it hid curves
                      xtics, plot::quoted(task.data_unit()), static_cast<double>(*demos.begin()) * 0.85,
                      static_cast<double>(*demos.rbegin()) * 1.15);
  const struct {
    const char* title;
    const char* ylabel;
    int column;
    const char* extra;
  } panels[] = {{"rows whose A1 has every eigenvalue in the left half-plane", "stable rows (%)", 2,
                 "set yrange [0:105]\n"},
                {"median over rows of max Re eig(A1)", "median max Re eig(A1) (below 0: stable)", 4,
                 "set autoscale y\n"}};
  for (const auto& p : panels) {
    cmds += fmt::format("{}set title {}\nset ylabel {}\nplot ", p.extra, plot::quoted(p.title), plot::quoted(p.ylabel));
    std::string series;
    for (size_t a = 0; a < algs.size(); ++a) {
      const char* c = algorithm_colour(task, algs[a]);
      series += fmt::format("$a{} using 1:(${}-${}):(${}+${}) with filledcurves lc rgb '{}' notitle, "
                            "$a{} using 1:{} with linespoints lw 2 pt 7 lc rgb '{}' title {}, ",
                            a, p.column, p.column + 1, p.column, p.column + 1, c, a, p.column, c,
                            plot::quoted(algorithms::find_algorithm(algs[a]).label));
    }
    if (p.column == 4) series += "0 with lines lc rgb 'black' dt 3 notitle, ";
    series.resize(series.size() - 2);
    cmds += series + "\n";
  }
  cmds += "unset multiplot\n";
  plot::render_png(png_path, cmds, 1100, 480);
}

Cells stability_share_cells(const std::vector<StabilityRow>& rows) {
  Cells cells;
  for (const auto& r : rows) cells[{r.key.algorithm, r.key.amount, kStableShareTest}][r.key.rep] = r.stable_fraction;
  return cells;
}

}  // namespace stablebc::experiments
