#pragma once
// Member-obstacle distances computed here, apart from the product's distanceToObstacle: the
// distance from a point to the obstacle by its own closed form, minimised along the member by
// dense sampling and a ternary refinement (the distance from a point moving along a segment
// to a convex set is convex in the segment parameter). Used by the clearance tests of the
// controller and of vgt-sim.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>

namespace vgt::independent {

inline double pointSphere(const Eigen::Vector3d& p, const Eigen::Vector3d& centre, double r) {
  return (p - centre).norm() - r;
}

// The box as centre, rotation (columns: its axes in {B}) and half extents.
inline double pointBox(const Eigen::Vector3d& p, const Eigen::Vector3d& centre,
                       const Eigen::Matrix3d& axes, const Eigen::Vector3d& half) {
  const Eigen::Vector3d local = axes.transpose() * (p - centre);
  Eigen::Vector3d out;
  double inside = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    out[k] = std::max(std::abs(local[k]) - half[k], 0.0);
    inside = std::min(inside, half[k] - std::abs(local[k]));
  }
  const double n = out.norm();
  return n > 0.0 ? n : -inside;
}

inline double pointCapsule(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                           const Eigen::Vector3d& b, double r) {
  const Eigen::Vector3d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - (a + t * ab)).norm() - r;
}

// min over the segment [a, b] of f(point).
template <class F>
double segmentMinimum(const Eigen::Vector3d& a, const Eigen::Vector3d& b, F f) {
  constexpr int kSamples = 256;
  int best = 0;
  double fb = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= kSamples; ++i) {
    const double v = f(a + (static_cast<double>(i) / kSamples) * (b - a));
    if (v < fb) {
      fb = v;
      best = i;
    }
  }
  double lo = std::max(0, best - 1) / static_cast<double>(kSamples);
  double hi = std::min(kSamples, best + 1) / static_cast<double>(kSamples);
  for (int it = 0; it < 100; ++it) {
    const double m1 = lo + (hi - lo) / 3.0, m2 = hi - (hi - lo) / 3.0;
    if (f(a + m1 * (b - a)) < f(a + m2 * (b - a)))
      hi = m2;
    else
      lo = m1;
  }
  return std::min(fb, f(a + 0.5 * (lo + hi) * (b - a)));
}

}  // namespace vgt::independent
