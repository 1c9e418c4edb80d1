#pragma once
/// \file
/// The project's fifth task, beyond the paper: a Panda-like 7-DoF arm in
/// MuJoCo (envs/arm.h) reaches a goal past a sphere obstacle, demonstrated by
/// a noisy human-like controller (experts/arm_expert.h). Two variants, one
/// registry line each:
///  - `arm`: velocity control, x = q (7), y = (goal, obstacle centre) (6),
///    u = joint velocities (7); x_dot = u, the paper's model-free case.
///    Algorithms BC, Stable-BC, CCIL, CCIL + Stable-BC and DART.
///  - `arm_acceleration`: x = (q, q_dot) (14), u = joint accelerations; the
///    double integrator is known, the paper's model-based case (A 14 x 14).
///    Algorithms BC and model-based Stable-BC.
/// Tests: (1) as trained, (2) starts outside the training region, (3) a push
/// on the hand for 0.2 s at a random moment, (4) goals and obstacles outside
/// the training box but within reach. Metric: success (the tool point within
/// 3 cm of the goal at the end, the obstacle never touched).
#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include "stablebc/envs/arm.h"
#include "stablebc/experts/arm_expert.h"
#include "stablebc/tasks/task.h"

namespace stablebc::tasks {

struct Box3 {
  envs::Vec3 lo{}, hi{};
  bool contains(const envs::Vec3& p) const;
};

struct ArmTaskConfig {
  envs::ArmConfig arm;
  experts::ArmExpertConfig expert;
  double episode_seconds = 5.0;
  /// Training starts: the ready posture plus U(-start_spread, start_spread) per joint (rad).
  double start_spread = 0.25;
  /// Test 2: every joint offset by U(outside_min, outside_max) rad with a random sign.
  double outside_min = 0.35, outside_max = 0.55;
  /// Goals of the demonstrations and of tests 1-3.
  Box3 goal_box{{0.50, -0.12, 0.20}, {0.65, 0.12, 0.35}};
  /// Test 4: goals in this box but outside goal_box, within `reach` of the shoulder.
  Box3 wide_box{{0.41, -0.24, 0.13}, {0.73, 0.24, 0.45}};
  double reach = 0.80;
  /// The obstacle: with this probability near the straight tool path (centre
  /// within near_offset of it), otherwise far_offset_min..far_offset_max away.
  double near_path_probability = 0.4;
  double near_offset = 0.08, far_offset_min = 0.22, far_offset_max = 0.35;
  double near_path_length = 0.34;  ///< m: the least start-to-goal distance of a scene with the obstacle in the way
  /// Least distance of the obstacle's centre from the goal, and least start clearance.
  double goal_keepout = 0.17, start_clearance = 0.05;
  /// Test 3: a force of push_force N in a uniformly random direction on the
  /// hand for push_seconds, starting at a random control step in the window.
  double push_force = 60.0, push_seconds = 0.2, push_from = 0.5, push_to = 2.0;
  /// The demonstrator's style per demonstration: a speed factor in
  /// [1 - speed_spread, 1 + speed_spread], a posture within posture_spread rad
  /// of the ready one and, with via_probability, a via point within
  /// via_radius of the path's middle.
  double speed_spread = 0.2, posture_spread = 0.2, via_probability = 0.5, via_radius = 0.08;
  double success_distance = 0.03;  ///< m
  int64_t max_failures_in_a_row = 50;
};

/// One episode's conditions.
struct ArmScene {
  envs::Joints start{};
  envs::Vec3 goal{}, obstacle{};
  bool near_path = false;
  int push_step = -1;  ///< control step of the push; < 0: none
  envs::Vec3 push_force{};
};

/// How an episode ended.
struct ArmOutcome {
  double final_distance = 0;   ///< tool point to goal at the end (m)
  double least_clearance = 0;  ///< over the episode (m)
  bool touched = false;
  bool success = false;
};

class ArmTask final : public Task, public RoundCollection, public ExpertEvaluation {
 public:
  explicit ArmTask(envs::ArmMode mode, ArmTaskConfig config = {});

  const ArmTaskConfig& config() const { return c_; }
  envs::ArmMode mode() const { return c_.arm.mode; }
  int64_t steps() const;  ///< control steps per episode

  /// The conditions of test `test_case` drawn from `rng` (test 1's are the demonstrations').
  ArmScene draw_scene(int test_case, std::mt19937_64& rng) const;
  /// The robot state x of the simulator (q, or (q, q_dot) in acceleration mode).
  std::vector<double> robot_state(const envs::ArmSim& sim) const;

  /// Successful expert demonstrations only; demonstration d from seeds
  /// derived from (seed, d, attempt), so the data is nested.
  datasets::Dataset collect(int64_t demos, uint64_t seed, std::ostream* log) const override;
  training::TrainRunConfig train_defaults() const override;
  EvalResult evaluate(models::ExportedPolicy& policy, const EvalOptions& options) const override;
  /// The expert itself in the policies' test protocol (its intended actions).
  EvalResult evaluate_expert(const EvalOptions& options) const override;
  const ExpertEvaluation* expert_evaluation() const override { return this; }

  const RoundCollection* round_collection() const override;
  std::vector<int64_t> rounds_for(int64_t demos) const override;
  datasets::Dataset collect_rounds(const std::vector<int64_t>& rounds, uint64_t seed, const std::string& work_dir,
                                   int64_t learner_epochs, std::ostream* log) const override;

 private:
  /// Demonstrations [first, first + count) appended to `rows` with DART's noise (empty chol: none).
  struct Rows;
  void demonstrate(int64_t first, int64_t count, int64_t total, uint64_t seed, const std::vector<double>& chol,
                   const std::string& label, std::ostream* log, Rows& rows) const;
  ArmTaskConfig c_;
};

}  // namespace stablebc::tasks
