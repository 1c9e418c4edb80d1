#include "stablebc/envs/intersection.h"

#include "stablebc/common/error.h"
#include "stablebc/common/random.h"
#include "stablebc/envs/boltzmann_choice.h"

namespace stablebc::envs {
namespace {


}  // namespace

IntersectionTest parse_intersection_test(int test_case) {
  if (test_case < 1 || test_case > 3)
    throw UsageError("--test-case must be 1 (as trained), 2 (new human) or 3 (new starts), got " +
                     std::to_string(test_case));
  return static_cast<IntersectionTest>(test_case);
}

double intersection_cost(Vec2 self, Vec2 u, Vec2 other, Vec2 goal, double w) {
  const Vec2 next = self + u;
  return (next - goal).norm() - (self - goal).norm() + w * ((self - other).norm() - (next - other).norm());
}

Intersection::Intersection(IntersectionConfig config, IntersectionTest test)
    : config_(config), test_(test) {}

void Intersection::reset(std::mt19937_64& rng) {
  const auto& c = config_;
  const double cx = uniform_between(rng, c.car_x_min, c.car_x_max);
  double cy = uniform_between(rng, c.car_y_min, c.car_y_max);
  if (test_ == IntersectionTest::kNewStarts) {
    const double side = uniform01(rng) < 0.5 ? 1.0 : -1.0;
    cy = side * uniform_between(rng, c.shifted_car_y_inner, c.shifted_car_y_outer);
  }
  car_ = {cx, cy};
  human_ = {uniform_between(rng, c.human_x_min, c.human_x_max), uniform_between(rng, c.human_y_min, c.human_y_max)};
  t_ = 0;
}

double Intersection::step(Vec2 u, std::mt19937_64& rng) {
  u = clip_norm(u, config_.max_speed);
  const double w_human = test_ == IntersectionTest::kNewHuman ? 0.0 : config_.interaction_weight;
  const Vec2 car = car_, human = human_;
  BoltzmannOptions opt;
  opt.max_speed = config_.max_speed;
  const Vec2 u_human = boltzmann_action(
      [&](Vec2 a) { return intersection_cost(human, a, car, config_.human_goal, w_human); }, rng, opt);
  const double cost = intersection_cost(car, u, human, config_.car_goal, config_.interaction_weight);
  car_ = car + u;
  human_ = human + u_human;
  ++t_;
  return cost;
}


}  // namespace stablebc::envs
