#pragma once
// Each subcommand of `stablebc` registers itself on the top-level app; the
// implementations live in train/ and eval/ (thin front ends over the library).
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

}  // namespace stablebc::cli
