// `stablebc import`: bring data from the authors' Python reference (a JSON list
// of rows [x..., y..., u...]) into the native CSV format.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <iostream>
#include <memory>

#include "stablebc/datasets/csv_format.h"
#include "stablebc/datasets/rows_json.h"
#include "src/cli/cli_support.h"
#include "src/cli/commands.h"

namespace stablebc::cli {
namespace {

struct ImportArgs {
  std::string format = "rows-json";
  std::string in, out;
  datasets::RowsJsonLayout layout;
};

}  // namespace

void add_import_command(CLI::App& app) {
  auto a = std::make_shared<ImportArgs>();
  auto* cmd = app.add_subcommand("import", "Convert a dataset from another layout to native CSV");
  cmd->add_option("--format", a->format, "Input layout")
      ->check(CLI::IsMember({"rows-json"}))
      ->capture_default_str();
  cmd->add_option("--nx", a->layout.nx, "Robot state columns")->required()->check(positive());
  cmd->add_option("--ny", a->layout.ny, "Environment state columns")
      ->check(non_negative())
      ->capture_default_str();
  cmd->add_option("--nu", a->layout.nu, "Action columns")->required()->check(positive());
  cmd->add_option("--steps-per-episode", a->layout.steps_per_episode,
                  "Group consecutive rows into episodes of this length (0: one row each)")
      ->check(non_negative())
      ->capture_default_str();
  cmd->add_option("input", a->in, "Input file")->required();
  cmd->add_option("output", a->out, "Output CSV")->check(output_path())->required();
  cmd->callback([a] {
    const auto data = datasets::load_rows_json(a->in, a->layout);
    datasets::save_csv(data, a->out);
    std::cout << fmt::format("imported {} rows ({} episodes) from {} into {}\n", data.size(),
                             data.num_episodes(), a->in, a->out);
  });
}

}  // namespace stablebc::cli
