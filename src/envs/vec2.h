#pragma once
/// \file
/// A plain 2-D vector for the planar tasks (intersection, visual point mass).
#include <cmath>

namespace stablebc::envs {

struct Vec2 {
  double x = 0, y = 0;
  Vec2 operator+(Vec2 o) const { return {x + o.x, y + o.y}; }
  Vec2 operator-(Vec2 o) const { return {x - o.x, y - o.y}; }
  Vec2 operator*(double s) const { return {x * s, y * s}; }
  double norm() const { return std::hypot(x, y); }
};

/// `v` rescaled to norm `bound` when it is longer (the tasks' action limit).
inline Vec2 clip_norm(Vec2 v, double bound = 1.0) {
  const double n = v.norm();
  return n > bound ? v * (bound / n) : v;
}

}  // namespace stablebc::envs
