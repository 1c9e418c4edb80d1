#include "stablebc/tasks/task.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include "stablebc/common/error.h"
#include "stablebc/tasks/air_hockey_task.h"
#include "stablebc/tasks/arm_task.h"
#include "stablebc/tasks/intersection_task.h"
#include "stablebc/tasks/quadrotor_task.h"
#include "stablebc/tasks/visual_task.h"

namespace stablebc::tasks {

Draw parse_draw(const std::string& name) {
  if (name == "with_replacement") return Draw::kWithReplacement;
  if (name == "without_replacement") return Draw::kWithoutReplacement;
  throw UsageError("unknown draw '" + name + "' (expected with_replacement or without_replacement)");
}

std::string to_string(Draw draw) {
  return draw == Draw::kWithReplacement ? "with_replacement" : "without_replacement";
}

Task::Task(TaskInfo info) : info_(std::move(info)) {
  for (const auto& a : info_.algorithms) algorithms::find_algorithm(a);  // registered, or a bug here
  for (const auto& a : info_.default_algorithms)
    if (std::find(info_.algorithms.begin(), info_.algorithms.end(), a) == info_.algorithms.end())
      throw InternalError("task " + info_.name + ": default algorithm '" + a + "' is not one it offers");
}

const std::vector<std::string>& Task::default_algorithms() const {
  return info_.default_algorithms.empty() ? info_.algorithms : info_.default_algorithms;
}

std::vector<int> Task::test_cases() const {
  std::vector<int> ids;
  for (const auto& t : info_.tests) ids.push_back(t.id);
  return ids;
}

const TestCondition& Task::test(int test_case) const {
  for (const auto& t : info_.tests)
    if (t.id == test_case) return t;
  std::string list;
  for (const auto& t : info_.tests) list += (list.empty() ? "" : ", ") + std::to_string(t.id);
  throw UsageError("task " + name() + " has test cases " + list + "; got " + std::to_string(test_case));
}

const algorithms::Algorithm& Task::algorithm(const std::string& name) const {
  const auto& algs = info_.algorithms;
  if (std::find(algs.begin(), algs.end(), name) != algs.end()) return algorithms::find_algorithm(name);
  std::string list;
  for (const auto& a : algs) list += (list.empty() ? "" : ", ") + a;
  throw UsageError("task " + this->name() + " has no algorithm '" + name + "' (expected one of: " + list + ")");
}

training::TrainRunConfig Task::train_config(const std::string& name) const {
  const auto& alg = algorithm(name);
  auto c = train_defaults();
  alg.configure(c);
  return c;
}

datasets::Dataset Task::training_data(const std::string& name, const datasets::Dataset& demos,
                                      uint64_t seed) const {
  return algorithm(name).training_data(demos, seed, info_.data_context);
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

double Task::estimated_run_seconds(const std::string& name, int64_t amount) const {
  const auto& alg = algorithm(name);
  const auto& c = info_.cost;
  const double bc = c.a + c.b * std::pow(static_cast<double>(amount) * alg.row_factor, c.p);
  return bc * (alg.loss == algorithms::Loss::kStableBC ? c.stable_bc : 1.0) * alg.relative_cost;
}

namespace {

// The registry: one line per task, in the paper's order (tables and figures
// follow it). A new task is its files and one line here.
struct TaskEntry {
  const char* name;
  std::unique_ptr<Task> (*make)();
};

template <class T>
std::unique_ptr<Task> make() {
  return std::make_unique<T>();
}

constexpr TaskEntry kTasks[] = {
    {"intersection", make<IntersectionTask>},
    {"quadrotor", make<QuadrotorTask>},
    {"visual", make<VisualTask>},
    {"air_hockey", make<AirHockeyTask>},
    // Beyond the paper: the project's own arm task, in its two control modes.
    {"arm", [] { return std::unique_ptr<Task>(std::make_unique<ArmTask>(envs::ArmMode::kVelocity)); }},
    {"arm_acceleration", [] { return std::unique_ptr<Task>(std::make_unique<ArmTask>(envs::ArmMode::kAcceleration)); }},
};

}  // namespace

std::vector<std::string> task_list() {
  std::vector<std::string> names;
  for (const auto& t : kTasks) names.emplace_back(t.name);
  return names;
}

std::string task_names() {
  std::string s;
  for (const auto& t : task_list()) s += (s.empty() ? "" : ", ") + t;
  return s;
}

std::unique_ptr<Task> make_task(const std::string& name) {
  for (const auto& t : kTasks)
    if (name == t.name) return t.make();
  throw UsageError("unknown task '" + name + "' (expected one of: " + task_names() + ")");
}

}  // namespace stablebc::tasks
