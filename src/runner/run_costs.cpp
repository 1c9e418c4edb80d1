#include "stablebc/runner/run_costs.h"

#include "stablebc/tasks/task.h"

namespace stablebc::experiments {

double RunCosts::model(const RunKey& key) const { return task_.estimated_run_seconds(key.algorithm, key.amount); }

void RunCosts::measured(const RunKey& key, double seconds) {
  const double modelled = model(key);
  for (Sum* s : {&of_run_[{key.algorithm, key.amount}], &of_algorithm_[key.algorithm], &all_}) {
    s->measured += seconds;
    s->modelled += modelled;
    ++s->runs;
  }
}

double RunCosts::seconds(const RunKey& key) const {
  if (const auto it = of_run_.find({key.algorithm, key.amount}); it != of_run_.end())
    return it->second.measured / it->second.runs;
  const auto scaled = [&](const Sum& s) { return s.modelled > 0 ? model(key) * s.measured / s.modelled : model(key); };
  if (const auto it = of_algorithm_.find(key.algorithm); it != of_algorithm_.end()) return scaled(it->second);
  return scaled(all_);
}

}  // namespace stablebc::experiments
