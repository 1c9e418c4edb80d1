#pragma once
/// \file
/// The project's 2-D vector, for every planar quantity (the intersection's cars,
/// the point mass, the air-hockey table's puck and paddle). OpenCV's points
/// appear only where images are (the camera and the tracker).
#include <cmath>

namespace stablebc::envs {

struct Vec2 {
  double x = 0, y = 0;
  Vec2 operator+(Vec2 o) const { return {x + o.x, y + o.y}; }
  Vec2 operator-(Vec2 o) const { return {x - o.x, y - o.y}; }
  Vec2 operator*(double s) const { return {x * s, y * s}; }
  double norm() const { return std::hypot(x, y); }
  /// Component i (0: x, 1: y), for code written over both axes.
  double& operator[](int i) { return i == 0 ? x : y; }
  double operator[](int i) const { return i == 0 ? x : y; }
};

/// `v` rescaled to norm `bound` when it is longer (the tasks' action limit).
inline Vec2 clip_norm(Vec2 v, double bound = 1.0) {
  const double n = v.norm();
  return n > bound ? v * (bound / n) : v;
}

}  // namespace stablebc::envs
