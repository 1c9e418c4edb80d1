#pragma once
// Each subcommand of `stablebc` registers itself on the top-level app; the
// implementations live in train/ and eval/ (thin front ends over the library).
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace stablebc::cli {

void add_train_command(CLI::App& app);
void add_import_command(CLI::App& app);
void add_demo_command(CLI::App& app);
void add_predict_command(CLI::App& app);
void add_inspect_command(CLI::App& app);
void add_export_command(CLI::App& app);
void add_collect_command(CLI::App& app);
void add_eval_command(CLI::App& app);
void add_reproduce_command(CLI::App& app);
void add_sweep_command(CLI::App& app);
void add_report_command(CLI::App& app);

/// The deployable forms `stablebc export --format` and `train --export` write.
const std::vector<std::string>& export_formats();
/// Writes the exported policy `policy_pt` in `format` to `out` and prints a
/// line saying so (export_command.cpp).
void write_deployable(const std::string& policy_pt, const std::string& format, const std::string& out);

}  // namespace stablebc::cli
