#pragma once
/// \file
/// The quadrotor's expert (spec section 2): model-predictive path integral
/// control. Each control step samples `samples` perturbed action sequences
/// around a warm-started nominal one (sample 0 unperturbed), rolls them out
/// through the known dynamics for `horizon` steps, and moves the nominal to the
/// exp(-cost / temperature)-weighted mean of the samples.
///
/// The rollouts run in single precision on structure-of-arrays buffers (Eigen
/// arrays, vectorised), in fixed chunks of samples spread over OpenMP threads.
/// Each chunk draws from its own stream keyed by (seed, step, chunk), so the
/// result does not depend on the number of threads.
#include <cstdint>
#include <vector>

#include "stablebc/envs/quadrotor_room.h"

namespace stablebc::experts {

struct MppiOptions {
  int64_t horizon = 50;
  int64_t samples = 5000;                          ///< including the unperturbed nominal
  std::array<double, 3> noise_std = {0.5, 0.2, 0.2};  ///< per action dimension
  double temperature = 1.0;                        ///< lambda of the weights exp(-S / lambda)
  /// Cost of a rollout, summed over the horizon (evaluated at each next state):
  ///   w_goal * |p - goal| + w_obstacle * exp(-sharpness * min(obstacle clearance, wall distance))
  ///   + w_control * |(u - hover) / (1, max_angle, max_angle)|^2
  double w_goal = 1.5, w_obstacle = 10.0, sharpness = 10.0, w_control = 0.01;
  int64_t chunk = 500;  ///< samples per work unit; part of the random streams' definition
};

class MppiExpert {
 public:
  MppiExpert(envs::QuadrotorRoomConfig room, MppiOptions options, uint64_t seed);

  /// Nominal sequence back to hover and the step counter (hence the random
  /// streams) back to zero: a new episode.
  void reset();
  /// One control step from state x: returns the action to apply now (within the
  /// bounds) and warm-starts the nominal for the next step.
  envs::QuadAction act(const envs::QuadState& x);

  const MppiOptions& options() const { return o_; }

 private:
  struct Chunk {
    int64_t begin = 0, size = 0;
    std::vector<float> u;       ///< [horizon][3][size]: noise, then the clipped actions
    std::vector<float> state;   ///< [6][size]
    std::vector<float> tmp;     ///< [size] scratch
    std::vector<float> cost;    ///< [size]
    std::vector<uint32_t> bits;  ///< [horizon * 3 * size] raw random numbers
    std::vector<double> num;    ///< [horizon][3] weighted sums of this chunk
    double den = 0;
  };
  void rollout(Chunk& c, const envs::QuadState& x, uint64_t step) const;

  envs::QuadrotorRoomConfig room_;
  MppiOptions o_;
  uint64_t seed_;
  uint64_t step_ = 0;
  std::vector<double> nominal_;  ///< [horizon][3]
  std::vector<Chunk> chunks_;
};

}  // namespace stablebc::experts
