#pragma once
/// \file
/// A grid's runs as job lists, for machines other than this one: one shell
/// line per run left (jobs.txt, for GNU parallel or any scheduler), one per
/// data item those runs need (data.txt, to run first), and Slurm array scripts
/// over both with a submit script that chains them (`reproduce --emit-jobs`).
/// Each line reruns exactly one run with every setting spelled out, from the
/// results folder, so the jobs share nothing but the folder.
#include <iosfwd>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "stablebc/runner/data_plan.h"
#include "stablebc/runner/reproduce.h"
#include "stablebc/runner/run_record.h"
#include "stablebc/tasks/task.h"

namespace stablebc::experiments {

/// Writes jobs.txt, data.txt, slurm.sbatch, data.sbatch and submit.sh into
/// `options.emit_jobs` for the runs `todo` (`plans`: each algorithm's data
/// plan, which names the data a run needs), and says on `log` how to run them.
void write_job_lists(const tasks::Task& task, const ReproduceOptions& options, const std::vector<RunKey>& todo,
                     const std::map<std::string, std::unique_ptr<DataPlan>>& plans, std::ostream& log);

}  // namespace stablebc::experiments
