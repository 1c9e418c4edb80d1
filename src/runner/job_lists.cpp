#include "stablebc/runner/job_lists.h"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <ostream>
#include <set>

#include "stablebc/common/atomic_file.h"
#include "stablebc/common/shell_quote.h"
#include "stablebc/runner/experiment_folder.h"
#include "stablebc/runner/grid_run.h"

namespace stablebc::experiments {
namespace fs = std::filesystem;

namespace {

// The run's command as a job: from any directory, with the binary's path.
std::string job_line(const std::string& task, const ReproduceOptions& o, const RunKey& key, bool data_only) {
  auto command = run_command(task, o, key);
  command = shell_quote(o.executable) + command.substr(std::string("stablebc").size());
  if (data_only) command += " --data-only";
  return "cd " + shell_quote(fs::absolute(o.out_dir).lexically_normal().string()) + " && " + command + "\n";
}

std::string array_script(const std::string& dir, const std::string& list, size_t count, const std::string& what) {
  if (count == 0) return "#!/bin/sh\n# " + what + ": nothing to do.\nexit 0\n";
  return fmt::format("#!/bin/sh\n"
                     "# {}: one Slurm array task per line of {}, one CPU each.\n"
                     "#SBATCH --job-name=stablebc-{}\n"
                     "#SBATCH --array=1-{}\n"
                     "#SBATCH --ntasks=1\n"
                     "#SBATCH --cpus-per-task=1\n"
                     "#SBATCH --output={}/logs/{}-%a.out\n"
                     "line=$(sed -n \"${{SLURM_ARRAY_TASK_ID}}p\" {})\n"
                     "exec sh -c \"$line\"\n",
                     what, list, fs::path(list).stem().string(), count, shell_quote(dir),
                     fs::path(list).stem().string(), shell_quote(list));
}

}  // namespace

void write_job_lists(const tasks::Task& task, const ReproduceOptions& o, const std::vector<RunKey>& todo,
                     const std::map<std::string, std::unique_ptr<DataPlan>>& plans, std::ostream& log) {
  const std::string dir = fs::absolute(o.emit_jobs).lexically_normal().string();
  ensure_directory(dir + "/logs");
  std::string jobs, data;
  std::set<std::string> data_ids;
  size_t data_count = 0;
  for (const auto& key : todo) {
    jobs += job_line(task.name(), o, key, false);
    auto id = plans.at(key.algorithm)->data_id(key);
    if (task.info().trains_encoder) id += "+" + ExperimentFolder::prepared_name(key);
    if (data_ids.insert(id).second) data += job_line(task.name(), o, key, true), ++data_count;
  }
  write_text_atomically(dir + "/jobs.txt", jobs);
  write_text_atomically(dir + "/data.txt", data);
  write_text_atomically(dir + "/data.sbatch", array_script(dir, dir + "/data.txt", data_count, "data collection"));
  write_text_atomically(dir + "/slurm.sbatch", array_script(dir, dir + "/jobs.txt", todo.size(), "the runs"));
  const std::string submit =
      data_count == 0 ? fmt::format("#!/bin/sh\nset -e\nsbatch {}/slurm.sbatch\n", shell_quote(dir))
                      : fmt::format("#!/bin/sh\n# The data first, the runs once every data task has succeeded.\n"
                                    "set -e\ndata=$(sbatch --parsable {0}/data.sbatch)\n"
                                    "sbatch --dependency=afterok:${{data%%;*}} {0}/slurm.sbatch\n",
                                    shell_quote(dir));
  write_text_atomically(dir + "/submit.sh", submit);
  log << fmt::format("[reproduce] {} runs left of task {} in {}: job lists in {}\n"
                     "  GNU parallel:  parallel -j N < {}/data.txt && parallel -j N < {}/jobs.txt\n"
                     "  Slurm:         sh {}/submit.sh      (or sbatch {}/slurm.sbatch alone)\n"
                     "  then gather:   {} reproduce --config {} --out {}\n",
                     todo.size(), task.name(), o.out_dir, dir, dir, dir, dir, dir, o.executable,
                     ExperimentFolder(o.out_dir).marker(), o.out_dir);
}

}  // namespace stablebc::experiments
