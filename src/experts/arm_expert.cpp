#include "stablebc/experts/arm_expert.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "stablebc/common/normal.h"

namespace stablebc::experts {
namespace {

using Matrix37 = Eigen::Matrix<double, 3, 7>;
using Vector7 = Eigen::Matrix<double, 7, 1>;

Eigen::Vector3d vec(const envs::Vec3& v) { return {v[0], v[1], v[2]}; }

Matrix37 jacobian(const envs::ArmPose& pose, const Eigen::Vector3d& p, int last) {
  const auto j = envs::point_jacobian(pose, {p.x(), p.y(), p.z()}, last);
  return Eigen::Map<const Eigen::Matrix<double, 3, 7, Eigen::RowMajor>>(j.data());
}

// J^# = J^T (J J^T + lambda^2 I)^-1
Eigen::Matrix<double, 7, 3> damped_pinv(const Matrix37& j, double lambda) {
  const Eigen::Matrix3d g = j * j.transpose() + lambda * lambda * Eigen::Matrix3d::Identity();
  return j.transpose() * g.ldlt().solve(Eigen::Matrix3d::Identity());
}

// The point of segment ab closest to p.
Eigen::Vector3d closest_on_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return a + t * ab;  // (envs::segment_distance is its distance; the expert needs the point)
}

}  // namespace

envs::Joints arm_ready_posture() { return {0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785}; }

ArmExpert::ArmExpert(ArmExpertConfig config, envs::ArmMode mode, ArmStyle style, double obstacle_radius, double tool)
    : c_(config), mode_(mode), style_(style), obstacle_radius_(obstacle_radius), tool_(tool) {}

envs::Joints ArmExpert::wanted_velocity(const envs::Joints& q, const envs::Vec3& goal_in,
                                        const envs::Vec3& obstacle_in, double t) const {
  const auto pose = envs::panda_forward_kinematics(q, tool_);
  const Eigen::Vector3d tool = vec(pose.point[8]), obstacle = vec(obstacle_in);
  const Eigen::Vector3d target = style_.has_via && t < c_.via_seconds ? vec(style_.via) : vec(goal_in);
  // Attraction, speed-limited.
  Eigen::Vector3d v = c_.gain * style_.speed * (target - tool);
  const double top = c_.max_speed * style_.speed;
  if (v.norm() > top) v *= top / v.norm();
  const Matrix37 j_tool = jacobian(pose, tool, 6);
  // The obstacle. Near the hand, the tool point slides along it: the motion
  // towards it is removed and a push along it towards the target added
  // (within contact_band, a push away too). Any link near it (the hand's
  // too) is pushed away in the null space of the tool's task, so that
  // avoiding never stalls the reach; within contact_band, above it.
  Vector7 avoid = Vector7::Zero(), urgent = Vector7::Zero();
  for (const auto& cap : envs::arm_capsules()) {
    if (cap.frame == 0) continue;
    const Eigen::Vector3d a = vec(pose.point[static_cast<size_t>(cap.from)]),
                          b = vec(pose.point[static_cast<size_t>(cap.to)]);
    const Eigen::Vector3d c = closest_on_segment(obstacle, a, b);
    const Eigen::Vector3d away = c - obstacle;
    const double dist = away.norm();
    const double clearance = dist - cap.radius - obstacle_radius_;
    if (clearance >= c_.influence || dist < 1e-9) continue;
    const Eigen::Vector3d n = away / dist;
    const double w = std::clamp((c_.influence - clearance) / c_.influence, 0.0, 1.0);
    if (cap.frame == envs::kArmJoints) {
      const double towards = v.dot(n);
      if (towards < 0) v -= w * towards * n;
      Eigen::Vector3d along = (target - tool) - (target - tool).dot(n) * n;
      if (along.norm() > 1e-9) v += w * top * along.normalized();
      // About to touch: backed off in the task itself (the goal is never this close to it).
      const double close = c_.contact_band;
      if (clearance < close) v += c_.repulsion * (close - clearance) / close * n;
    }
    const auto link_pinv = damped_pinv(jacobian(pose, c, cap.frame - 1), c_.damping);
    avoid += link_pinv * (c_.repulsion * w * w * n);
    // Another link about to touch: backed off before the reach (above the null space).
    if (cap.frame != envs::kArmJoints && clearance < c_.contact_band)
      urgent += link_pinv * (c_.repulsion * (c_.contact_band - clearance) / c_.contact_band * n);
  }
  const auto pinv = damped_pinv(j_tool, c_.damping);
  Vector7 qd = pinv * v + urgent;
  // Null space: the other links' avoidance and the pull to the posture.
  Vector7 posture;
  for (int i = 0; i < 7; ++i) posture[i] = c_.posture_gain * (style_.posture[static_cast<size_t>(i)] - q[static_cast<size_t>(i)]);
  qd += (Eigen::Matrix<double, 7, 7>::Identity() - pinv * j_tool) * (posture + avoid);
  // Within the velocity limits, direction kept.
  double scale = 1.0;
  for (int i = 0; i < 7; ++i)
    scale = std::min(scale, envs::PandaModel::qdot_max[static_cast<size_t>(i)] / std::max(std::abs(qd[i]), 1e-12));
  envs::Joints out{};
  for (int i = 0; i < 7; ++i) out[static_cast<size_t>(i)] = scale * qd[i];
  return out;
}

envs::Joints ArmExpert::to_action(envs::Joints u, const envs::Joints& qdot) const {
  if (mode_ == envs::ArmMode::kAcceleration)
    for (size_t i = 0; i < u.size(); ++i)
      u[i] = std::clamp(c_.accel_gain * (u[i] - qdot[i]), -envs::PandaModel::qddot_max[i],
                        envs::PandaModel::qddot_max[i]);
  return u;
}

envs::Joints ArmExpert::act(const envs::Joints& q, const envs::Joints& qdot, const envs::Vec3& goal,
                            const envs::Vec3& obstacle, double t) const {
  return to_action(wanted_velocity(q, goal, obstacle, t), qdot);
}

envs::Joints ArmExpert::act_noisy(const envs::Joints& q, const envs::Joints& qdot, const envs::Vec3& goal,
                                  const envs::Vec3& obstacle, double t, std::mt19937_64& rng) {
  const double rho = c_.noise_correlation, fresh = std::sqrt(1 - rho * rho) * c_.noise_std;
  for (auto& n : noise_) n = noise_started_ ? rho * n + fresh * standard_normal(rng) : c_.noise_std * standard_normal(rng);
  noise_started_ = true;
  auto u = wanted_velocity(q, goal, obstacle, t);
  for (size_t i = 0; i < u.size(); ++i) u[i] += noise_[i];
  return to_action(u, qdot);
}

}  // namespace stablebc::experts
