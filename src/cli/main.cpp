// stablebc: behavior cloning that stays stable under covariate shift.
// Parses the command line, runs one subcommand, and turns every error into one
// line on stderr with exit code 2 (bad arguments) or 1 (a failed run).
#include <CLI/CLI.hpp>
#include <c10/util/Exception.h>

#include <cstdlib>
#include <exception>
#include <iostream>

#include "src/cli/cli_support.h"
#include "src/cli/commands.h"
#include "stablebc/common/allocator.h"
#include "stablebc/common/error.h"

namespace {

// First line of a torch error: the rest is a C++ stack trace.
std::string first_line(const std::string& s) {
  const auto b = s.find_first_not_of(" \n");
  if (b == std::string::npos) return s;
  return s.substr(b, s.find('\n', b) - b);
}

// Last resort for an exception that escapes where main cannot catch it (a
// destructor, a thread): one line and exit code 1 instead of abort's trace.
[[noreturn]] void on_terminate() {
  std::string what = "unexpected termination";
  if (const auto e = std::current_exception()) {
    try {
      std::rethrow_exception(e);
    } catch (const c10::Error& err) {
      what = first_line(err.what_without_backtrace());
    } catch (const std::exception& err) {
      what = first_line(err.what());
    } catch (...) {
      what = "unknown exception";
    }
  }
  std::cerr << "stablebc: error: " << what << "\n";
  std::_Exit(stablebc::cli::kExitFailure);
}

}  // namespace

int main(int argc, char** argv) {
  std::set_terminate(on_terminate);
  stablebc::tune_allocator();
  CLI::App app{"stablebc: behavior cloning with the Stable-BC loss (Mehta et al., RA-L 2025)",
               "stablebc"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "stablebc " STABLEBC_VERSION);
  stablebc::cli::add_collect_command(app);
  stablebc::cli::add_train_command(app);
  stablebc::cli::add_predict_command(app);
  stablebc::cli::add_inspect_command(app);
  stablebc::cli::add_eval_command(app);
  stablebc::cli::add_reproduce_command(app);
  stablebc::cli::add_sweep_command(app);
  stablebc::cli::add_report_command(app);
  stablebc::cli::add_import_command(app);
  stablebc::cli::add_demo_command(app);
  // CLI11 reports a mistyped subcommand as a missing one; name it instead.
  if (argc > 1 && argv[1][0] != '-') {
    std::string names;
    bool known = false;
    for (const auto* sub : app.get_subcommands({})) {
      names += (names.empty() ? "" : ", ") + sub->get_name();
      known = known || sub->get_name() == argv[1];
    }
    if (!known) {
      std::cerr << "stablebc: error: unknown subcommand '" << argv[1] << "' (expected one of: " << names
                << ")\n";
      return stablebc::cli::kExitUsage;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "stablebc: error: " << e.what() << " (see stablebc --help)\n";
    return stablebc::cli::kExitUsage;
  } catch (const stablebc::UsageError& e) {
    std::cerr << "stablebc: error: " << e.what() << " (see stablebc --help)\n";
    return stablebc::cli::kExitUsage;
  } catch (const stablebc::InputError& e) {
    std::cerr << "stablebc: error: " << e.what() << "\n";
    return stablebc::cli::kExitFailure;
  } catch (const c10::Error& e) {
    std::cerr << "stablebc: error: " << first_line(e.what_without_backtrace()) << "\n";
    return stablebc::cli::kExitFailure;
  } catch (const std::exception& e) {
    std::cerr << "stablebc: error: " << first_line(e.what()) << "\n";
    return stablebc::cli::kExitFailure;
  }
  return 0;
}
