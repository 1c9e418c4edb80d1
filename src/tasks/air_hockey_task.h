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

namespace stablebc::plot {
class AviFile;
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

class AirHockeyTask final : public Task, public SubjectRecordings {
 public:
  explicit AirHockeyTask(AirHockeyTaskConfig config = {});

  const AirHockeyTaskConfig& config() const { return c_; }

  /// `demos` seconds of player 1's play (record_subject for the others).
  datasets::Dataset collect(int64_t demos, uint64_t seed, std::ostream* log) const override;
  training::TrainRunConfig train_defaults() const override;
  EvalResult evaluate(models::ExportedPolicy& policy, const EvalOptions& options) const override;
  void validate_data(const datasets::Dataset& data, const std::string& source) const override;

  /// The players are the subjects: each one's recording is kept apart.
  const SubjectRecordings* subject_recordings() const override { return this; }
  int64_t subjects() const override { return static_cast<int64_t>(players_.size()); }
  /// One player per repetition (rep mod 10); the combined amount pools all of them.
  std::vector<int64_t> subjects_for(int64_t amount, int64_t rep) const override;
  int64_t recording_amount() const override { return c_.recording_seconds; }
  /// `amount` seconds of player `subject`'s (0-based) rallies at 20 Hz, one
  /// episode per rally; progress and the player's hit statistics to `log`.
  datasets::Dataset record_subject(int64_t subject, int64_t amount, uint64_t seed,
                                   std::ostream* log) const override;
  /// amount seconds of rows (amount x 20): with replacement, amount x 20 / n
  /// from each of the n recordings (the reference); without, from their pool.
  datasets::Dataset take_amount(const std::vector<datasets::Dataset>& recordings, int64_t amount, uint64_t seed,
                                Draw draw, const std::string& source) const override;
  /// The player (0-based) in the policies' test protocol: how well the
  /// demonstrator itself does, for comparison.
  EvalResult evaluate_subject(int64_t subject, const EvalOptions& options) const override;
  /// What chooses the command each frame: a policy or a player.
  using Controller = std::function<envs::Vec2(const envs::AirHockeyGame&)>;
  /// One rollout of `controller` from a launch in `launches` drawn with `seed`;
  /// frames go to `video` and the tracked puck and paddle pixels to the paths
  /// when not null.
  AirHockeyRollout rollout(const Controller& controller, const envs::LaunchRange& launches, uint64_t seed,
                           plot::AviFile* video = nullptr, std::vector<cv::Point2d>* puck_path = nullptr,
                           std::vector<cv::Point2d>* paddle_path = nullptr) const;

 private:
  /// Rollouts k = 0..rollouts-1 with make(k)'s controller, scored for o.test_case.
  EvalResult evaluate_with(const std::function<Controller(int64_t)>& make, const EvalOptions& o) const;

  AirHockeyTaskConfig c_;
  std::vector<experts::PlayerParams> players_;
};

}  // namespace stablebc::tasks
