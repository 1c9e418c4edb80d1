#include <algorithm>

#include "stablebc/algorithms/algorithm.h"
#include "stablebc/common/error.h"
#include "stablebc/common/seed.h"

namespace stablebc::algorithms {

// Each algorithm's descriptor is defined in its own file in this folder.
#define STABLEBC_ALGORITHMS(X) \
  X(bc)                        \
  X(stable_bc)                 \
  X(stable_bc_no_a2)           \
  X(stable_bc_discrete)        \
  X(ccil)                      \
  X(ccil_stable_bc)            \
  X(ccil_learned)              \
  X(ccil_learned_stable_bc)    \
  X(dart)                      \
  X(bc_state_noise)

#define STABLEBC_DECLARE(name) Algorithm name();
STABLEBC_ALGORITHMS(STABLEBC_DECLARE)
#undef STABLEBC_DECLARE

const std::vector<Algorithm>& all_algorithms() {
#define STABLEBC_ENTRY(name) name(),
  static const std::vector<Algorithm> registry = {STABLEBC_ALGORITHMS(STABLEBC_ENTRY)};
#undef STABLEBC_ENTRY
  return registry;
}

const Algorithm& find_algorithm(const std::string& name) {
  const auto& all = all_algorithms();
  const auto it = std::find_if(all.begin(), all.end(), [&](const Algorithm& a) { return a.name == name; });
  if (it != all.end()) return *it;
  std::string list;
  for (const auto& a : all) list += (list.empty() ? "" : ", ") + a.name;
  throw UsageError("unknown algorithm '" + name + "' (expected one of: " + list + ")");
}

std::string with_ccil_dynamics(const std::string& name, const std::string& ccil_dynamics) {
  if (ccil_dynamics != "known" && ccil_dynamics != "learned")
    throw UsageError("--ccil-dynamics must be known or learned, got '" + ccil_dynamics + "'");
  if (ccil_dynamics == "known") return name;
  const auto& all = all_algorithms();
  const auto it = std::find_if(all.begin(), all.end(), [&](const Algorithm& a) { return a.name == name; });
  // An unknown name is left for the task to reject, with the task's list.
  return it != all.end() && !it->learned_dynamics_variant.empty() ? it->learned_dynamics_variant : name;
}

void Algorithm::configure(training::TrainRunConfig& c) const {
  c.loss = loss;
  c.algorithm = name;
  if (adjust) adjust(c);
}

datasets::Dataset Algorithm::training_data(const datasets::Dataset& demos, uint64_t seed,
                                           const DataContext& context) const {
  return transform ? transform(demos, derive_seed(seed, SeedPurpose::kDataTransform), context) : demos;
}

}  // namespace stablebc::algorithms
