#pragma once
// Position control's target: a straight line (and a single-axis rotation) of {P}, or a straight
// line in Phi, followed with a trapezoidal profile of one normalized path parameter u in [0, 1]
// so that translation and rotation (or every joint) arrive together.

#include "vgt/controller/resolved_rate_controller.hpp"
#include "vgt/controller/settings.hpp"
#include "vgt/types.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vgt::detail {

struct Target {
  bool active = false;
  bool joint = false;
  Pose start = Pose::Identity(), goal = Pose::Identity();  // Cartesian, in {B}
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();         // rotation axis in {B}
  double angle = 0.0;
  JointVector phiStart, phiGoal;
  double uSpeed = 0.0, uAccel = 0.0;  // limits on u's rate and acceleration
  double u = 0.0, uDot = 0.0;
};

// A Cartesian target from the present pose of {P} (and Phi) to `goal`, both in {B}.
Target cartesianTarget(const Pose& pose, const Pose& goal, const JointVector& phi,
                       const MoveProfile& profile, const MotionLimits& limits);
// A joint target from Phi to phiGoal; `isAngle(i)` tells angle joints from length joints.
template <class IsAngle>
Target jointTarget(const JointVector& phi, const JointVector& phiGoal, const MoveProfile& profile,
                   const MotionLimits& limits, IsAngle isAngle);

// The rate of u for the next step of `dt`: accelerate by at most uAccel dt, cruise at uSpeed,
// and brake early enough to stop exactly at u = 1.
double profileRate(const Target& t, double dt);

template <class IsAngle>
Target jointTarget(const JointVector& phi, const JointVector& phiGoal, const MoveProfile& profile,
                   const MotionLimits& ml, IsAngle isAngle) {
  Target t;
  t.active = true;
  t.joint = true;
  t.phiStart = phi;
  t.phiGoal = phiGoal;
  t.uSpeed = std::numeric_limits<double>::infinity();
  t.uAccel = std::numeric_limits<double>::infinity();
  for (int i = 0; i < phi.size(); ++i) {
    const double d = std::abs(phiGoal[i] - phi[i]);
    if (d < 1e-12) continue;
    const bool angle = isAngle(i);
    const double v = angle ? (profile.angularSpeed > 0.0 ? profile.angularSpeed : ml.angularSpeed)
                           : (profile.linearSpeed > 0.0 ? profile.linearSpeed : ml.linearSpeed);
    const double a = angle ? (profile.angularAccel > 0.0 ? profile.angularAccel : ml.angularAccel)
                           : (profile.linearAccel > 0.0 ? profile.linearAccel : ml.linearAccel);
    t.uSpeed = std::min(t.uSpeed, v / d);
    t.uAccel = std::min(t.uAccel, a / d);
  }
  if (!std::isfinite(t.uSpeed)) t.uSpeed = t.uAccel = 1e6;  // already there
  return t;
}

}  // namespace vgt::detail
