#include "stablebc/tasks/arm_film.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <utility>

#include "stablebc/common/error.h"
#include "stablebc/envs/arm.h"
#include "stablebc/envs/mujoco_render.h"
#include "stablebc/plot/image_file.h"
#include "stablebc/plot/video_file.h"
#include "stablebc/tasks/arm_task.h"

namespace stablebc::tasks {
namespace {

// From the front left, a little above: the reach, the obstacle and the goal box in view.
envs::RenderCamera front_left() {
  envs::RenderCamera cam;
  cam.lookat = {0.3, 0.0, 0.38};
  cam.distance = 1.2;
  cam.azimuth = -120;
  cam.elevation = -15;
  return cam;
}

}  // namespace

ArmFilm::ArmFilm(const ArmTask& task, const EvalOptions& o, envs::ArmSim& sim, const ArmScene& scene, std::string who)
    : task_(task), test_case_(o.test_case), path_(o.video_path), who_(std::move(who)) {
  const auto extension = std::filesystem::path(path_).extension();
  strip_ = extension == ".png";
  if (!strip_ && extension != ".avi")
    throw UsageError(fmt::format("{}: the arm's film is an .avi (every step of the first rollout) or a .png (five "
                                 "moments of it)",
                                 path_));
  const int64_t T = task.steps();
  if (strip_) {
    const auto hz = static_cast<int64_t>(std::llround(task.config().arm.control_hz));
    const auto push_steps = static_cast<int64_t>(std::llround(task.config().push_seconds * hz));
    if (scene.push_step >= 0)
      moments_ = {0, scene.push_step + 1, scene.push_step + push_steps + 1, scene.push_step + push_steps + 1 + hz, T};
    else
      moments_ = {0, T / 4, T / 2, 3 * T / 4, T};
    for (auto& m : moments_) m = std::clamp<int64_t>(m, 0, T);
    std::sort(moments_.begin(), moments_.end());
    moments_.erase(std::unique(moments_.begin(), moments_.end()), moments_.end());
  }
  renderer_ = std::make_unique<envs::MujocoRenderer>(sim.mj_model(), strip_ ? 400 : 640, strip_ ? 340 : 480);
  if (!strip_)
    video_ = std::make_unique<plot::AviFile>(path_, task.config().arm.control_hz, renderer_->width(),
                                             renderer_->height());
}

ArmFilm::~ArmFilm() = default;

void ArmFilm::shoot(envs::ArmSim& sim, int64_t step) {
  if (strip_ && std::find(moments_.begin(), moments_.end(), step) == moments_.end()) return;
  const auto& c = task_.config();
  std::vector<envs::RenderMarker> markers(1);
  markers[0].from = sim.goal();
  markers[0].radius = c.success_distance;
  markers[0].rgba = {0.1F, 0.8F, 0.2F, 0.85F};
  const auto force = sim.push_under_way();
  const double f = std::sqrt(force[0] * force[0] + force[1] * force[1] + force[2] * force[2]);
  if (f > 0) {
    // The push acts on the hand's body; the arrow, 0.25 m long whatever the
    // force, ends at the tool point just below it.
    envs::RenderMarker arrow;
    arrow.shape = envs::RenderMarker::Shape::kArrow;
    const auto hand = sim.tool_point();
    const double scale = 0.25 / f;
    arrow.to = hand;
    arrow.from = {hand[0] - scale * force[0], hand[1] - scale * force[1], hand[2] - scale * force[2]};
    arrow.radius = 0.015;
    arrow.rgba = {1.0F, 0.55F, 0.0F, 1.0F};
    markers.push_back(arrow);
  }
  cv::Mat frame = renderer_->render(sim.mj_data(), front_left(), markers);
  std::string caption = fmt::format("t = {:.2f} s", static_cast<double>(step) / c.arm.control_hz);
  if (f > 0) caption += fmt::format(", pushed ({:.0f} N)", f);
  if (!strip_) caption = fmt::format("{}, test {}: {}", who_, test_case_, caption);
  cv::putText(frame, caption, cv::Point(10, 24), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(30, 30, 30), 1,
              cv::LINE_AA);
  if (video_) video_->write(frame);
  else frames_.push_back(frame);
}

void ArmFilm::finish(const std::string& title) {
  if (video_) {
    video_->commit();
    return;
  }
  if (frames_.empty()) throw InternalError(path_ + ": the film has no frames");
  cv::Mat row;
  cv::hconcat(frames_, row);
  const int header = 30;
  cv::Mat img(row.rows + header, row.cols, CV_8UC3, cv::Scalar(255, 255, 255));
  row.copyTo(img(cv::Rect(0, header, row.cols, row.rows)));
  cv::putText(img, title, cv::Point(8, 20), cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
  plot::write_png(img, path_);
}

}  // namespace stablebc::tasks
