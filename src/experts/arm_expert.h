#pragma once
/// \file
/// The arm task's demonstrator: a noisy, human-like reaching controller. A
/// damped-least-squares resolved-rate controller drives the tool point
/// towards the goal (through a per-demonstration via point first), every link
/// near the obstacle is pushed away from it and the tool point slides along
/// it, and the null space pulls towards a comfortable posture. The recorded
/// action carries slowly varying motor noise, as the intersection's simulated
/// humans are noisily optimal. In acceleration mode the joint velocities it
/// wants are tracked by accelerations a = k (q_dot_wanted - q_dot).
#include <cstdint>
#include <random>

#include "stablebc/envs/arm.h"

namespace stablebc::experts {

struct ArmExpertConfig {
  double gain = 2.5;          ///< 1/s: tool-point attraction
  double max_speed = 0.4;     ///< m/s: tool-point speed limit
  double damping = 0.05;      ///< damped least squares lambda (m)
  double influence = 0.15;    ///< m: clearance below which the obstacle repels (a wide berth a learner can imitate)
  double repulsion = 0.5;     ///< m/s: repulsion speed at zero clearance (quadratic in the influence)
  double contact_band = 0.03; ///< m: the hand's clearance below which the tool point backs off
  double posture_gain = 1.0;  ///< 1/s: null-space pull to the posture
  double via_seconds = 1.0;   ///< the via point is the target before this time
  double noise_std = 0.04;    ///< rad/s: motor noise per joint (AR(1))
  double noise_correlation = 0.8;  ///< AR(1) coefficient per control step
  double accel_gain = 12.0;   ///< 1/s: acceleration mode's velocity tracking
};

/// What varies from one demonstration to the next.
struct ArmStyle {
  envs::Vec3 via{};      ///< visited first (until via_seconds)
  bool has_via = false;
  double speed = 1.0;    ///< scales gain and max_speed
  envs::Joints posture{};  ///< the comfortable posture of the null space
};

/// The Panda's ready posture, the middle of the training starts.
envs::Joints arm_ready_posture();

class ArmExpert {
 public:
  /// `tool`: the tool point past the flange it steers (envs::ArmConfig::tool).
  ArmExpert(ArmExpertConfig config, envs::ArmMode mode, ArmStyle style, double obstacle_radius, double tool);

  /// The intended action at a state (no noise; `t` seconds since the start).
  envs::Joints act(const envs::Joints& q, const envs::Joints& qdot, const envs::Vec3& goal,
                   const envs::Vec3& obstacle, double t) const;
  /// The joint velocities it wants (both modes start from them).
  envs::Joints wanted_velocity(const envs::Joints& q, const envs::Vec3& goal, const envs::Vec3& obstacle,
                               double t) const;
  /// The human-like action: act() plus this step's motor noise from `rng`.
  envs::Joints act_noisy(const envs::Joints& q, const envs::Joints& qdot, const envs::Vec3& goal,
                         const envs::Vec3& obstacle, double t, std::mt19937_64& rng);
  void reset_noise() { noise_started_ = false; }

  const ArmExpertConfig& config() const { return c_; }

 private:
  /// Wanted joint velocities as this mode's action.
  envs::Joints to_action(envs::Joints wanted, const envs::Joints& qdot) const;
  ArmExpertConfig c_;
  envs::ArmMode mode_;
  ArmStyle style_;
  double obstacle_radius_, tool_;
  envs::Joints noise_{};
  bool noise_started_ = false;  ///< the first step draws from the noise's stationary law
};

}  // namespace stablebc::experts
