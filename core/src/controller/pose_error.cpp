#include "controller/pose_error.hpp"

#include <algorithm>
#include <cmath>

namespace vgt::detail {

// Drift correction asks for the log map twice a step, always for a tiny rotation: there it is
// v theta / sin theta with v the axial vector of the skew part (|v| = sin theta), one atan2 and
// no quaternion. Past 90 degrees the skew part loses the axis and AngleAxis takes over.
Eigen::Vector3d rotationVector(const Eigen::Matrix3d& r) {
  const Eigen::Vector3d v(0.5 * (r(2, 1) - r(1, 2)), 0.5 * (r(0, 2) - r(2, 0)),
                          0.5 * (r(1, 0) - r(0, 1)));
  const double c = 0.5 * (r.trace() - 1.0);
  if (c > 0.0) {
    const double s2 = v.squaredNorm();
    // theta = asin(s) here, and asin(s) / s = 1 + s^2/6 + 3 s^4/40 + 5 s^6/112 + O(s^8): below
    // s = 1e-3 the series is exact in double precision (the next term is under 1e-25).
    if (s2 < 1e-6) return v * (1.0 + s2 * (1.0 / 6.0 + s2 * (3.0 / 40.0 + s2 * (5.0 / 112.0))));
    const double s = std::sqrt(s2);
    return v * (std::atan2(s, c) / s);
  }
  const Eigen::AngleAxisd aa(r);
  return aa.axis() * aa.angle();
}

// Applied to r's columns: x + (sin t / t) w x x + ((1 - cos t) / t^2) w x (w x x), t = |w|.
// The reference moves by dt * omega each step, far below 1e-2 rad; there the Taylor series of
// both factors are exact in double precision (next terms below 1e-18) and need no sin or cos.
Eigen::Matrix3d rotatedByVector(const Eigen::Vector3d& w, const Eigen::Matrix3d& r) {
  const double t2 = w.squaredNorm();
  if (t2 < 1e-300) return r;
  double a = 0.0, b = 0.0;
  if (t2 < 1e-4) {
    a = 1.0 - t2 / 6.0 * (1.0 - t2 / 20.0 * (1.0 - t2 / 42.0));
    b = 0.5 * (1.0 - t2 / 12.0 * (1.0 - t2 / 30.0 * (1.0 - t2 / 56.0)));
  } else {
    const double t = std::sqrt(t2);
    a = std::sin(t) / t;
    b = (1.0 - std::cos(t)) / t2;
  }
  Eigen::Matrix3d out;
  for (int c = 0; c < 3; ++c) {
    const Eigen::Vector3d x = r.col(c);
    const Eigen::Vector3d wx = w.cross(x);
    out.col(c) = x + a * wx + b * w.cross(wx);
  }
  return out;
}

Twist poseErrorInTool(const Pose& reference, const Pose& actual, unsigned taskMask) {
  const Eigen::Matrix3d rt = actual.linear().transpose();
  Twist e;
  e.head<3>() = rt * (reference.translation() - actual.translation());
  e.tail<3>() = rt * rotationVector(reference.linear() * rt);
  for (int c = 0; c < 6; ++c)
    if (!((taskMask >> c) & 1U)) e[c] = 0.0;
  return e;
}

double clampTwist(Twist& t, double vmax, double wmax) {
  double s = 1.0;
  const double v = t.head<3>().norm(), w = t.tail<3>().norm();
  if (v > vmax) s = std::min(s, vmax / v);
  if (w > wmax) s = std::min(s, wmax / w);
  t *= s;
  return s;
}

}  // namespace vgt::detail
