#pragma once
/// \file
/// Air hockey (spec section 4), simulated: the MuJoCo table seen through the
/// overhead camera and the OpenCV puck tracker (envs/air_hockey_game.h), ten
/// scripted players as the demonstrators (experts/air_hockey_player.h).
/// x = paddle position (m), y = the tracked puck pixel now and one frame ago,
/// u = the commanded paddle velocity. Policies are trained on 15, 60 or 120 s
/// of one player's recording, or on 1200 s drawn from all ten; each is tested
/// in rollouts from the wider test launches and scored by consecutive hits
/// (test case 1) and direction changes per hit (test case 2); test case 3
/// counts hits from the demonstrations' own launches (no covariate shift at
/// the start), to show what the shift costs.
#include <functional>
#include <string>
#include <vector>

#include "stablebc/envs/air_hockey_game.h"
#include "stablebc/experts/air_hockey_player.h"
#include "stablebc/tasks/task.h"

namespace cv {
class VideoWriter;
}

namespace stablebc::tasks {

struct AirHockeyTaskConfig {
  envs::AirHockeyGameConfig game;
  int64_t recording_seconds = 150;   ///< each player's recording (~3000 rows at 20 Hz)
  int64_t combined_seconds = 1200;   ///< the amount that draws from all players together
  double direction_change_deg = 10;  ///< an angle above this between consecutive commands
};

/// What one rollout of a policy did.
struct AirHockeyRollout {
  int hits = 0;
  int64_t direction_changes = 0;
  int64_t frames = 0;
  double direction_changes_per_hit() const;  ///< changes / max(hits, 1)
};

class AirHockeyTask final : public Task {
 public:
  explicit AirHockeyTask(AirHockeyTaskConfig config = {});

  const AirHockeyTaskConfig& config() const { return c_; }
  std::string name() const override { return "air_hockey"; }
  int64_t nx() const override { return 2; }
  int64_t ny() const override { return 4; }
  int64_t nu() const override { return 2; }
  /// stable_bc_no_a2: the eigenvalue term alone (lambda1 = 0), to see which
  /// term of model-free Stable-BC does what in this game.
  std::vector<std::string> algorithms() const override { return {"bc", "stable_bc", "stable_bc_no_a2"}; }
  std::vector<std::string> default_algorithms() const override { return {"bc", "stable_bc"}; }
  std::vector<int64_t> default_demos() const override { return {15, 60, 120, c_.combined_seconds}; }
  std::string data_unit() const override { return "seconds of data"; }
  std::vector<int> test_cases() const override { return {1, 2, 3}; }
  std::string test_name(int test_case) const override;
  std::string metric_name() const override { return "consecutive hits"; }
  bool lower_is_better() const override { return false; }
  std::string test_metric(int test_case) const override;
  bool test_lower_is_better(int test_case) const override { return test_case == 2; }
  int64_t default_rollouts() const override { return 10; }
  bool has_camera() const override { return true; }

  /// `demos` seconds of player 1's play (collect_player for the others).
  datasets::Dataset collect(int64_t demos, uint64_t seed, std::ostream* log) const override;
  training::TrainRunConfig train_config(const std::string& algorithm) const override;
  EvalResult evaluate(models::ExportedPolicy& policy, const EvalOptions& options) const override;
  void validate_data(const datasets::Dataset& data, const std::string& source) const override;

  int64_t subjects() const override { return static_cast<int64_t>(players_.size()); }
  std::vector<int64_t> subjects_for(int64_t amount, int64_t rep) const override;
  datasets::Dataset collect_subject(int64_t subject, uint64_t seed, std::ostream* log) const override;
  /// amount seconds of rows (amount x 20), drawn without replacement.
  datasets::Dataset take_amount(const datasets::Dataset& recording, int64_t amount, uint64_t seed,
                                const std::string& source) const override;

  /// `seconds` of player `player`'s (0-based) rallies at 20 Hz, one episode
  /// per rally; progress and the player's hit statistics to `log`.
  datasets::Dataset collect_player(int64_t player, int64_t seconds, uint64_t seed, std::ostream* log) const;
  /// What chooses the command each frame: a policy or a player.
  using Controller = std::function<envs::Vec2d(const envs::AirHockeyGame&)>;
  /// One rollout of `controller` from a launch in `launches` drawn with `seed`;
  /// frames go to `video` and the tracked puck and paddle pixels to the paths
  /// when not null.
  AirHockeyRollout rollout(const Controller& controller, const envs::LaunchRange& launches, uint64_t seed,
                           cv::VideoWriter* video = nullptr, std::vector<cv::Point2d>* puck_path = nullptr,
                           std::vector<cv::Point2d>* paddle_path = nullptr) const;
  /// The player (0-based) in the policies' test protocol: how well the
  /// demonstrator itself does, for comparison.
  EvalResult evaluate_player(int64_t player, const EvalOptions& options) const;

 private:
  /// Rollouts k = 0..rollouts-1 with make(k)'s controller, scored for o.test_case.
  EvalResult evaluate_with(const std::function<Controller(int64_t)>& make, const EvalOptions& o) const;

  AirHockeyTaskConfig c_;
  std::vector<experts::PlayerParams> players_;
};

}  // namespace stablebc::tasks
