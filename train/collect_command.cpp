// `stablebc collect`: expert demonstrations of a task in the native dataset format.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "stablebc/datasets/csv_format.h"
#include "stablebc/runner/task_data_file.h"
#include "src/cli/cli_support.h"
#include "src/cli/commands.h"
#include "stablebc/common/error.h"
#include "stablebc/tasks/task.h"

namespace stablebc::cli {
namespace {

struct CollectArgs {
  std::string task = "intersection";
  int64_t demos = 10;
  int64_t player = 0, seconds = 0;  // air hockey
  uint64_t seed = 0;
  std::string out, contact_sheet, format = "csv";
};

// The demonstrations as a robomimic file: the task's observation keys, its
// dimensions and the collection's settings as env_args.
void save_robomimic(const tasks::Task& task, const CollectArgs& a, const datasets::Dataset& data) {
  nlohmann::ordered_json kwargs = {{"seed", a.seed}};
  if (task.subject_recordings()) {
    kwargs["player"] = std::max<int64_t>(a.player, 1);
    kwargs["seconds"] = a.seconds > 0 ? a.seconds : task.subject_recordings()->recording_amount();
  } else {
    kwargs["demos"] = a.demos;
  }
  kwargs["written_by"] = "stablebc collect " STABLEBC_VERSION;
  experiments::save_task_data(task, data, experiments::DataFileFormat::kRobomimic, a.out, kwargs.dump());
}

void run_collect(const CollectArgs& a) {
  const auto task = tasks::make_task(a.task);
  const auto* preview = task->data_preview();
  if (!a.contact_sheet.empty() && !preview)  // before any work is done or written
    throw UsageError("--contact-sheet is for --task visual (its goal images)");
  const auto* subjects = task->subject_recordings();
  if ((a.player > 0 || a.seconds > 0) && !subjects)
    throw UsageError("--player and --seconds are for --task air_hockey (its players' recordings)");
  const auto start = std::chrono::steady_clock::now();
  const auto data = subjects ? subjects->record_subject(std::max<int64_t>(a.player, 1) - 1,
                                                        a.seconds > 0 ? a.seconds : subjects->recording_amount(),
                                                        a.seed, &std::cout)
                             : task->collect(a.demos, a.seed, &std::cout);
  if (a.format == "robomimic") {
    save_robomimic(*task, a, data);
  } else {
    datasets::save_csv(data, a.out);
  }
  if (!a.contact_sheet.empty()) {
    preview->write_preview(data, a.contact_sheet);
    std::cout << "wrote " << a.contact_sheet << "\n";
  }
  std::cout << fmt::format("{}: {} episodes, {} rows -> {} ({:.1f} s)\n", task->name(), data.num_episodes(),
                           data.size(), a.out,
                           std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
}

}  // namespace

void add_collect_command(CLI::App& app) {
  auto a = std::make_shared<CollectArgs>();
  auto* cmd = app.add_subcommand("collect", "Collect expert demonstrations of a task");
  cmd->add_option("--task", a->task, "Task")->check(CLI::IsMember(tasks::task_list()))->capture_default_str();
  cmd->add_option("--demos,--points", a->demos, "Demonstrations (visual: independent points)")
      ->check(positive())->capture_default_str();
  cmd->add_option("--player", a->player, "Air hockey: which player records (1-10; default 1)")
      ->check(CLI::Range(1, 10));
  cmd->add_option("--seconds", a->seconds, "Air hockey: seconds of play at 20 Hz (default 150)")->check(positive());
  cmd->add_option("--contact-sheet", a->contact_sheet, "Visual: write a PNG of example goal images")
      ->check(output_path());
  cmd->add_option("--seed", a->seed, "Seed")->check(seed_value())->capture_default_str();
  cmd->add_option("--format", a->format, "Output layout: the native CSV, or a robomimic HDF5 file")
      ->check(CLI::IsMember({"csv", "robomimic"}))
      ->capture_default_str();
  cmd->add_option("--out", a->out, "Output file (CSV, or HDF5 with --format robomimic)")
      ->check(output_path())
      ->required();
  cmd->callback([a] { run_collect(*a); });
}

}  // namespace stablebc::cli
