#pragma once
/// \file
/// Interactive driving at an intersection (paper Section V-A, spec section 1):
/// an autonomous car (x, drives east to (10, 0)) and a human-driven car (y,
/// drives north to (0, 10)) cross; each moves by its velocity every step,
/// x(t+1) = x(t) + u with ||u|| <= 1.
#include <cstdint>
#include <random>
#include <string>

#include "stablebc/envs/vec2.h"

namespace stablebc::envs {

/// The three test conditions of the paper.
enum class IntersectionTest {
  kAsTrained = 1,     ///< same distribution as the demonstrations
  kNewHuman = 2,      ///< the human ignores the car (goal term only)
  kNewStarts = 3,     ///< the car starts outside the training region
};
IntersectionTest parse_intersection_test(int test_case);  ///< 1, 2, 3; InputError otherwise

struct IntersectionConfig {
  Vec2 car_goal{10.0, 0.0};         ///< c_x, m
  Vec2 human_goal{0.0, 10.0};       ///< c_y, m
  double interaction_weight = 0.75; ///< weight of the distance term in the cost (Eq. S1)
  int64_t steps = 20;               ///< steps per interaction
  double max_speed = 1.0;           ///< action norm bound, m/step
  /// Training starts: car in [car_x_min, car_x_max] x [car_y_min, car_y_max],
  /// human in [human_x_min, human_x_max] x [human_y_min, human_y_max].
  double car_x_min = -10, car_x_max = 0, car_y_min = -10, car_y_max = 10;
  double human_x_min = -10, human_x_max = 10, human_y_min = -10, human_y_max = 0;
  /// Test 3: car in [car_x_min, car_x_max] x [10, 15] or x [-15, -10], each with probability 1/2.
  double shifted_car_y_inner = 10, shifted_car_y_outer = 15;
};

/// Per-step cost of paper Eq. S1 for an agent at `self` taking `u` towards
/// `goal` next to the other agent at `other` (lower is better):
///   C = ||self + u - goal|| - ||self - goal|| + w (||self - other|| - ||self + u - other||).
double intersection_cost(Vec2 self, Vec2 u, Vec2 other, Vec2 goal, double interaction_weight);

/// One interaction. The car's action comes from outside (expert or policy);
/// the human acts by a Boltzmann-rational choice (envs/boltzmann_choice.h).
class Intersection {
 public:
  Intersection(IntersectionConfig config, IntersectionTest test);

  /// New starting positions drawn from the test condition's distribution.
  void reset(std::mt19937_64& rng);
  Vec2 car() const { return car_; }
  Vec2 human() const { return human_; }
  int64_t t() const { return t_; }
  bool done() const { return t_ >= config_.steps; }

  /// Moves both cars (the human's action drawn from `rng`); returns the car's
  /// cost for this step. `u` is clipped to the speed bound first.
  double step(Vec2 u, std::mt19937_64& rng);


  const IntersectionConfig& config() const { return config_; }

 private:
  IntersectionConfig config_;
  IntersectionTest test_;
  Vec2 car_, human_;
  int64_t t_ = 0;
};

}  // namespace stablebc::envs
