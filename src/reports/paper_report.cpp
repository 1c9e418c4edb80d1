#include "stablebc/reports/paper_report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <set>
#include <sstream>

#include "stablebc/algorithms/algorithm.h"
#include "stablebc/common/atomic_file.h"
#include "stablebc/common/duration.h"
#include "stablebc/common/error.h"
#include "stablebc/reports/cells.h"
#include "stablebc/reports/claims.h"
#include "stablebc/runner/experiment_folder.h"
#include "stablebc/reports/encoder_table.h"
#include "stablebc/reports/html_page.h"
#include "stablebc/reports/markdown.h"
#include "stablebc/runner/profile.h"
#include "stablebc/runner/reproduce.h"
#include "stablebc/reports/results_folder.h"
#include "stablebc/runner/run_record.h"
#include "stablebc/reports/stability_table.h"
#include "stablebc/reports/summary_report.h"
#include "stablebc/stats/summary.h"

namespace stablebc::experiments {
namespace fs = std::filesystem;
namespace {

struct TaskResults {
  std::string folder;  // the task's results folder
  std::unique_ptr<tasks::Task> task;
  nlohmann::json settings;  // its experiment.json
  std::vector<RunRecord> records;
};

TaskResults read_task_folder(const std::string& folder) {
  const ExperimentFolder f(folder);
  const auto marker = f.read();
  TaskResults r;
  r.folder = folder;
  r.settings = nlohmann::json::parse(reproduce_settings_json(marker.task, marker.grid));
  r.task = tasks::make_task(marker.task);
  r.records = f.records(marker);
  return r;
}

std::vector<TaskResults> read_results(const std::string& dir) {
  std::vector<TaskResults> out;
  for (const auto& folder : task_folders(dir)) {
    out.push_back(read_task_folder(folder));
    for (size_t i = 0; i + 1 < out.size(); ++i)
      if (out[i].task->name() == out.back().task->name())
        throw InputError(fmt::format("{} and {} both hold results of task '{}'; report on one of them at a time",
                                     out[i].folder, out.back().folder, out.back().task->name()));
  }
  return out;
}

double run_seconds(const RunRecord& r) { return r.collect_seconds + r.train_seconds + r.eval_seconds; }

// "`a` (3 runs), `b` (2 runs)": how many records name each value of a field.
std::string counted(const std::vector<RunRecord>& records, std::string RunRecord::*field) {
  std::map<std::string, size_t> count;
  for (const auto& r : records) ++count[(r.*field).empty() ? "(not recorded)" : r.*field];
  std::string s;
  for (const auto& [code, n] : count) s += fmt::format("{}`{}` ({} runs)", s.empty() ? "" : ", ", code, n);
  return s.empty() ? "-" : s;
}

// The results of a task, or null when the folder has none.
const TaskResults* find_task(const std::vector<TaskResults>& results, const std::string& name) {
  const auto it = std::find_if(results.begin(), results.end(),
                               [&](const TaskResults& t) { return t.task->name() == name; });
  return it == results.end() ? nullptr : &*it;
}

struct Coverage {
  size_t done = 0, planned = 0;
};

// How many of a grid's runs have records.
Coverage grid_coverage(const TaskGrid& g, const std::vector<RunRecord>& records) {
  std::set<std::string> have;
  for (const auto& r : records) have.insert(r.key.id());
  Coverage c;
  for (auto d : g.demos)
    for (int64_t rep = 0; rep < g.reps; ++rep)
      for (const auto& a : g.algorithms) ++c.planned, c.done += have.count(RunKey{a, d, rep}.id());
  return c;
}

// How a folder's settings differ from those the profiles run with (the
// task's own epochs, rollouts and training settings, the default subject
// draw; any base seed): empty when they do not, else e.g. "epochs 3,
// rollouts 2". Its records are then no runs of a profile, whatever their keys.
// A key the marker lacks (older folders) is taken as the default.
std::string off_profile(const TaskResults& t) {
  ReproduceOptions defaults;
  defaults.rollouts = t.task->default_rollouts();
  const auto want = nlohmann::json::parse(reproduce_settings_json(t.task->name(), defaults));
  std::string s;
  for (const char* key : {"epochs", "rollouts", "training", "subject_draw"})
    if (t.settings.contains(key) && t.settings.at(key) != want.at(key))
      s += fmt::format("{}{} {}", s.empty() ? "" : ", ", key, t.settings.at(key).dump());
  return s;
}

// "quick 66/66, paper 66/660": how much of each profile's grid of the task has records.
std::string coverage(const TaskResults& t) {
  const auto off = off_profile(t);
  std::string s;
  for (const auto& p : profiles())
    for (const auto& g : p.grids) {
      if (g.task != t.task->name()) continue;
      const auto c = grid_coverage(g, off.empty() ? t.records : std::vector<RunRecord>{});
      s += fmt::format("{}{} {}/{}", s.empty() ? "" : ", ", p.name, c.done, c.planned);
    }
  if (!off.empty()) s += " (this folder's settings are not the profiles': " + off + ")";
  return s.empty() ? "-" : s;
}

// "- profile paper: 7 of 660 runs recorded (intersection 7/320, quadrotor 0/180, ...)":
// each profile over every task, those without a folder yet included.
std::string profile_progress(const std::vector<TaskResults>& results) {
  std::string s;
  for (const auto& p : profiles()) {
    Coverage all;
    std::string per_task;
    for (const auto& g : p.grids) {
      static const std::vector<RunRecord> none;
      const TaskResults* t = find_task(results, g.task);
      const bool other_settings = t != nullptr && !off_profile(*t).empty();
      const auto c = grid_coverage(g, t != nullptr && !other_settings ? t->records : none);
      all.done += c.done, all.planned += c.planned;
      per_task += fmt::format("{}{} {}/{}{}", per_task.empty() ? "" : ", ", g.task, c.done, c.planned,
                              other_settings ? " (its folder has other settings)" : "");
    }
    s += fmt::format("- profile {}: {} of {} runs recorded{} ({})\n", p.name, all.done, all.planned,
                     all.done == all.planned ? ", complete" : "", per_task);
  }
  return s;
}

// Headings of an embedded summary two levels down.
std::string demote_headings(const std::string& markdown) {
  std::istringstream in(markdown);
  std::string line, out;
  while (std::getline(in, line)) out += (line.rfind('#', 0) == 0 ? "##" + line : line) + "\n";
  return out;
}

std::string configuration(const TaskResults& t) {
  const auto& s = t.settings;
  std::set<int64_t> amounts;
  std::set<std::string> algs;
  for (const auto& r : t.records) amounts.insert(r.key.amount), algs.insert(r.key.algorithm);
  std::string alg_list;
  for (const auto& a : t.task->algorithms())
    if (algs.count(a)) alg_list += (alg_list.empty() ? "" : ", ") + algorithms::find_algorithm(a).label;
  auto get = [&](const char* key) { return s.contains(key) ? s.at(key).dump() : std::string("-"); };
  std::string md;
  md += fmt::format("- records: {} ({} in the records: {}; algorithms: {})\n", t.records.size(),
                    t.task->data_unit(), amounts.empty() ? "-" : fmt::format("{}", fmt::join(amounts, ", ")), alg_list.empty() ? "-" : alg_list);
  md += fmt::format("- profiles covered: {}\n", coverage(t));
  md += fmt::format("- base seed {}, evaluation rollouts per test {}, epochs {} (0: the task's default), training "
                    "settings over the defaults `{}`{}\n",
                    get("seed"), get("rollouts"), get("epochs"), s.contains("training") ? s.at("training").dump() : "{}",
                    t.task->subject_recordings() ? ", rows drawn " + get("subject_draw") : "");
  md += fmt::format("- code: {}\n", counted(t.records, &RunRecord::code));
  md += fmt::format("- BLAS kernels: {}\n", counted(t.records, &RunRecord::blas));
  double cpu = 0;
  for (const auto& r : t.records) cpu += run_seconds(r);
  md += fmt::format("- CPU time of the recorded runs (data and its preparation, training, evaluation; one core each): {}\n",
                    format_duration(cpu));
  return md;
}

// The runs' Stable-BC means against the published curve, point by point.
std::string against_paper(const TaskResults& t, const std::vector<SummaryRow>& rows, const std::string& curve) {
  MarkdownTable table({"algorithm", "test", t.task->data_unit(), "paper", "here (mean +- SEM)", "difference", "in SEMs"});
  for (const auto& p : read_paper_curve(curve)) {
    const auto it = std::find_if(rows.begin(), rows.end(), [&](const SummaryRow& r) {
      return r.algorithm == p.method && r.test_case == p.test_case && static_cast<double>(r.demos) == p.demos;
    });
    if (it == rows.end()) continue;
    const double diff = it->mean - p.value;
    table.row({algorithms::find_algorithm(p.method).label, std::to_string(p.test_case), fmt::format("{:g}", p.demos),
               fmt::format("{:.2f}", p.value), mean_sem(it->mean, it->sem, 2), fmt::format("{:+.2f}", diff),
               it->sem > 0 ? fmt::format("{:+.1f}", diff / it->sem) : "-"});
  }
  if (table.empty()) return "";
  return "\n### Against the published curve\n\n"
         "The paper's values are read off its figure (reading error about +-0.2); a positive difference is a "
         "higher value here.\n\n" +
         table.str();
}

// Beside each paired claim that falls short somewhere, what the stability
// survey says about its two algorithms at those amounts.
std::string short_claims_beside_survey(const std::vector<TaskResults>& results,
                                       const std::vector<std::pair<Claim, ClaimCheck>>& checks,
                                       const std::map<std::string, std::vector<StabilityRow>>& surveys) {
  std::string md;
  for (const auto& [claim, check] : checks) {
    const auto survey = surveys.find(claim.task);
    if (survey == surveys.end() || check.short_amounts.empty()) continue;
    const auto cells = stability_cells(*find_task(results, claim.task)->task, survey->second);
    std::string parts;
    for (auto d : check.short_amounts) {
      auto of = [&](const std::string& alg) {
        const std::string& name = algorithms::find_algorithm(alg).label;
        const auto c = std::find_if(cells.begin(), cells.end(),
                                    [&](const StabilityCell& x) { return x.algorithm == alg && x.demos == d; });
        return c == cells.end() ? name + " not surveyed"
                                : fmt::format("{} {:.1f}% stable rows, median max Re eig(A1) {:.3f}{}", name,
                                              c->share, c->median,
                                              c->a2 > 0 ? fmt::format(", median ||A2|| {:.3g}", c->a2) : "");
      };
      parts += fmt::format("{}{}: {} vs {}", parts.empty() ? "" : "; ", d, of(claim.algorithm), of(claim.baseline));
    }
    md += fmt::format("- {}, \"{}\" ({}): at {}\n", claim.task, claim.statement, check.verdict, parts);
  }
  if (md.empty()) return "";
  return "\n### Where a claim falls short, beside the stability survey\n\n"
         "For each claim comparing two algorithms, the amounts where one of its parts does not hold, and how "
         "locally stable the two algorithms' policies are there at the expert's states (means over repetitions; "
         "the task's stability table below):\n\n" + md;
}

}  // namespace

namespace {

// task -> the rows of its stability.csv that describe its records, where it
// has some; how many rows each left out (their run has no record, or was
// trained again).
struct Surveys {
  std::map<std::string, std::vector<StabilityRow>> rows;
  std::map<std::string, size_t> left_out;
};

Surveys read_surveys(const std::vector<TaskResults>& results) {
  Surveys s;
  for (const auto& t : results) {
    const std::string path = ExperimentFolder(t.folder).file("stability.csv");
    if (!fs::exists(path)) continue;
    auto rows = current_rows(read_stability_csv(path), t.records, &s.left_out[t.task->name()]);
    if (!rows.empty()) s.rows[t.task->name()] = std::move(rows);
  }
  return s;
}

// The claims in the paper's order: a task's folder only, or every claim of a
// folder of task folders (a task not started yet: its claims not run). Counts
// the verdicts into `out`.
MarkdownTable claims_table(const std::vector<TaskResults>& results, bool one_task, const Surveys& surveys,
                           std::vector<std::pair<Claim, ClaimCheck>>& checks, ReportResult& out) {
  MarkdownTable table({"task", "claim", "the paper reports", "measured here", "verdict"});
  for (const auto& claim : paper_claims()) {
    const TaskResults* found = find_task(results, claim.task);
    if (found == nullptr) {
      if (one_task) continue;
      ++out.claims, ++out.not_run;
      table.row({claim.task, claim.statement, claim.paper, "no results folder for this task yet", "not run"});
      continue;
    }
    const auto survey = surveys.rows.find(claim.task);
    const auto check = check_claim(claim, *found->task, by_cell(found->records),
                                   survey == surveys.rows.end() ? Cells{} : stability_share_cells(survey->second));
    checks.emplace_back(claim, check);
    ++out.claims;
    switch (check.outcome) {
      case Verdict::kHolds: ++out.holding; break;
      case Verdict::kHoldsWhereRun: ++out.holding_where_run; break;
      case Verdict::kPartly: ++out.partly; break;
      case Verdict::kNotShown: ++out.not_shown; break;
      case Verdict::kFails: ++out.failing; break;
      case Verdict::kNotRun: ++out.not_run; break;
    }
    table.row({claim.task, claim.statement, claim.paper, check.measured, check.verdict});
  }
  return table;
}

// One task's section: its configuration, summary, figure, the published
// curve, its stability survey and its encoders. Counts its encoder reports.
std::string task_section(const TaskResults& t, const ReportOptions& o, const Surveys& surveys,
                         size_t& encoder_reports) {
  std::string md = fmt::format("\n## {}\n\n", t.task->name()) + configuration(t);
  if (t.records.empty()) return md + "\nNo finished runs yet.\n";
  const auto& name = t.task->name();
  const auto rows = summarize(t.records);
  const std::string curve = o.reference_dir.empty() || t.task->info().paper_curve.empty()
                                ? std::string()
                                : o.reference_dir + "/" + t.task->info().paper_curve;
  const std::string png = "figures/" + name + ".png";
  plot_summary(*t.task, rows, curve, o.from + "/" + png);
  md += fmt::format("\n![{}: mean +- SEM against {}]({})\n\n", name, t.task->data_unit(), png);
  md += demote_headings(summary_markdown(*t.task, rows, t.records));
  if (!curve.empty()) md += against_paper(t, rows, curve);
  if (surveys.rows.count(name)) {
    const std::string figure = "figures/" + name + "_stability.png";
    plot_stability(*t.task, surveys.rows.at(name), o.from + "/" + figure);
    md += stability_markdown(*t.task, surveys.rows.at(name), figure);
  }
  const auto encoders = encoder_cells(t.folder, t.records);
  for (const auto& c : encoders) encoder_reports += c.encoders;
  md += encoder_markdown(name, t.task->data_unit(), encoders);
  const auto left_out = surveys.left_out.count(name) ? surveys.left_out.at(name) : 0;
  if (left_out > 0)
    md += fmt::format("\nRows of {}/stability.csv left out: {} (their run has no record, or was trained "
                      "again since: another final loss; `stablebc inspect --results` brings the file up to "
                      "date).\n",
                      name, left_out);
  return md;
}

std::string introduction(const ReportResult& out, const Surveys& surveys, size_t encoder_reports) {
  std::string md = "# Stable-BC reproduction: the paper's claims against these runs\n\n";
  md += fmt::format("Made by `stablebc report` from the {} run records of {} task folders here{}{} and nothing else; "
                    "the same records give the same report. Statistics: mean +- SEM over repetitions, two-sided "
                    "paired t-tests over repetitions (the algorithms of a repetition share data, initial weights and "
                    "test starts), and for air hockey the paper's repeated-measures ANOVA with the repetitions "
                    "(players) as subjects; a claim holds where its tests reach p < 0.05 in its direction.\n\n",
                    out.records, out.tasks,
                    !surveys.rows.empty() ? fmt::format(" (and {} stability survey{}, stability.csv)",
                                                        surveys.rows.size(), surveys.rows.size() > 1 ? "s" : "")
                                          : "",
                    encoder_reports > 0 ? fmt::format(", the {} autoencoder reports beside the encoders they name",
                                                      encoder_reports)
                                        : "");
  return md;
}

std::string claims_section(const ReportResult& out, const MarkdownTable& claims) {
  std::string md = "## Claims\n\n";
  md += fmt::format("- {} claims checked: {} hold, {} hold where run (some of their amounts not run), {} hold in "
                    "part, {} not shown (no test significant either way), {} do not hold, {} not run yet\n",
                    out.claims, out.holding, out.holding_where_run, out.partly, out.not_shown, out.failing,
                    out.not_run);
  md += "- \"not shown\" is not \"does not hold\": with few repetitions a true difference can miss p < 0.05; "
        "\"does not hold\" means the opposite is significant (or, for \"do not differ\", every test differs)\n\n";
  if (!claims.empty()) md += claims.str();
  return md;
}

std::string cost_section(const std::vector<TaskResults>& results) {
  double cpu = 0, longest = 0;
  for (const auto& t : results)
    for (const auto& r : t.records) cpu += run_seconds(r), longest = std::max(longest, run_seconds(r));
  std::string md = "\n## Cost\n\n";
  md += fmt::format("- CPU time of all recorded runs: {} (each run on one core; the longest {})\n",
                    format_duration(cpu), format_duration(longest));
  md += "- the same runs through the job lists (`reproduce --emit-jobs`) on a cluster, if every run gets a core as "
        "soon as one is free (ignoring that a run waits for the data it shares with others):\n\n";
  MarkdownTable table({"cores", "wall time (at least the longest run)"});
  for (int n : {2, 16, 64, 256}) table.row({std::to_string(n), format_duration(std::max(cpu / n, longest))});
  return md + table.str();
}

}  // namespace

ReportResult write_report(const ReportOptions& o, std::ostream& log) {
  const auto results = read_results(o.from);
  ReportResult out;
  out.tasks = results.size();
  fs::create_directories(o.from + "/figures");
  const bool one_task = ExperimentFolder(o.from).has_marker();
  const auto surveys = read_surveys(results);
  std::vector<std::pair<Claim, ClaimCheck>> checks;
  const auto claims = claims_table(results, one_task, surveys, checks, out);
  std::string sections;
  size_t encoder_reports = 0;
  for (const auto& t : results) {
    out.records += t.records.size();
    sections += task_section(t, o, surveys, encoder_reports);
    log << fmt::format("[report] {}: {} records\n", t.task->name(), t.records.size());
  }
  std::string md = introduction(out, surveys, encoder_reports);
  if (!one_task) md += "## Progress\n\n" + profile_progress(results) + "\n";
  md += claims_section(out, claims);
  md += short_claims_beside_survey(results, checks, surveys.rows);
  md += cost_section(results) + sections;

  out.markdown_path = o.from + "/report.md";
  out.html_path = o.from + "/report.html";
  write_text_atomically(out.markdown_path, md);
  write_text_atomically(out.html_path, html_page("Stable-BC reproduction report", md, o.from));
  log << fmt::format("[report] {} claims: {} hold, {} hold where run, {} in part, {} not shown, {} do not hold, {} "
                     "not run; {} and {}\n",
                     out.claims, out.holding, out.holding_where_run, out.partly, out.not_shown, out.failing,
                     out.not_run, out.markdown_path, out.html_path);
  return out;
}

}  // namespace stablebc::experiments
