// stablebc: behavior cloning that stays stable under covariate shift.
// Parses the command line, runs one subcommand, and turns every error into one
// line on stderr with exit code 2 (bad arguments) or 1 (a failed run).
#include <CLI/CLI.hpp>
#include <c10/util/Exception.h>

#include <sys/resource.h>
#include <unistd.h>

#include <cstdlib>
#include <exception>
#include <fstream>
#include <iostream>
#include <new>
#include <string>

#include "src/cli/cli_support.h"
#include "src/cli/commands.h"
#include "stablebc/common/allocator.h"
#include "stablebc/common/atomic_file.h"
#include "stablebc/common/error.h"

namespace {

// Last resort for an exception that escapes where main cannot catch it (a
// destructor, a thread): one line and exit code 1 instead of abort's trace.
[[noreturn]] void on_terminate() {
  std::string what = "unexpected termination";
  if (const auto e = std::current_exception()) {
    try {
      std::rethrow_exception(e);
    } catch (const std::exception& err) {
      what = stablebc::one_line_message(err);
    } catch (...) {
      what = "unknown exception";
    }
  }
  std::cerr << "stablebc: error: " << what << "\n";
  std::_Exit(stablebc::cli::kExitFailure);
}

// Bytes this process maps now (VmSize), 0 if unknown.
uint64_t mapped_bytes() {
  std::ifstream statm("/proc/self/statm");
  uint64_t pages = 0;
  return statm >> pages ? pages * static_cast<uint64_t>(::sysconf(_SC_PAGESIZE)) : 0;
}

// The address-space limit (ulimit -v) in bytes, 0 if there is none.
uint64_t address_space_limit() {
  rlimit rl{};
  if (::getrlimit(RLIMIT_AS, &rl) != 0 || rl.rlim_cur == RLIM_INFINITY) return 0;
  return rl.rlim_cur;
}

// OpenBLAS maps its work buffers at its first call and, when the mapping
// fails, spins in blas_memory_alloc instead of failing. Measured here with
// 898 MB mapped at start: `train` on the intersection spins with 127 MB of
// room above that (ulimit -v 1,050,000 kB) and runs with 156 MB (1,080,000
// kB); with a margin for larger networks and batches, 256 MB is required.
constexpr uint64_t kBlasHeadroom = 256ull << 20;

// An empty string, or why this process cannot run under its address-space limit.
std::string address_space_problem() {
  const uint64_t limit = address_space_limit();
  if (limit == 0) return "";  // the usual case: no /proc read at start
  const uint64_t mapped = mapped_bytes();
  if (mapped == 0 || limit >= mapped + kBlasHeadroom) return "";
  return "the address-space limit (ulimit -v " + std::to_string(limit >> 10) + " kB) leaves " +
         std::to_string(limit > mapped ? (limit - mapped) >> 20 : 0) + " MB above the " +
         std::to_string(mapped >> 20) + " MB stablebc maps at start; OpenBLAS needs more for its buffers and "
         "would spin instead of failing: raise it to at least " + std::to_string((mapped + kBlasHeadroom) >> 10) +
         " kB";
}

}  // namespace

int main(int argc, char** argv) {
  std::set_terminate(on_terminate);
  stablebc::tune_allocator();
  stablebc::remove_temporaries_on_signal();
  CLI::App app{"stablebc: behavior cloning with the Stable-BC loss (Mehta et al., RA-L 2025)",
               "stablebc"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "stablebc " STABLEBC_VERSION);
  stablebc::cli::add_collect_command(app);
  stablebc::cli::add_train_command(app);
  stablebc::cli::add_predict_command(app);
  stablebc::cli::add_inspect_command(app);
  stablebc::cli::add_export_command(app);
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
  const bool asks_for_text = argc > 1 && (std::string(argv[argc - 1]) == "--help" || std::string(argv[1]) == "--help" ||
                                          std::string(argv[argc - 1]) == "-h" || std::string(argv[1]) == "--version");
  if (const auto problem = address_space_problem(); !problem.empty() && !asks_for_text) {
    std::cerr << "stablebc: error: " << problem << "\n";
    return stablebc::cli::kExitFailure;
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
    std::cerr << "stablebc: error: " << stablebc::one_line_message(e) << "\n";
    return stablebc::cli::kExitFailure;
  } catch (const std::bad_alloc&) {
    const uint64_t limit = address_space_limit();
    std::cerr << "stablebc: error: out of memory: an allocation failed with " << (mapped_bytes() >> 20)
              << " MB mapped" << (limit ? " under ulimit -v " + std::to_string(limit >> 10) + " kB" : std::string())
              << " and " << ((static_cast<uint64_t>(::sysconf(_SC_PHYS_PAGES)) * ::sysconf(_SC_PAGESIZE)) >> 20)
              << " MB in the machine; the data, batch or network is too large for it\n";
    return stablebc::cli::kExitFailure;
  } catch (const std::exception& e) {
    std::cerr << "stablebc: error: " << stablebc::one_line_message(e) << "\n";
    return stablebc::cli::kExitFailure;
  }
  return 0;
}
