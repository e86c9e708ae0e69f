#pragma once
// A test fake: a deliberately small ControlLaw (damped least squares on the virtual chain, no
// null-space objective, the paper's `stop` limit behaviour). The runtime's tests run on the
// product's law, ResolvedRateLaw; this one is for the tests that want a second law whose
// workings they know, e.g. to tell the runtime's own allocations from a law's. Nothing in
// step() allocates: every matrix has a fixed capacity.

#include "vgt/manipulator.hpp"
#include "vgt/runtime/control_law.hpp"

namespace vgt::test {

struct SimpleRateLawOptions {
  VirtualModel model = VirtualModel::Exact;
  double maxAngleRate = degToRad(20.0);  // rad/s, per virtual revolute joint
  double maxLengthRate = 2.0;            // in/s, per virtual prismatic joint
  double maxLinearSpeed = 4.0;           // in/s of {P}, for pose targets
  double maxAngularSpeed = degToRad(15.0);
  // Every real actuator's rate is kept below these (the step is scaled as a whole), so that
  // the drives can follow: a virtual rate can map to a much faster batten near a singularity.
  double maxRealLengthRate = 4.0;            // in/s
  double maxRealAngleRate = degToRad(20.0);  // rad/s
  double poseGain = 4.0;                     // 1/s: proportional approach of pose targets
  double acceleration = 2.0;                 // 1/s: full speed is reached in 1/acceleration s
  double sigmaThreshold = 0.05;              // damping starts below this sigma_min
  double maxDamping = 0.05;
  double poseTolerance = 1e-4;  // in and rad, for pose-target arrival
};

class SimpleRateLaw final : public ControlLaw {
 public:
  explicit SimpleRateLaw(const Manipulator& manipulator, SimpleRateLawOptions options = {});

  const char* name() const override { return "simple"; }
  void reset(const JointVector& phi) override;
  ControlResult step(const ControlCommand& command, double dt, JointVector& phi,
                     JointVector& real) override;

 private:
  using SmallSquare = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, 9, 9>;
  double maxRate(int virtualJoint) const;
  // Resolve a twist of {P} in {B} into dPhi (damped), filling sigma and condition.
  void resolve(const Twist& twistBase, const Pose& pose, JointVector& dPhi, ControlResult& r);
  // Try phi_ + dPhi, scaled down if a real joint would move too fast; on success commit and
  // return true. `scaled` tells whether the step was shortened.
  bool tryCommit(JointVector& dPhi, double dt, ControlResult& r, bool* scaled = nullptr);

  const Manipulator& manipulator_;
  SimpleRateLawOptions o_;
  JointVector phi_, real_, candidatePhi_, candidateReal_, targetPhi_, dPhi_;
  Jacobian jacobian_;
  TaskJacobian task_;
  ModuleJacobian moduleJacobian_;
  double profile_ = 0.0;  // MoveTo speed factor, ramps with `acceleration`
};

}  // namespace vgt::test
