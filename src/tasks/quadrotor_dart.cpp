// DART for the quadrotor (spec section 2), on the shared rounds of
// tasks/dart_rounds.h: the learner's actions are clamped to the actuator
// bounds before they are compared with the expert's.
#include <fmt/format.h>
#include <torch/types.h>

#include <algorithm>
#include <ostream>

#include "stablebc/tasks/dart_rounds.h"
#include "stablebc/tasks/quadrotor_task.h"

namespace stablebc::tasks {
namespace {

void clamp_to_bounds(const QuadrotorTaskConfig& c, torch::Tensor& pred) {
  const auto lo = c.room.lower_bound(), hi = c.room.upper_bound();
  pred = torch::stack({pred.select(1, 0).clamp(lo[0], hi[0]), pred.select(1, 1).clamp(lo[1], hi[1]),
                       pred.select(1, 2).clamp(lo[2], hi[2])},
                      1)
             .contiguous();
}

}  // namespace

std::array<double, 9> dart_noise_covariance(models::Policy learner, const QuadrotorTaskConfig& config,
                                            const datasets::Dataset& data) {
  auto pred = learner_actions(std::move(learner), data);
  clamp_to_bounds(config, pred);
  const auto sigma = dart_disagreement(pred, data);
  std::array<double, 9> out{};
  std::copy(sigma.begin(), sigma.end(), out.begin());
  return out;
}

std::vector<int64_t> QuadrotorTask::rounds_for(int64_t demos) const { return dart_rounds_for(default_demos(), demos); }

datasets::Dataset QuadrotorTask::collect_rounds(const std::vector<int64_t>& rounds, uint64_t seed,
                                                const std::string& work_dir, int64_t learner_epochs,
                                                std::ostream* log) const {
  std::vector<ExpertFlight> flights;
  DartRounds dart;
  dart.collect = [&](int64_t first, int64_t count, const std::vector<double>& chol, const std::string& label) {
    FlightCollector collector{c_, seed, chol, log, label};
    collector.run(first, count, rounds.back(), flights);
    if (log)
      *log << fmt::format("[{}] expert success {}/{}\n", label, collector.successes, collector.attempts);
    return flights_to_dataset(flights);
  };
  dart.as_executed = [&](torch::Tensor& pred) { clamp_to_bounds(c_, pred); };
  return run_dart_rounds(*this, dart, rounds, seed, work_dir, learner_epochs, log);
}

}  // namespace stablebc::tasks
