#include "vgt/elements/serial_joint.hpp"
#include <algorithm>

namespace vgt {

namespace {

// A serial joint or a static link is one rigid link from its base frame's origin to its end's.
void linkTruss(const Pose& base, const Pose& end, ElementTruss& out) {
  out.clear();
  const int a = out.addNode(base.translation());
  if ((end.translation() - base.translation()).norm() > 1e-9)
    out.addMember(a, out.addNode(end.translation()), MemberKind::Rigid);
}

}  // namespace

Pose dhTransform(const DhRow& row) {
  Pose t = Pose::Identity();
  t.rotate(Eigen::AngleAxisd(row.alpha, Eigen::Vector3d::UnitX()));
  t.translate(Eigen::Vector3d(row.a, 0.0, 0.0));
  t.rotate(Eigen::AngleAxisd(row.theta, Eigen::Vector3d::UnitZ()));
  t.translate(Eigen::Vector3d(0.0, 0.0, row.d));
  return t;
}

Pose xyzRpyTransform(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy) {
  Pose t = Pose::Identity();
  t.translate(xyz);
  t.rotate(Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
           Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
           Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()));
  return t;
}

SerialJoint::SerialJoint(std::string name, Kind kind, DhRow dh, JointLimits limits)
    : ChainElement(std::move(name)), kind_(kind), dh_(dh), limits_(limits) {}

void SerialJoint::appendSteps(VirtualModel, int phiOffset, std::vector<ChainStep>& steps) const {
  ChainStep step;
  step.fixed = Pose::Identity();
  step.fixed.rotate(Eigen::AngleAxisd(dh_.alpha, Eigen::Vector3d::UnitX()));
  step.fixed.translate(Eigen::Vector3d(dh_.a, 0.0, 0.0));
  step.index[0] = phiOffset;
  if (kind_ == Kind::Revolute) {
    step.motion = StepMotion::RotZ;
    step.offset = dh_.theta;
    steps.push_back(step);
    if (dh_.d != 0.0) {
      ChainStep tail;
      tail.fixed = Pose(Eigen::Translation3d(0.0, 0.0, dh_.d));
      steps.push_back(tail);
    }
  } else {
    step.fixed.rotate(Eigen::AngleAxisd(dh_.theta, Eigen::Vector3d::UnitZ()));
    step.motion = StepMotion::TransZ;
    step.offset = dh_.d;
    steps.push_back(step);
  }
}

KinematicsStatus SerialJoint::inverseKinematics(const double* phi, double* real,
                                                double* dRealdPhi) const {
  real[0] = phi[0];
  if (dRealdPhi) dRealdPhi[0] = 1.0;
  return KinematicsStatus::Ok;
}

KinematicsStatus SerialJoint::forwardKinematics(const double* real, double* phi,
                                                const double*) const {
  phi[0] = real[0];
  return KinematicsStatus::Ok;
}

void SerialJoint::neutralVirtual(double* phi) const {
  phi[0] = std::clamp(0.0, limits_.min, limits_.max);
}

bool SerialJoint::truss(const double*, const Pose& base, const Pose& end, int,
                        ElementTruss& out) const {
  linkTruss(base, end, out);
  return true;
}

StaticLink::StaticLink(std::string name, Pose transform)
    : ChainElement(std::move(name)), transform_(transform) {}

void StaticLink::appendSteps(VirtualModel, int, std::vector<ChainStep>& steps) const {
  ChainStep step;
  step.fixed = transform_;
  steps.push_back(step);
}

bool StaticLink::truss(const double*, const Pose& base, const Pose& end, int,
                       ElementTruss& out) const {
  linkTruss(base, end, out);
  return true;
}

}  // namespace vgt
