#pragma once
// SO(3) and pose helpers of the controller: the log and exp maps it needs for drift correction,
// the pose error in the task's components, and uniform twist clamping.

#include "vgt/types.hpp"

namespace vgt::detail {

// Rotation vector (axis * angle) of a rotation matrix.
Eigen::Vector3d rotationVector(const Eigen::Matrix3d& r);
// exp([w]x) r, by Rodrigues.
Eigen::Matrix3d rotatedByVector(const Eigen::Vector3d& w, const Eigen::Matrix3d& r);
// The error from `actual` to `reference` in the tool frame of `actual`, (translation,
// rotation vector), with the components outside `taskMask` zeroed.
Twist poseErrorInTool(const Pose& reference, const Pose& actual, unsigned taskMask);
// Scale a twist uniformly so that |v| <= vmax and |w| <= wmax; returns the factor.
double clampTwist(Twist& t, double vmax, double wmax);

}  // namespace vgt::detail
