#include "controller/target_profile.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vgt::detail {

// The discrete braking distance v^2 / 2a - v dt / 2 plus this step's own v dt, solved for v:
// the largest rate of u from which a stop at the end of `remaining` is still possible.
double stoppableSpeed(double remaining, double accel, double dt) {
  if (remaining <= 0.0) return 0.0;
  const double h = 0.5 * dt;
  return accel * (-h + std::sqrt(h * h + 2.0 * remaining / accel));
}

Target cartesianTarget(const Pose& pose, const Pose& goal, const JointVector& phi,
                       const MoveProfile& profile, const MotionLimits& ml) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Target t;
  t.active = true;
  t.joint = false;
  t.start = pose;
  t.goal = goal;
  const Eigen::AngleAxisd rot(goal.linear() * pose.linear().transpose());
  t.axis = rot.axis();
  t.angle = rot.angle();
  const double dist = (goal.translation() - pose.translation()).norm();
  const double v =
      profile.linearSpeed > 0.0 ? profile.linearSpeed : std::min(ml.linearSpeed, 1e300);
  const double w =
      profile.angularSpeed > 0.0 ? profile.angularSpeed : std::min(ml.angularSpeed, 1e300);
  const double a = profile.linearAccel > 0.0 ? profile.linearAccel : ml.linearAccel;
  const double aw = profile.angularAccel > 0.0 ? profile.angularAccel : ml.angularAccel;
  t.uSpeed = kInf;
  t.uAccel = kInf;
  if (dist > 1e-12) {
    t.uSpeed = std::min(t.uSpeed, v / dist);
    t.uAccel = std::min(t.uAccel, a / dist);
  }
  if (t.angle > 1e-12) {
    t.uSpeed = std::min(t.uSpeed, w / t.angle);
    t.uAccel = std::min(t.uAccel, aw / t.angle);
  }
  if (!std::isfinite(t.uSpeed)) t.uSpeed = t.uAccel = 1e6;  // already there
  t.u = 0.0;
  t.uDot = 0.0;
  t.phiStart = phi;
  t.phiGoal = phi;
  return t;
}

double profileRate(const Target& t, double dt) {
  const double remaining = 1.0 - t.u;
  double v = std::min({t.uDot + t.uAccel * dt, t.uSpeed, stoppableSpeed(remaining, t.uAccel, dt)});
  v = std::max(v, t.uDot - t.uAccel * dt);
  if (v * dt > remaining) v = remaining / dt;
  return std::max(v, 0.0);
}

}  // namespace vgt::detail
