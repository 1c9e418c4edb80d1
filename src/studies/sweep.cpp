#include "stablebc/studies/sweep.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <ostream>
#include <set>
#include <sstream>

#include "stablebc/common/atomic_file.h"
#include "stablebc/common/error.h"
#include "stablebc/reports/markdown.h"
#include "stablebc/reports/summary_report.h"
#include "stablebc/plot/gnuplot.h"
#include "stablebc/stats/summary.h"

namespace stablebc::experiments {
namespace fs = std::filesystem;
namespace {

// A value as JSON: a number or list where it reads as one, else a string.
nlohmann::json as_json(const std::string& value) {
  return nlohmann::json::parse(training::settings_from_assignments({"v=" + value})).at("v");
}

// The sweep's folder belongs to one task, algorithm and parameter.
void claim_sweep_folder(const tasks::Task& task, const SweepOptions& o) {
  const std::string marker = o.base.out_dir + "/sweep.json";
  const nlohmann::json mine = {{"task", task.name()}, {"algorithm", o.algorithm}, {"key", o.parameter.key}};
  if (fs::exists(marker)) {
    std::ifstream in(marker);
    nlohmann::json stored;
    try {
      stored = nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception&) {
      throw InputError(marker + ": unreadable sweep marker; is " + o.base.out_dir + " a sweep folder?");
    }
    for (const char* key : {"task", "algorithm", "key"})
      if (stored.value(key, nlohmann::json()) != mine.at(key))
        throw InputError(fmt::format("{} holds a sweep of {} {}, this one is of {}; choose another --out",
                                     o.base.out_dir, key, stored.value(key, nlohmann::json()).dump(),
                                     mine.at(key).dump()));
  } else if (fs::exists(o.base.out_dir) && !fs::is_empty(o.base.out_dir)) {
    throw InputError(o.base.out_dir + " exists and is not a stablebc sweep folder; choose another --out");
  }
  nlohmann::json j = mine;
  j["values"] = o.parameter.values;
  j["baseline"] = o.baseline;
  j["point"] = nlohmann::json::parse(reproduce_settings_json(task.name(), o.base));
  write_text_atomically(marker, j.dump(2) + "\n");
}

// The value the task trains `algorithm` with (its default: the paper's), as JSON.
nlohmann::json default_value(const tasks::Task& task, const SweepOptions& o) {
  auto c = task.train_config(o.algorithm);
  training::apply_config_json(c, o.base.training, "training settings");
  const auto j = nlohmann::json::parse(training::config_json(c, 0, 0, 0));
  return j.value(o.parameter.key, nlohmann::json());
}

bool same_value(const nlohmann::json& a, const nlohmann::json& b) {
  if (a.is_number() && b.is_number()) {
    const double x = a.get<double>(), y = b.get<double>();
    return std::fabs(x - y) <= 1e-12 * std::max(std::fabs(x), std::fabs(y));
  }
  return a == b;
}

// Per (demos, test): each repetition's mean score, by repetition.
using Scores = std::map<std::pair<int64_t, int>, std::map<int64_t, double>>;

Scores scores_of(const std::vector<RunRecord>& records) {
  Scores s;
  for (const auto& r : records)
    for (const auto& [test, m] : r.tests) s[{r.key.amount, test}][r.key.rep] = m.mean;
  return s;
}

std::vector<double> in_order(const std::map<int64_t, double>& by_rep) {
  std::vector<double> v;
  for (const auto& [rep, x] : by_rep) v.push_back(x);
  return v;
}

std::string sweep_csv(const std::string& key, const std::vector<SweepRow>& rows) {
  std::string out = "key,value,demos,test_case,mean,sem,n,p_vs_baseline,p_vs_default\n";
  for (const auto& r : rows)
    out += fmt::format("{},{},{},{},{:.10g},{:.10g},{},{:.6g},{:.6g}\n", key, r.value, r.demos, r.test_case, r.mean,
                       r.sem, r.n, r.p_vs_baseline, r.p_vs_default);
  return out;
}

std::string sweep_markdown(const tasks::Task& task, const SweepOptions& o, const std::vector<SweepRow>& rows,
                           const nlohmann::json& fallback) {
  std::string md = fmt::format("# Sweep of {} for {} on {}\n\n", o.parameter.key,
                               algorithms::find_algorithm(o.algorithm).label, task.name());
  md += fmt::format("Task default (the paper's): {} = {}. Mean +- SEM over repetitions; p: paired t-tests "
                    "against {} and against the default value, on the same data and seeds.\n",
                    o.parameter.key, fallback.dump(),
                    o.baseline.empty() ? "nothing" : algorithms::find_algorithm(o.baseline).label);
  std::set<int> tests;
  for (const auto& r : rows) tests.insert(r.test_case);
  // Without the default among the values there is nothing to compare with.
  const bool swept_default = std::any_of(o.parameter.values.begin(), o.parameter.values.end(),
                                         [&](const std::string& v) { return same_value(as_json(v), fallback); });
  for (int t : tests) {
    md += fmt::format("\n## Test {}: {} ({}, {} is better)\n\n", t, task.test_name(t), task.test_metric(t),
                      task.test_lower_is_better(t) ? "lower" : "higher");
    MarkdownTable table({o.parameter.key, task.data_unit(), "mean +- SEM", "n", "p vs baseline", "p vs default"});
    for (const auto& r : rows)
      if (r.test_case == t)
        table.row({r.value, std::to_string(r.demos), mean_sem(r.mean, r.sem, 3), std::to_string(r.n),
                   r.value == "baseline" ? std::string("") : fmt::format("{:.3g}", r.p_vs_baseline),
                   r.value == "baseline" || !swept_default || same_value(as_json(r.value), fallback)
                       ? std::string("")
                       : fmt::format("{:.3g}", r.p_vs_default)});
    md += table.str();
  }
  return md;
}

void plot_sweep(const tasks::Task& task, const SweepOptions& o, const std::vector<SweepRow>& rows,
                const nlohmann::json& fallback, const std::string& png) {
  const auto& values = o.parameter.values;
  std::set<int> tests;
  std::set<int64_t> demos;
  for (const auto& r : rows) tests.insert(r.test_case), demos.insert(r.demos);
  if (rows.empty()) return;
  int marked = -1;  // the default's position on the axis
  for (size_t i = 0; i < values.size(); ++i)
    if (same_value(as_json(values[i]), fallback)) marked = static_cast<int>(i);
  std::string cmds, xtics;
  for (size_t i = 0; i < values.size(); ++i) xtics += fmt::format("{}\"{}\" {}", i ? ", " : "", values[i], i);
  for (int t : tests) {
    size_t d_index = 0;
    for (int64_t d : demos) {
      std::string block, base;
      for (const auto& r : rows) {
        if (r.test_case != t || r.demos != d) continue;
        if (r.value == "baseline") {
          base = fmt::format("-0.5 {} {}\n{} {} {}\n", r.mean, r.sem, values.size() - 0.5, r.mean, r.sem);
          continue;
        }
        const auto at = std::find(values.begin(), values.end(), r.value) - values.begin();
        block += fmt::format("{} {} {}\n", at, r.mean, r.sem);
      }
      cmds += plot::datablock(fmt::format("s{}d{}", t, d_index), block);
      if (!base.empty()) cmds += plot::datablock(fmt::format("b{}d{}", t, d_index), base);
      ++d_index;
    }
  }
  cmds += fmt::format("set multiplot layout 1,{} title {}\n", tests.size(),
                      plot::quoted(fmt::format("{}: {} against {} (mean, SEM bars over repetitions; dotted: "
                                               "task default = paper's)",
                                               task.name(), algorithms::find_algorithm(o.algorithm).label,
                                               o.parameter.key)));
  cmds += fmt::format("set xtics ({})\nset grid\nset xlabel {}\nset xrange [-0.5:{}]\n"
                      "set style fill transparent solid 0.15 noborder\n",
                      xtics, plot::quoted(o.parameter.key), values.size() - 0.5);
  if (marked >= 0)
    cmds += fmt::format("set arrow 1 from {},graph 0 to {},graph 1 nohead dt 3 lw 2 lc rgb '#444444'\n", marked,
                        marked);
  for (int t : tests) {
    const bool lower = task.test_lower_is_better(t);
    cmds += fmt::format("set key below horizontal maxcols 2 samplen 2\nset ylabel {}\nset title {}\nplot ",
                        plot::quoted(fmt::format("{} ({} is better)", task.test_metric(t), lower ? "lower" : "higher")),
                        plot::quoted(fmt::format("test {}: {}", t, task.test_name(t))));
    std::string series;
    size_t d_index = 0;
    for (int64_t d : demos) {
      const char* c = plot::series_colour(1 + d_index % 6);  // after BC's grey
      series += fmt::format("$s{}d{} using 1:2:3 with yerrorbars lw 1.5 pt 7 lc rgb '{}' notitle, "
                            "$s{}d{} using 1:2 with linespoints lw 2 pt 7 lc rgb '{}' title {}, ",
                            t, d_index, c, t, d_index, c,
                            plot::quoted(fmt::format("{} {}", d, task.data_unit())));
      const bool has_base = std::any_of(rows.begin(), rows.end(), [&](const SweepRow& r) {
        return r.value == "baseline" && r.demos == d && r.test_case == t;
      });
      if (has_base)
        series += fmt::format("$b{}d{} using 1:($2-$3):($2+$3) with filledcurves lc rgb '{}' notitle, "
                              "$b{}d{} using 1:2 with lines dt 2 lw 2 lc rgb '{}' title {}, ",
                              t, d_index, c, t, d_index, c,
                              plot::quoted(fmt::format("{}, {} {}", algorithms::find_algorithm(o.baseline).label, d,
                                                       task.data_unit())));
      ++d_index;
    }
    series.resize(series.size() - 2);
    cmds += series + "\n";
  }
  cmds += "unset multiplot\n";
  plot::render_png(png, cmds, std::max(760, 460 * static_cast<int>(tests.size())), 540);
}

}  // namespace

SweepParameter parse_sweep_parameter(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw UsageError("--param expects KEY=V1,V2,..., got '" + text + "'");
  SweepParameter p;
  p.key = training::setting_key(text.substr(0, eq));
  std::stringstream in(text.substr(eq + 1));
  std::string v;
  while (std::getline(in, v, ',')) {
    if (v.empty()) throw UsageError("--param " + text + ": an empty value");
    // Equal as settings is the same point: -0 and 0, 1 and 1.0 and 1e0.
    const auto same = std::find_if(p.values.begin(), p.values.end(), [&](const std::string& w) {
      return as_json(w) == as_json(v);
    });
    if (same != p.values.end())
      throw UsageError("--param " + text + ": the value " + v +
                       (*same == v ? " is given twice" : " is the same setting as " + *same));
    p.values.push_back(v);
  }
  if (p.values.empty()) throw UsageError("--param " + text + ": no values");
  return p;
}

std::vector<SweepRow> sweep(const tasks::Task& task, const SweepOptions& o, std::ostream& log) {
  const auto& key = o.parameter.key;
  if (o.parameter.values.empty()) throw UsageError("sweep: no values to sweep");
  task.algorithm(o.algorithm);  // one the task offers, or a UsageError with its list
  if (!o.baseline.empty()) task.algorithm(o.baseline);
  // Every value must be a valid setting before anything runs.
  const auto point_training = [&](const std::string& value) {
    return training::settings_from_assignments({key + "=" + value}, o.base.training);
  };
  for (const auto& v : o.parameter.values) {
    auto c = task.train_config(o.algorithm);
    try {
      training::apply_config_json(c, point_training(v), fmt::format("--param {}={}", key, v));
    } catch (const InputError& e) {  // a value typed on the command line: a usage error
      throw UsageError(e.what());
    }
  }
  const auto fallback = default_value(task, o);
  if (fallback.is_null()) throw UsageError("sweep: '" + key + "' is not a training setting");
  ensure_directory(o.base.out_dir);
  claim_sweep_folder(task, o);

  const size_t points = o.parameter.values.size() + (o.baseline.empty() ? 0 : 1);
  size_t point = 0;
  std::string first;  // the first point's folder: the others reuse its data (it depends on the seeds only)
  auto run_point = [&](const std::string& folder, const std::string& algorithm, const std::string& training) {
    ReproduceOptions p = o.base;
    p.out_dir = o.base.out_dir + "/" + folder;
    p.algorithms = {algorithm};
    p.training = training;
    if (p.shared_data.empty()) p.shared_data = first;
    if (first.empty()) first = p.out_dir;
    log << fmt::format("[sweep] point {}/{}: {} in {}\n", ++point, points, folder, p.out_dir);
    log.flush();
    return reproduce_and_summarise(task, p, log);
  };
  Scores baseline;
  if (!o.baseline.empty()) baseline = scores_of(run_point("baseline", o.baseline, o.base.training));
  std::vector<std::pair<std::string, Scores>> points_scores;
  for (const auto& v : o.parameter.values)
    points_scores.emplace_back(v, scores_of(run_point(key + "=" + v, o.algorithm, point_training(v))));
  const Scores* at_default = nullptr;  // the point at the task's own value, if swept
  for (const auto& [v, s] : points_scores)
    if (same_value(as_json(v), fallback)) at_default = &s;
  // Paired over repetitions, where both have every repetition of the cell.
  auto paired_p = [](const std::map<int64_t, double>& a, const Scores* other, const std::pair<int64_t, int>& cell) {
    if (!other || !other->count(cell) || other->at(cell).size() != a.size() || a.size() < 2) return 1.0;
    return stats::paired_t_test(in_order(a), in_order(other->at(cell))).p;
  };
  std::vector<SweepRow> rows;
  auto add_rows = [&](const std::string& value, const Scores& s, bool is_default) {
    for (const auto& [cell, by_rep] : s) {
      SweepRow r;
      r.value = value;
      r.demos = cell.first;
      r.test_case = cell.second;
      const auto v = in_order(by_rep);
      r.mean = stats::mean(v);
      r.sem = stats::sem(v);
      r.n = static_cast<int64_t>(v.size());
      if (value != "baseline") {
        r.p_vs_baseline = paired_p(by_rep, o.baseline.empty() ? nullptr : &baseline, cell);
        if (!is_default) r.p_vs_default = paired_p(by_rep, at_default, cell);
      }
      rows.push_back(r);
    }
  };
  for (const auto& [v, s] : points_scores) add_rows(v, s, &s == at_default);
  if (!o.baseline.empty()) add_rows("baseline", baseline, false);

  write_text_atomically(o.base.out_dir + "/sweep.csv", sweep_csv(key, rows));
  const auto md = sweep_markdown(task, o, rows, fallback);
  write_text_atomically(o.base.out_dir + "/sweep.md", md);
  const std::string figure = o.base.out_dir + "/figures/sweep_" + key + ".png";
  plot_sweep(task, o, rows, fallback, figure);
  log << "\n" << md << "\n"
      << fmt::format("[sweep] {}/sweep.csv, {}/sweep.md, {}\n", o.base.out_dir, o.base.out_dir, figure);
  return rows;
}

}  // namespace stablebc::experiments
