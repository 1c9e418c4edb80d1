#pragma once
/// \file
/// The arm's first rollout filmed by MuJoCo's own renderer (`eval --video`):
/// every control step into an AVI, or five moments of it side by side in one
/// PNG (the start, the push under way, its end, a second later and the end;
/// without a push, every quarter of the episode). The goal is drawn as a
/// green sphere of the success radius, a push as an orange arrow along its
/// force. Filming reads the simulation and changes nothing in it.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace stablebc::envs {
class ArmSim;
class MujocoRenderer;
}  // namespace stablebc::envs
namespace stablebc::plot {
class AviFile;
}

namespace stablebc::tasks {

class ArmTask;
struct ArmScene;
struct EvalOptions;

class ArmFilm {
 public:
  /// A film of the rollout of `sim` in `scene` into o.video_path; UsageError
  /// naming the path unless it ends in .avi or .png. `who` names the policy.
  ArmFilm(const ArmTask& task, const EvalOptions& o, envs::ArmSim& sim, const ArmScene& scene, std::string who);
  ~ArmFilm();
  ArmFilm(const ArmFilm&) = delete;
  ArmFilm& operator=(const ArmFilm&) = delete;

  /// The state of the rollout at the start of control step `step` (the task's steps(): its end).
  void shoot(envs::ArmSim& sim, int64_t step);
  /// Writes the PNG under `title`, or puts the AVI in place.
  void finish(const std::string& title);

 private:
  const ArmTask& task_;
  int test_case_ = 1;
  std::string path_, who_;
  bool strip_ = false;
  std::vector<int64_t> moments_;
  std::unique_ptr<envs::MujocoRenderer> renderer_;
  std::unique_ptr<plot::AviFile> video_;
  std::vector<cv::Mat> frames_;
};

}  // namespace stablebc::tasks
