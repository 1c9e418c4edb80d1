#include "stablebc/tasks/quadrotor_flights.h"

#include <fmt/format.h>
#include <torch/types.h>

#include <chrono>
#include <ostream>

#include "stablebc/common/error.h"
#include "stablebc/common/normal.h"
#include "stablebc/common/random.h"

namespace stablebc::tasks {
ExpertFlight fly_expert(const QuadrotorTaskConfig& config, uint64_t seed, uint64_t demo, uint64_t attempt,
                        const std::vector<double>& noise_chol) {
  auto start_rng = make_rng(seed, SeedPurpose::kFlightStart, {demo, attempt});
  auto noise_rng = make_rng(seed, SeedPurpose::kFlightNoise, {demo, attempt});
  envs::QuadrotorRoom room(config.room);
  room.reset(start_rng);
  experts::MppiExpert expert(config.room, config.mppi, derive_seed(seed, SeedPurpose::kMppi, {demo, attempt}));
  ExpertFlight f;
  while (!room.done()) {
    const auto a = expert.act(room.state());
    f.states.push_back(room.state());
    f.actions.push_back(a);
    auto executed = a;
    if (!noise_chol.empty()) {
      const double e[3] = {standard_normal(noise_rng), standard_normal(noise_rng), standard_normal(noise_rng)};
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j <= i; ++j) executed[i] += noise_chol[3 * i + j] * e[j];
    }
    room.step(executed);  // clipped to the bounds inside
  }
  f.status = room.status();
  return f;
}

void FlightCollector::run(int64_t first, int64_t count, int64_t total, std::vector<ExpertFlight>& out) {
  const auto start = std::chrono::steady_clock::now();
  for (int64_t d = first; d < first + count; ++d) {
    int64_t failures = 0;
    while (true) {
      auto f = fly_expert(config, seed, static_cast<uint64_t>(d), static_cast<uint64_t>(failures), noise_chol);
      ++attempts;
      if (f.status == envs::FlightStatus::kReached) {
        ++successes;
        out.push_back(std::move(f));
        break;
      }
      if (log)
        *log << fmt::format("[{}] demo {}: expert flight failed ({}) after {} steps; new start\n", label,
                            d + 1, envs::to_string(f.status), f.states.size());
      if (++failures >= config.max_failures_in_a_row)
        throw InputError(fmt::format("{}: the expert failed {} starts in a row at demo {}; check the "
                                     "task's MPPI settings",
                                     label, failures, d + 1));
    }
    if (log) {
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      const double per = s / static_cast<double>(d - first + 1);
      *log << fmt::format("[{}] demo {}/{}: {} steps, expert success {}/{} ({:.1f}%), {:.1f} s/demo, eta {:.0f} s\n",
                          label, d + 1, total, out.back().states.size(), successes, attempts,
                          100.0 * static_cast<double>(successes) / static_cast<double>(attempts), per,
                          per * static_cast<double>(first + count - d - 1));
      log->flush();
    }
  }
}

datasets::Dataset flights_to_dataset(const std::vector<ExpertFlight>& flights) {
  int64_t n = 0;
  for (const auto& f : flights) n += static_cast<int64_t>(f.states.size());
  auto x = torch::empty({n, 6}, torch::kFloat64), u = torch::empty({n, 3}, torch::kFloat64);
  double *xp = x.data_ptr<double>(), *up = u.data_ptr<double>();
  std::vector<int64_t> episode, t;
  episode.reserve(static_cast<size_t>(n));
  t.reserve(static_cast<size_t>(n));
  int64_t r = 0;
  for (size_t e = 0; e < flights.size(); ++e)
    for (size_t k = 0; k < flights[e].states.size(); ++k, ++r) {
      for (int i = 0; i < 6; ++i) xp[6 * r + i] = flights[e].states[k][i];
      for (int i = 0; i < 3; ++i) up[3 * r + i] = flights[e].actions[k][i];
      episode.push_back(static_cast<int64_t>(e));
      t.push_back(static_cast<int64_t>(k));
    }
  return datasets::make_dataset(x, torch::empty({n, 0}, torch::kFloat64), u, episode, t);
}

}  // namespace stablebc::tasks
