// Distances from points and truss members (segments) to the obstacles of the null-space
// objective (d). Closed forms for the sphere and the capsule; the box by a short alternating
// projection between the segment and the box, which converges for these convex sets.
#include "vgt/controller/settings.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vgt {

namespace {

// Closest point of segment [p, q] to point c.
Eigen::Vector3d closestOnSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                                 const Eigen::Vector3d& c) {
  const Eigen::Vector3d d = q - p;
  const double len2 = d.squaredNorm();
  if (len2 < 1e-300) return p;
  const double t = std::clamp((c - p).dot(d) / len2, 0.0, 1.0);
  return p + t * d;
}

// Closest points between segments [p1, q1] and [p2, q2] (Ericson, Real-Time Collision
// Detection, 5.1.9).
void closestSegmentSegment(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1,
                           const Eigen::Vector3d& p2, const Eigen::Vector3d& q2,
                           Eigen::Vector3d& c1, Eigen::Vector3d& c2) {
  const Eigen::Vector3d d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0.0, t = 0.0;
  constexpr double eps = 1e-300;
  if (a <= eps && e <= eps) {
    c1 = p1;
    c2 = p2;
    return;
  }
  if (a <= eps) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= eps) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > 1e-14 * a * e ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  c1 = p1 + s * d1;
  c2 = p2 + t * d2;
}

double boxPointDistance(const BoxObstacle& box, const Eigen::Vector3d& point,
                        Eigen::Vector3d* closest) {
  const Eigen::Vector3d local = box.pose.inverse() * point;
  const Eigen::Vector3d clamped = local.cwiseMax(-box.halfExtents).cwiseMin(box.halfExtents);
  if (closest) *closest = box.pose * clamped;
  const Eigen::Vector3d outside = local - clamped;
  if (outside.squaredNorm() > 0.0) return outside.norm();
  // Inside: minus the distance to the nearest face.
  return -(box.halfExtents - local.cwiseAbs()).minCoeff();
}

}  // namespace

double distanceToObstacle(const Obstacle& obstacle, const Eigen::Vector3d& point) {
  if (const auto* s = std::get_if<SphereObstacle>(&obstacle))
    return (point - s->centre).norm() - s->radius;
  if (const auto* c = std::get_if<CapsuleObstacle>(&obstacle))
    return (point - closestOnSegment(c->a, c->b, point)).norm() - c->radius;
  return boxPointDistance(std::get<BoxObstacle>(obstacle), point, nullptr);
}

double distanceToObstacle(const Obstacle& obstacle, const Eigen::Vector3d& p,
                          const Eigen::Vector3d& q, Eigen::Vector3d* closestOnSeg) {
  if (const auto* s = std::get_if<SphereObstacle>(&obstacle)) {
    const Eigen::Vector3d c = closestOnSegment(p, q, s->centre);
    if (closestOnSeg) *closestOnSeg = c;
    return (c - s->centre).norm() - s->radius;
  }
  if (const auto* cap = std::get_if<CapsuleObstacle>(&obstacle)) {
    Eigen::Vector3d c1, c2;
    closestSegmentSegment(p, q, cap->a, cap->b, c1, c2);
    if (closestOnSeg) *closestOnSeg = c1;
    return (c1 - c2).norm() - cap->radius;
  }
  const BoxObstacle& box = std::get<BoxObstacle>(obstacle);
  // The distance along the segment is convex in the segment parameter: golden-section search
  // is exact to the tolerance and needs no special cases for edges and faces.
  const Eigen::Vector3d d = q - p;
  auto f = [&](double t) { return boxPointDistance(box, p + t * d, nullptr); };
  double lo = 0.0, hi = 1.0;
  constexpr double g = 0.6180339887498949;
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  double f1 = f(x1), f2 = f(x2);
  for (int it = 0; it < 40 && hi - lo > 1e-9; ++it) {
    if (f1 < f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - g * (hi - lo);
      f1 = f(x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + g * (hi - lo);
      f2 = f(x2);
    }
  }
  double best = 0.5 * (lo + hi), fb = f(best);
  // The ends, in case the minimum sits on one of them.
  if (const double f0 = f(0.0); f0 < fb) {
    best = 0.0;
    fb = f0;
  }
  if (const double f1e = f(1.0); f1e < fb) {
    best = 1.0;
    fb = f1e;
  }
  if (closestOnSeg) *closestOnSeg = p + best * d;
  return fb;
}

ControllerSettings ControllerSettings::paper() {
  ControllerSettings s;
  s.model = VirtualModel::Paper;
  s.damping.mode = DampingMode::Paper;
  s.limits.mode = LimitMode::Stop;
  s.driftGain = 0.0;
  constexpr double inf = std::numeric_limits<double>::infinity();
  s.motion.linearSpeed = s.motion.angularSpeed = inf;
  s.motion.realLinearSpeed = s.motion.realAngularSpeed = inf;
  return s;
}

}  // namespace vgt
