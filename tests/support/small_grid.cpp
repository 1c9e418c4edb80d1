#include "tests/support/small_grid.h"

#include <filesystem>

#include "tests/support/test_support.h"

namespace stablebc::testing {

experiments::ReproduceOptions small_grid(const std::string& out) {
  experiments::ReproduceOptions o;
  o.demos = {2};
  o.reps = 2;
  o.algorithms = {"bc", "stable_bc"};
  o.jobs = 2;
  o.out_dir = out;
  o.rollouts = 3;
  o.epochs = 3;
  return o;
}

void damage_checkpoint(const std::string& run_dir) {
  std::filesystem::create_directories(run_dir);
  write_file(run_dir + "/checkpoint.pt", "not a checkpoint");
}

}  // namespace stablebc::testing
