#pragma once
/// \file
/// A results folder of one task's grid, and the one owner of its layout:
/// every path inside it, its marker (experiment.json: read, claim, compare)
/// and its lock. The runner, sweeps, reports and surveys ask it; none spells
/// a path inside the folder.
///
///       experiment.json                 the task and grid settings (grid_settings.h)
///       data/demos<D>_rep<R>.csv        demonstrations, shared by all algorithms
///       data/expert_rep<R>.csv          instead, for tasks with nested demonstrations: the
///                                       largest count, every run takes its first D episodes
///       data/<alg>_rounds<..>_rep<R>.csv  data an algorithm collects itself (DART), same use;
///       data/<alg>_rounds<..>_rep<R>_work/ its intermediate learners
///       data/subject<K>.csv             instead, for tasks with subjects: one recording per
///                                       subject (and subject<K>_report.txt), drawn from per run
///       data/demos<D>_rep<R>_prepared/  task work shared by the repetition (visual autoencoder)
///       runs/<alg>/demos<D>_rep<R>/     policy.pt, checkpoint.pt, config.json, loss_curve.csv
///       runs/<alg>/demos<D>_rep<R>.json the run record (runner/run_record.h)
///       summary.csv, summary.md, figures/<task>_vs_demos.png
///       stability.csv                   the stability survey (stability_survey.h)
#include <memory>
#include <string>
#include <vector>

#include "stablebc/common/folder_lock.h"
#include "stablebc/runner/grid_settings.h"
#include "stablebc/runner/run_record.h"

namespace stablebc::experiments {

class ExperimentFolder {
 public:
  explicit ExperimentFolder(std::string root);
  const std::string& root() const { return root_; }

  std::string marker() const;                                ///< experiment.json
  std::string data_dir() const;                              ///< data
  std::string data_file(const std::string& name) const;      ///< `data/NAME`
  std::string prepared_dir(const RunKey& key) const;         ///< `data/` and prepared_name(key)
  std::string run_dir(const RunKey& key) const;              ///< `runs/ALG/demosD_repR`
  std::string record_path(const RunKey& key) const;          ///< `runs/ALG/demosD_repR.json`
  std::string file(const std::string& name) const;           ///< `NAME` at the top (summary.csv, stability.csv, ...)
  std::string figure(const std::string& name) const;         ///< `figures/NAME.png`
  /// The name of a repetition's shared task work (`demosD_repR_prepared`).
  static std::string prepared_name(const RunKey& key);

  /// The folder has a marker.
  bool has_marker() const;
  /// What the marker says: its task (a known one) and the grid's settings,
  /// keys missing from older markers at their defaults. InputError naming
  /// the marker when it is missing or unreadable, names no task or an unknown one.
  struct Marker {
    std::string task;
    GridSettings grid;
  };
  Marker read() const;
  /// Refuses (InputError) a path that is a file, or a folder with anything
  /// in it but no marker (and no lock): only a missing, empty or stablebc
  /// folder can be an output folder.
  void refuse_foreign() const;
  /// Makes the folder this grid's: writes the marker, or checks an existing
  /// one's task and run-defining settings (run_defining_differences) and
  /// then keeps the latest amounts, repetitions and algorithms, so that
  /// `reproduce --config DIR/experiment.json` repeats the grid. InputError
  /// naming the difference ("choose another --out").
  void claim(const std::string& task, const GridSettings& grid) const;
  /// What claim() would refuse, refused the same way, without writing
  /// anything: the plan of `reproduce --all` checks every folder with it
  /// before the first run.
  void check_claim(const std::string& task, const GridSettings& grid) const;
  /// Takes the folder's lock (common/folder_lock.h) for `what`.
  std::unique_ptr<FolderLock> lock(const std::string& what, FolderLock::Mode mode) const;
  /// The record of `key` in this folder of `task` whose grid is `grid`,
  /// checked to be that grid's run (check_record_of_grid, grid_run.h).
  RunRecord record(const std::string& task, const RunKey& key, const GridSettings& grid) const;
  /// Every run record in the folder, each checked to be of the task and grid
  /// of `marker`, the folder's own (read()).
  std::vector<RunRecord> records(const Marker& marker) const;

 private:
  std::string root_;
};

}  // namespace stablebc::experiments
