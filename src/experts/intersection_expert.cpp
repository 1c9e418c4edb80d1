#include "stablebc/experts/intersection_expert.h"

#include "stablebc/envs/boltzmann_choice.h"

namespace stablebc::experts {

envs::Vec2 intersection_car_action(const envs::Intersection& env, std::mt19937_64& rng) {
  const auto& c = env.config();
  envs::BoltzmannOptions opt;
  opt.max_speed = c.max_speed;
  const envs::Vec2 car = env.car(), human = env.human();
  return envs::boltzmann_action(
      [&](envs::Vec2 a) { return envs::intersection_cost(car, a, human, c.car_goal, c.interaction_weight); }, rng,
      opt);
}

}  // namespace stablebc::experts
