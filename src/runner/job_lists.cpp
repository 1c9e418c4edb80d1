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

// A Slurm array over the lines of `list`: task i runs line i + STABLEBC_JOB_OFFSET,
// so that submit.sh can cover a list longer than one array may be with several.
std::string array_script(const std::string& dir, const std::string& list, size_t count, size_t per_array,
                         const std::string& what) {
  if (count == 0) return "#!/bin/sh\n# " + what + ": nothing to do.\nexit 0\n";
  return fmt::format("#!/bin/sh\n"
                     "# {}: one Slurm array task per line of {}, one CPU each; submit.sh\n"
                     "# covers the {} lines in arrays of at most {}, each with its STABLEBC_JOB_OFFSET.\n"
                     "#SBATCH --job-name=stablebc-{}\n"
                     "#SBATCH --array=1-{}\n"
                     "#SBATCH --ntasks=1\n"
                     "#SBATCH --cpus-per-task=1\n"
                     "#SBATCH --output={}/logs/{}-%A-%a.out\n"
                     "line=$(sed -n \"$((SLURM_ARRAY_TASK_ID + ${{STABLEBC_JOB_OFFSET:-0}}))p\" {})\n"
                     "exec sh -c \"$line\"\n",
                     what, list, count, per_array, fs::path(list).stem().string(), std::min(count, per_array),
                     shell_quote(dir), fs::path(list).stem().string(), shell_quote(list));
}

// The sbatch lines that submit `count` lines of `script` in arrays of at most
// `per_array`, each job's id appended to the shell variable `ids`.
std::string submit_arrays(const std::string& script, size_t count, size_t per_array, const std::string& dependency,
                          const std::string& ids) {
  std::string out;
  for (size_t offset = 0; offset < count; offset += per_array)
    out += fmt::format("id=$(sbatch --parsable{} --array=1-{} --export=ALL,STABLEBC_JOB_OFFSET={} {})\n"
                       "{}=\"${}:${{id%%;*}}\"\n",  // --parsable may append ";cluster"
                       dependency, std::min(per_array, count - offset), offset, script, ids, ids);
  return out;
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
  // Slurm refuses an array index >= MaxArraySize: 1..max-1 per array.
  const auto per_array = static_cast<size_t>(std::max<int64_t>(1, o.max_array_size - 1));
  write_text_atomically(dir + "/data.sbatch",
                        array_script(dir, dir + "/data.txt", data_count, per_array, "data collection"));
  write_text_atomically(dir + "/slurm.sbatch", array_script(dir, dir + "/jobs.txt", todo.size(), per_array, "the runs"));
  // The data first; the runs once every data array has succeeded (afterok:ID:ID...).
  std::string submit = "#!/bin/sh\n# The data first, the runs once every data task has succeeded.\nset -e\ndata=\nruns=\n";
  submit += submit_arrays(shell_quote(dir) + "/data.sbatch", data_count, per_array, "", "data");
  const std::string after = data_count == 0 ? "" : " --dependency=afterok${data}";
  submit += submit_arrays(shell_quote(dir) + "/slurm.sbatch", todo.size(), per_array, after, "runs");
  submit += "echo \"submitted: data${data:-: none}, runs${runs}\"\n";
  write_text_atomically(dir + "/submit.sh", submit);
  const size_t arrays = (todo.size() + per_array - 1) / per_array;
  log << fmt::format("[reproduce] {} runs left of task {} in {}: job lists in {}\n"
                     "  GNU parallel:  parallel -j N < {}/data.txt && parallel -j N < {}/jobs.txt\n"
                     "  Slurm:         sh {}/submit.sh      ({} of at most {} tasks: MaxArraySize {})\n"
                     "  then gather:   {} reproduce --config {} --out {}\n",
                     todo.size(), task.name(), o.out_dir, dir, dir, dir, dir,
                     arrays == 1 ? std::string("one array") : fmt::format("{} arrays", arrays), per_array,
                     o.max_array_size, o.executable,
                     ExperimentFolder(o.out_dir).marker(), o.out_dir);
}

}  // namespace stablebc::experiments
