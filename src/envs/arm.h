#pragma once
/// \file
/// A Panda-like 7-DoF arm reaching past a sphere obstacle, simulated by MuJoCo
/// (the project's fifth task, not in the paper). The arm is a chain of
/// capsules written as MJCF from the published kinematics of the Franka Emika
/// Panda (modified Denavit-Hartenberg parameters, joint limits and velocity
/// limits; link masses from its public description); gravity and Coriolis
/// forces are compensated; physics at 500 Hz, control at 20 Hz.
///
/// Two control modes. Velocity: the action is the joint velocities, tracked
/// by joint servos (x = q, the model-free case x_dot = u). Acceleration: the
/// action is the joint accelerations, realised by computed torque (x = (q,
/// q_dot), the model-based double integrator). Torques are limited to the
/// Panda's, so a push or the obstacle makes the motion differ from the model.
///
/// Coordinates: the robot's base at the origin, z up, x forward.
#include <array>
#include <cstdint>
#include <memory>
#include <string>

struct mjModel_;
struct mjData_;

namespace stablebc::envs {

constexpr int kArmJoints = 7;
using Joints = std::array<double, kArmJoints>;
using Vec3 = std::array<double, 3>;

/// The Franka Emika Panda's published kinematics and limits.
struct PandaModel {
  /// Modified DH (Craig): frame i = frame i-1 * RotX(alpha_i) TransX(a_i) RotZ(q_i) TransZ(d_i).
  static constexpr Joints a = {0, 0, 0, 0.0825, -0.0825, 0, 0.088};
  static constexpr Joints d = {0.333, 0, 0.316, 0, 0.384, 0, 0};
  static constexpr double kHalfPi = 1.5707963267948966;
  static constexpr Joints alpha = {0, -kHalfPi, kHalfPi, kHalfPi, -kHalfPi, kHalfPi, kHalfPi};
  static constexpr double flange = 0.107;  ///< flange along frame 7's z (m)
  static constexpr Joints q_min = {-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973};
  static constexpr Joints q_max = {2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973};
  static constexpr Joints qdot_max = {2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61};
  static constexpr Joints qddot_max = {15, 7.5, 10, 12.5, 15, 20, 20};  ///< rad/s^2 (Franka's datasheet)
  static constexpr Joints torque_max = {87, 87, 87, 87, 12, 12, 12};    ///< N m
  /// Link masses (kg) of the public franka_description, links 1..7.
  static constexpr Joints mass = {4.97, 0.646, 3.23, 3.59, 1.23, 1.67, 0.735};
};

/// World positions of the frame origins 1..7 (index 0..6), the flange (7) and
/// the tool point (8, `tool` m past the flange), and each frame's z axis
/// (the joint axes, 0..6; 7 and 8: the flange's).
struct ArmPose {
  std::array<Vec3, 9> point{};
  std::array<Vec3, 9> z_axis{};
};
ArmPose panda_forward_kinematics(const Joints& q, double tool = 0.1034);

/// The 3 x 7 position Jacobian (row-major) of point `p`, attached to the link
/// after joint `last` (0-based: joints 0..last move it), at pose `pose`.
std::array<double, 21> point_jacobian(const ArmPose& pose, const Vec3& p, int last);

enum class ArmMode { kVelocity, kAcceleration };
std::string to_string(ArmMode mode);

struct ArmConfig {
  ArmMode mode = ArmMode::kVelocity;
  double timestep = 0.002;    ///< physics step (s): 500 Hz
  double control_hz = 20.0;   ///< policy rate
  double tool = 0.1034;       ///< tool point past the flange (the Panda hand's TCP)
  double obstacle_radius = 0.08;
  /// Velocity servo: tau = bias - passive + M kv (u - q_dot), a first-order
  /// lag of 1/kv s (bias: gravity and Coriolis; passive: the joints' damping).
  double servo_kv = 40.0;
  int substeps() const;  ///< physics steps per control period
  double period() const { return substeps() * timestep; }  ///< the control period as simulated
};

/// A joint-space capsule of the arm (between two frame points) for clearances.
struct ArmCapsule {
  int from = 0, to = 0;  ///< ArmPose point indices; from < 0: the base (0, 0, 0)
  double radius = 0.06;
  int frame = 0;         ///< the link frame carrying it (joints 1..frame move it; 0: fixed)
};
/// The capsules the MJCF arm is built of (the same shapes the simulator collides).
const std::array<ArmCapsule, 6>& arm_capsules();

/// Distance from p to the segment ab.
double segment_distance(const Vec3& p, const Vec3& a, const Vec3& b);

/// Least distance between the arm's surface and the obstacle's (negative: overlap).
double arm_clearance(const ArmPose& pose, const Vec3& obstacle, double obstacle_radius);

class ArmSim {
 public:
  explicit ArmSim(ArmConfig config = {});
  ~ArmSim();
  ArmSim(const ArmSim&) = delete;
  ArmSim& operator=(const ArmSim&) = delete;

  const ArmConfig& config() const { return c_; }
  /// The MJCF text the arm is built from.
  static std::string mjcf(const ArmConfig& c);

  /// Arm at q (clamped into the joint limits), at rest; goal and obstacle placed.
  void reset(const Joints& q, const Vec3& goal, const Vec3& obstacle);
  /// One control period with action u (joint velocities or accelerations per
  /// the mode, each clipped to the Panda's limits; non-finite entries count 0).
  void step(const Joints& u);
  /// An external force (N, world frame) on the hand for the next `seconds`.
  void push(const Vec3& force, double seconds);

  Joints q() const;
  Joints qdot() const;
  Vec3 tool_point() const;  ///< from the simulator's own kinematics
  const Vec3& goal() const { return goal_; }
  const Vec3& obstacle() const { return obstacle_; }
  double time() const;
  /// Least clearance to the obstacle since reset (over every physics step).
  double least_clearance() const { return least_clearance_; }
  /// The arm touched the obstacle since reset (a MuJoCo contact).
  bool touched_obstacle() const { return touched_; }
  /// The force of a push under way (N, world frame), zero when none is.
  Vec3 push_under_way() const { return push_steps_left_ > 0 ? push_force_ : Vec3{}; }
  /// The simulator's MuJoCo model and state, for its renderer
  /// (envs/mujoco_render.h; drawing a scene updates MuJoCo's own bookkeeping in the state).
  const mjModel_* mj_model() const;
  mjData_* mj_data();

 private:
  struct Mj;
  void track_contacts();
  ArmConfig c_;
  std::unique_ptr<Mj> mj_;
  Vec3 goal_{}, obstacle_{};
  Vec3 push_force_{};
  int push_steps_left_ = 0;
  double least_clearance_ = 0;
  bool touched_ = false;
};

}  // namespace stablebc::envs
