#pragma once
// Shared numeric types of the core. Sizes are bounded at compile time so that the control
// step can run on fixed-capacity Eigen storage and never touches the heap.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace vgt {

// Largest virtual or real joint count a manipulator may have (the 100-dof benchmark chain
// fits with room to spare).
inline constexpr int kMaxJoints = 128;
// Largest number of elementary virtual steps (a double-octahedral module uses five or six).
inline constexpr int kMaxSteps = 4 * kMaxJoints;

using JointVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxJoints, 1>;
// Geometric Jacobian: rows (vx, vy, vz, wx, wy, wz), one column per virtual joint.
using Jacobian = Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::ColMajor, 6, kMaxJoints>;
// The controlled rows of a Jacobian (at most six).
using TaskJacobian =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, 6, kMaxJoints>;
using TaskVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, 6, 1>;
using Twist = Eigen::Matrix<double, 6, 1>;
using Pose = Eigen::Isometry3d;

inline constexpr double degToRad(double deg) {
  return deg * std::numbers::pi / 180.0;
}
inline constexpr double radToDeg(double rad) {
  return rad * 180.0 / std::numbers::pi;
}

// Roll, pitch, yaw (rad) of R = RotZ(yaw) RotY(pitch) RotX(roll), the convention of every
// "rpy" in the files, with pitch in [-pi/2, pi/2]. (Eigen's eulerAngles(2, 1, 0) keeps its
// first angle in [0, pi] and so may read roll 90, pitch -1, yaw 0 as -90, -179, 180: the same
// rotation, but not what a person expects to read or to type back.)
inline Eigen::Vector3d rpyFromRotation(const Eigen::Matrix3d& r) {
  return {std::atan2(r(2, 1), r(2, 2)), std::asin(std::clamp(-r(2, 0), -1.0, 1.0)),
          std::atan2(r(1, 0), r(0, 0))};
}

// Which Cartesian components of {P} the task controls, in the order of a Twist.
enum class TaskComponent : int { Vx = 0, Vy, Vz, Wx, Wy, Wz };

struct TaskSelection {
  unsigned mask = 0x3F;  // bit i set: Twist component i is controlled

  bool controls(TaskComponent c) const { return (mask >> static_cast<int>(c)) & 1U; }
  int count() const { return __builtin_popcount(mask); }
};

// Which virtual serial model stands for each double-octahedral module.
enum class VirtualModel {
  Paper,  // Table 1 as printed: the extensible gimbal only
  Exact,  // the gimbal plus the dependent twist tau(alpha, beta) the real module has
};

}  // namespace vgt
