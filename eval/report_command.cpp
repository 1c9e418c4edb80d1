// `stablebc report`: the claims report of a results folder, from its run records alone.
#include <CLI/CLI.hpp>

#include <iostream>
#include <memory>

#include "src/cli/cli_support.h"
#include "src/cli/commands.h"
#include "stablebc/reports/paper_report.h"

namespace stablebc::cli {

void add_report_command(CLI::App& app) {
  auto o = std::make_shared<experiments::ReportOptions>();
  o->reference_dir = reference_data_dir();
  auto* cmd = app.add_subcommand(
      "report", "Write DIR/report.md and DIR/report.html: the paper's claims checked against the run records of a "
                "results folder (every task folder of DIR, or DIR as one task's folder)");
  cmd->add_option("--from", o->from, "Results folder, e.g. results/paper")->check(output_path())->required();
  cmd->add_option("--reference", o->reference_dir, "Folder of the paper's published curves (drawn dashed)")
      ->capture_default_str();
  cmd->callback([o] { experiments::write_report(*o, std::cout); });
}

}  // namespace stablebc::cli
