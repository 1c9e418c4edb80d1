#include "stablebc/tasks/task.h"

#include <algorithm>

#include "stablebc/common/error.h"
#include "stablebc/tasks/air_hockey_task.h"
#include "stablebc/tasks/intersection_task.h"
#include "stablebc/tasks/quadrotor_task.h"
#include "stablebc/tasks/visual_task.h"

namespace stablebc::tasks {

datasets::Dataset Task::training_data(const std::string& algorithm, const datasets::Dataset& demos,
                                     uint64_t) const {
  check_algorithm(algorithm);
  return demos;
}

datasets::Dataset Task::collect_own(const std::string& algorithm, const std::vector<int64_t>&, uint64_t,
                                    const std::string&, int64_t, std::ostream*) const {
  throw UsageError("task " + name() + ": algorithm '" + algorithm + "' trains on the expert's demonstrations");
}

datasets::Dataset Task::collect_subject(int64_t, uint64_t, std::ostream*) const {
  throw UsageError("task " + name() + " has no subjects (people whose recordings are kept apart)");
}

datasets::Dataset Task::take_amount(const datasets::Dataset&, int64_t, uint64_t, const std::string&) const {
  throw UsageError("task " + name() + " does not draw its training data by amount (--seconds is for air_hockey)");
}

void Task::check_algorithm(const std::string& algorithm) const {
  const auto algs = algorithms();
  if (std::find(algs.begin(), algs.end(), algorithm) != algs.end()) return;
  std::string list;
  for (const auto& a : algs) list += (list.empty() ? "" : ", ") + a;
  throw UsageError("task " + name() + " has no algorithm '" + algorithm + "' (expected one of: " +
                   list + ")");
}

datasets::CsvLoadOptions Task::csv_options() const {
  datasets::CsvLoadOptions o;
  o.expect_nx = nx();
  o.expect_ny = ny();
  o.expect_nu = nu();
  return o;
}

void Task::check_policy(const models::ExportedPolicy& policy) const {
  policy.expect_dimensions(nx(), ny(), nu());
  const auto& task = policy.info().task;
  const auto known = task_list();
  if (task != name() && std::find(known.begin(), known.end(), task) != known.end())
    throw InputError(policy.path() + ": policy was exported for task '" + task + "', not '" + name() + "'");
}

std::vector<std::string> task_list() { return {"intersection", "quadrotor", "visual", "air_hockey"}; }

std::string task_names() {
  std::string s;
  for (const auto& t : task_list()) s += (s.empty() ? "" : ", ") + t;
  return s;
}

std::string resolve_ccil_variant(const std::string& algorithm, const std::string& ccil_dynamics) {
  if (ccil_dynamics == "known") return algorithm;
  if (ccil_dynamics != "learned")
    throw UsageError("--ccil-dynamics must be known or learned, got '" + ccil_dynamics + "'");
  if (algorithm == "ccil") return "ccil_learned";
  if (algorithm == "ccil_stable_bc") return "ccil_learned_stable_bc";
  return algorithm;
}

std::unique_ptr<Task> make_task(const std::string& name) {
  if (name == "intersection") return std::make_unique<IntersectionTask>();
  if (name == "quadrotor") return std::make_unique<QuadrotorTask>();
  if (name == "visual") return std::make_unique<VisualTask>();
  if (name == "air_hockey") return std::make_unique<AirHockeyTask>();
  throw UsageError("unknown task '" + name + "' (expected one of: " + task_names() + ")");
}

}  // namespace stablebc::tasks
