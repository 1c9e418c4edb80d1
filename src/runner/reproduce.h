#pragma once
/// \file
/// The experiment runner: collects, trains and evaluates every (algorithm,
/// demonstrations, repetition) of a task, in parallel single-threaded jobs, with
/// one JSON record per finished run so an interrupted reproduction resumes
/// where it stopped. Its parts: the grid (run_grid.h), one run (grid_run.h),
/// the worker pool (run_pool.h), the folder (experiment_folder.h) and the
/// settings (grid_settings.h); reproduce() composes them.
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "stablebc/runner/grid_settings.h"
#include "stablebc/runner/run_costs.h"
#include "stablebc/runner/run_record.h"
#include "stablebc/tasks/task.h"

namespace stablebc::experiments {

/// A reproduction: the grid's settings (what its folder's marker keeps) and
/// how this invocation runs them.
struct ReproduceOptions : GridSettings {
  int jobs = 0;                                  ///< parallel runs; 0: number of cores
  std::string out_dir = "results/intersection";
  std::string paper_curve;                       ///< CSV (method,test_case,demos,cost) to draw dashed
  /// A results folder of the same task, seed and subject draw whose data
  /// files (demonstrations, recordings, prepared work) are reused instead of
  /// collected again: they depend on the seeds only. Empty: none.
  std::string shared_data;
  /// Only these runs of the grid ("stable_bc/demos5_rep3"), and no summary:
  /// one job of a job list. The folder is then shared with the other jobs.
  std::vector<std::string> only;
  bool data_only = false;  ///< with `only`: collect and prepare those runs' data, train nothing
  /// Instead of running: write the job lists of the runs left to do into
  /// this folder (jobs.txt, data.txt, slurm.sbatch, data.sbatch, submit.sh).
  std::string emit_jobs;
  /// The job lists' Slurm arrays hold at most max_array_size - 1 tasks each
  /// (Slurm's MaxArraySize, 1001 by default): more runs become several arrays.
  int64_t max_array_size = 1001;
  std::string executable = "stablebc";  ///< the binary the job lists call
  /// Called after each finished run with the grid's estimated wall seconds
  /// left, serialised with the progress lines (may be empty): under the
  /// pool's log mutex, so it must not log through the pool's DataStore.
  /// An exception from it stops the pool and is rethrown.
  std::function<void(const RunRecord&, double seconds_left)> on_run;
  /// Called when the pool's runs failed (or it stopped), before that is
  /// rethrown, with every record the grid has saved, those of earlier
  /// processes and this one's (may be empty), and the number of the grid's
  /// runs: the summary of what finished (reproduce_and_summarise,
  /// summary_report.h). Its own failure is logged, and the runs' failure
  /// rethrown.
  std::function<void(const std::vector<RunRecord>& saved, size_t grid_runs)> on_runs_failed;
};

/// The order in which the runs left are trained: the smallest data amount
/// first, so that an interrupted grid has whole data points (every algorithm
/// and repetition of the cheap amounts) rather than a scatter; within one
/// amount the costlier algorithms first, so its jobs end close together. The
/// price: the costliest runs of a grid come last, so with more cores than runs
/// left at the end some cores wait for the last large runs. Costs are
/// `costs`' (the model corrected by the grid's finished runs).
void schedule_runs(const RunCosts& costs, std::vector<RunKey>& runs);

/// Runs what is missing of the grid (or, with `emit_jobs`, writes its job
/// lists; with `data_only`, makes only its data) and returns every record of
/// it made so far. The summary is write_summary's (summary_report.h); where
/// runs failed, `on_runs_failed` gets the records saved before the first
/// failure is rethrown.
std::vector<RunRecord> reproduce(const tasks::Task& task, const ReproduceOptions& options,
                                 std::ostream& log);

}  // namespace stablebc::experiments
