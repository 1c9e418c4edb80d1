#pragma once
/// \file
/// MuJoCo's own renderer, offscreen and headless: an OpenGL context from EGL
/// on Mesa's surfaceless platform (software rendering by llvmpipe, no display
/// and no GPU needed), MuJoCo's scene and render context on it, each frame
/// read back as an 8-bit BGR image. One renderer per simulated model; use it
/// from one thread.
#include <array>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

struct mjModel_;
struct mjData_;

namespace stablebc::envs {

/// MuJoCo's free camera: it looks at `lookat` from `distance` m away, turned
/// `azimuth` degrees about z and tilted `elevation` degrees (negative: from above).
struct RenderCamera {
  std::array<double, 3> lookat{0, 0, 0.3};
  double distance = 1.6, azimuth = 90, elevation = -20;
};

/// A shape drawn into the scene but not simulated (a goal, a force).
struct RenderMarker {
  enum class Shape { kSphere, kArrow };
  Shape shape = Shape::kSphere;
  std::array<double, 3> from{};  ///< the sphere's centre, the arrow's tail
  std::array<double, 3> to{};    ///< the arrow's head (spheres: unused)
  double radius = 0.02;          ///< the sphere's radius, the arrow's shaft
  std::array<float, 4> rgba{0.1F, 0.7F, 0.2F, 0.6F};
};

class MujocoRenderer {
 public:
  /// A renderer of `model`'s scenes at width x height pixels; stablebc::Error
  /// saying what is missing when no EGL display or OpenGL context can be made
  /// (Mesa's EGL and its software driver: libegl-mesa0, libgl1-mesa-dri).
  MujocoRenderer(const mjModel_* model, int width, int height);
  ~MujocoRenderer();
  MujocoRenderer(const MujocoRenderer&) = delete;
  MujocoRenderer& operator=(const MujocoRenderer&) = delete;

  int width() const;
  int height() const;
  /// The state in `data` (of the model given at construction) seen from `camera`, with `markers`.
  cv::Mat render(mjData_* data, const RenderCamera& camera, const std::vector<RenderMarker>& markers = {});

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace stablebc::envs
