// `stablebc import`: bring data from the authors' Python reference (a JSON list
// of rows [x..., y..., u...]) or an HDF5 file of robomimic, D4RL or Minari into
// the native CSV format.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <iostream>
#include <memory>

#include "stablebc/datasets/csv_format.h"
#include "stablebc/datasets/rows_json.h"
#include "stablebc/common/error.h"
#include "stablebc/sources/data_source.h"
#include "src/cli/cli_support.h"
#include "src/cli/commands.h"

namespace stablebc::cli {
namespace {

struct ImportArgs {
  DataFileArgs file;
  std::string in, out;
  int64_t demos = 0;
  datasets::RowsJsonLayout layout;
};

}  // namespace

void add_import_command(CLI::App& app) {
  auto a = std::make_shared<ImportArgs>();
  auto* cmd = app.add_subcommand(
      "import", "Convert a dataset (the reference's rows-json, or robomimic, D4RL, Minari HDF5) to native CSV");
  add_data_file_options(*cmd, a->file);
  cmd->add_option("--nx", a->layout.nx, "rows-json: robot state columns")->check(positive());
  cmd->add_option("--ny", a->layout.ny, "rows-json: environment state columns")
      ->check(non_negative())
      ->capture_default_str();
  cmd->add_option("--nu", a->layout.nu, "rows-json: action columns")->check(positive());
  cmd->add_option("--steps-per-episode", a->layout.steps_per_episode,
                  "rows-json: group consecutive rows into episodes of this length (0: one row each)")
      ->check(non_negative())
      ->capture_default_str();
  cmd->add_option("--demos", a->demos, "Only the first N demonstrations")->check(positive());
  cmd->add_option("input", a->in, "Input file")->required();
  cmd->add_option("output", a->out, "Output CSV")->check(output_path())->required();
  cmd->callback([a] {
    auto source = data_source(a->in, a->file, a->demos);
    source.rows_json = a->layout;
    if (source.format == sources::Format::kAuto && !sources::is_hdf5_file(a->in))
      source.format = sources::Format::kRowsJson;  // what import converted before HDF5
    if (source.format == sources::Format::kCsv) throw UsageError("import: the input is already CSV");
    const auto loaded = load_data_file(source, {});
    datasets::save_csv(loaded.data, a->out);
    std::cout << fmt::format("imported {} rows ({} episodes) from {} ({}) into {}\n", loaded.data.size(),
                             loaded.data.num_episodes(), a->in, sources::to_string(loaded.format), a->out);
  });
}

}  // namespace stablebc::cli
