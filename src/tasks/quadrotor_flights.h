#pragma once
/// \file
/// Expert flights of the quadrotor task: the MPPI expert flown from seeded
/// starts, optionally with DART's noise on the executed action, collected into
/// the shared dataset format. Used by `collect`, DART and the tests.
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "stablebc/datasets/dataset.h"
#include "stablebc/envs/quadrotor_room.h"
#include "stablebc/experts/mppi.h"

namespace stablebc::tasks {

struct QuadrotorTaskConfig {
  envs::QuadrotorRoomConfig room;
  experts::MppiOptions mppi;
  /// Test-time noise on the applied action: std = test_noise * (1, 0.4, 0.4).
  /// The noisy action is clipped to the actuator bounds again (they are physical).
  double test_noise = 0.1;
  /// An expert that fails this many starts in a row means something is broken:
  /// collection stops with an error instead of looping.
  int64_t max_failures_in_a_row = 20;
};

/// One flight of the MPPI expert from the start drawn for (seed, demo, attempt).
/// With a non-empty noise_chol (3x3 lower-triangular Cholesky factor, row
/// major), the executed action is the expert's plus N(0, L L^T) noise (DART);
/// the stored label is always the expert's intended action.
struct ExpertFlight {
  std::vector<envs::QuadState> states;    ///< one per control step
  std::vector<envs::QuadAction> actions;  ///< the expert's intended actions
  envs::FlightStatus status = envs::FlightStatus::kFlying;
};
ExpertFlight fly_expert(const QuadrotorTaskConfig& config, uint64_t seed, uint64_t demo, uint64_t attempt,
                        const std::vector<double>& noise_chol = {});

/// Successful flights for demos [first, first + count): demo d flies from
/// attempt 0 of demo d and, after a failure, from new starts (attempts 1, 2, ...) until
/// it reaches the goal. Progress lines go to `log` (may be null).
struct FlightCollector {
  const QuadrotorTaskConfig& config;
  uint64_t seed;
  std::vector<double> noise_chol;  ///< empty: no noise
  std::ostream* log;
  std::string label;               ///< prefix of progress lines
  int64_t attempts = 0, successes = 0;

  void run(int64_t first, int64_t count, int64_t total, std::vector<ExpertFlight>& out);
};

/// Rows (x = state, u = intended action, no y), one episode per flight.
datasets::Dataset flights_to_dataset(const std::vector<ExpertFlight>& flights);

}  // namespace stablebc::tasks
