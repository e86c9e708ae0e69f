#pragma once
// A real serial joint (revolute or prismatic), described by one modified D-H row (Craig):
// T = RotX(alpha) TransX(a) RotZ(theta) TransZ(d), with theta (revolute) or d (prismatic) the
// joint variable. The virtual joint is the real joint.

#include "vgt/element.hpp"

namespace vgt {

struct DhRow {
  double alpha = 0.0;  // rad
  double a = 0.0;      // in
  double theta = 0.0;  // rad; the offset added to a revolute joint's variable
  double d = 0.0;      // in; the offset added to a prismatic joint's variable
};

class SerialJoint final : public ChainElement {
 public:
  enum class Kind { Revolute, Prismatic };

  SerialJoint(std::string name, Kind kind, DhRow dh, JointLimits limits);

  std::string_view type() const override {
    return kind_ == Kind::Revolute ? "revolute" : "prismatic";
  }
  int virtualCount() const override { return 1; }
  int realCount() const override { return 1; }
  std::vector<std::string> virtualNames() const override { return {name()}; }
  std::vector<std::string> realNames() const override { return {name()}; }
  bool realIsAngle(int) const override { return kind_ == Kind::Revolute; }
  bool virtualIsAngle(int) const override { return kind_ == Kind::Revolute; }
  JointLimits realLimits(int) const override { return limits_; }

  void appendSteps(VirtualModel model, int phiOffset, std::vector<ChainStep>& steps) const override;
  KinematicsStatus inverseKinematics(const double* phi, double* real,
                                     double* dRealdPhi) const override;
  KinematicsStatus forwardKinematics(const double* real, double* phi,
                                     const double* guess) const override;
  void neutralVirtual(double* phi) const override;
  bool truss(const double* phi, const Pose& base, const Pose& end, int realOffset,
             ElementTruss& out) const override;

  Kind kind() const { return kind_; }
  const DhRow& dh() const { return dh_; }

 private:
  Kind kind_;
  DhRow dh_;
  JointLimits limits_;
};

// A rigid link: a fixed transform with no joint, given as a D-H row or as xyz/rpy.
class StaticLink final : public ChainElement {
 public:
  StaticLink(std::string name, Pose transform);

  std::string_view type() const override { return "static"; }
  int virtualCount() const override { return 0; }
  int realCount() const override { return 0; }
  std::vector<std::string> virtualNames() const override { return {}; }
  std::vector<std::string> realNames() const override { return {}; }
  bool realIsAngle(int) const override { return false; }
  bool virtualIsAngle(int) const override { return false; }
  JointLimits realLimits(int) const override { return {}; }

  void appendSteps(VirtualModel model, int phiOffset, std::vector<ChainStep>& steps) const override;
  KinematicsStatus inverseKinematics(const double*, double*, double*) const override {
    return KinematicsStatus::Ok;
  }
  KinematicsStatus forwardKinematics(const double*, double*, const double*) const override {
    return KinematicsStatus::Ok;
  }
  void neutralVirtual(double*) const override {}
  bool truss(const double* phi, const Pose& base, const Pose& end, int realOffset,
             ElementTruss& out) const override;

  const Pose& transform() const { return transform_; }

 private:
  Pose transform_;
};

Pose dhTransform(const DhRow& row);
// Roll-pitch-yaw (fixed axes x, then y, then z): R = RotZ(yaw) RotY(pitch) RotX(roll).
Pose xyzRpyTransform(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy);

}  // namespace vgt
