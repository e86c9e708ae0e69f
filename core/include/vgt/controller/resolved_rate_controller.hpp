#pragma once
// The resolved-rate controller of the virtual serial manipulator approach (paper Eq. 3 and
// Fig. 5):
//
//   dPhi = J+ dX + (z - J+ (J z))
//
// on the virtual chain, with J the task rows of ^P J_V (Eq. 4), J+ a damped pseudoinverse,
// and z the sum of the enabled null-space objectives. Phi is integrated, mapped to the real
// joints L by module inverse kinematics, and no real joint is ever commanded outside
// realMin()/realMax(), whatever the limit mode and objectives.
//
// Real-time use: construct and reset() outside the loop, then call one step function per
// control period. A step does not allocate: its workspace is allocated once with the
// controller and uses the fixed-capacity types of vgt/types.hpp. Not thread-safe; one
// controller per loop.

#include "vgt/controller/clearance.hpp"
#include "vgt/controller/settings.hpp"
#include "vgt/frame.hpp"
#include "vgt/manipulator.hpp"
#include "vgt/step_status.hpp"

#include <memory>
#include <string>

namespace vgt {

namespace detail {
struct ControllerModel;
struct ControllerData;
}  // namespace detail

struct StepResult {
  JointVector phi;               // virtual joints after the step
  JointVector real;              // real joints L after the step (what is commanded to the drives)
  Pose pose = Pose::Identity();  // {P} in {B}, from the chain of the selected model
  JointVector phiRate;           // dPhi/dt actually applied this step
  // The rate of {P} asked for this step after speed clamping and ramping (the position
  // profile's feed-forward for stepToTarget), and the part of the operator's command the task
  // cannot follow (for SERS, rotation about x_P), both as twists of {P} expressed in {F}
  // ({B} for stepToTarget). `correction` is the drift correction added to it, in {B}.
  Twist commanded = Twist::Zero();
  Twist unfollowable = Twist::Zero();
  Twist correction = Twist::Zero();
  double sigmaMin = 0.0;  // smallest singular value of the task Jacobian
  double sigmaMax = 0.0;
  double conditionNumber = 0.0;  // sigmaMax / sigmaMin (infinity when singular)
  double manipulability = 0.0;   // sqrt(det(J J^T)) of the task Jacobian
  double damping = 0.0;          // lambda used this step
  // 1 when the task was followed in full; below 1 when speed limits, the scale margins or
  // sns reduced it.
  double taskScale = 1.0;
  int saturatedCount = 0;  // sns: real joints held at a limit this step
  // The nearest member-obstacle pair after the step (member indices as
  // Manipulator::geometry() orders them); not valid without obstacles.
  Clearance clearance;
  // Why the step stopped, or Ok. StepCode::Held never comes from the controller: a step with
  // nothing to do is Ok.
  StepStatus status{StepCode::Ok};
  bool moved = false;  // Phi changed this step
};

// Speeds and accelerations of a move to a target. Zero or negative fields take the
// controller's MotionLimits.
struct MoveProfile {
  double linearSpeed = 0.0;   // in/s (and the speed of length joints for joint targets)
  double angularSpeed = 0.0;  // rad/s (and of angle joints)
  double linearAccel = 0.0;
  double angularAccel = 0.0;
};

class ResolvedRateController {
 public:
  explicit ResolvedRateController(const Manipulator& manipulator,
                                  const ControllerSettings& settings = {});
  ~ResolvedRateController();
  ResolvedRateController(const ResolvedRateController&) = delete;
  ResolvedRateController& operator=(const ResolvedRateController&) = delete;

  const Manipulator& manipulator() const { return manipulator_; }
  const ControllerSettings& settings() const { return settings_; }
  // Takes effect at the next step; does not move anything (may allocate: call outside the
  // hard real-time part, or between steps). Refuses (returns false and keeps the settings it
  // had) more than kMaxObstacles obstacles: the step would no longer fit the control period.
  bool setSettings(const ControllerSettings& settings);

  // Start from virtual joints Phi (or real joints L, through module forward kinematics). The
  // drift-correction reference becomes the present pose; any target is cancelled. Fails (and
  // keeps the old state) when a module cannot be assembled there; being outside a real limit
  // is allowed (motion then only ever goes back towards the range).
  KinematicsStatus reset(const JointVector& phi);
  KinematicsStatus resetFromReal(const JointVector& real);

  // The result of the last step (or of reset()).
  const StepResult& state() const;

  // Cartesian jog: `rate` = (v, w) of {P}'s origin, expressed in {F}'s axes, in in/s and rad/s.
  const StepResult& stepCartesian(const Twist& rate, const ControlFrame& frame, double dt);
  // Jog one virtual joint Phi_i at `rate` (rad/s or in/s); the others are held.
  const StepResult& stepVirtualJoint(int i, double rate, double dt);
  // Jog one real joint L_i at `rate`: through its module's kinematics, holding the module's
  // other actuators and every other module.
  const StepResult& stepRealJoint(int i, double rate, double dt);
  // Hold the task still: drift correction and null-space objectives only.
  const StepResult& stepHold(double dt) {
    return stepCartesian(Twist::Zero(), ControlFrame::base(), dt);
  }

  // Position control through the same rate loop: a straight line (and a single-axis rotation)
  // of {P} to `target`, given in {F}, or a straight line in Phi to a joint vector, with a
  // trapezoidal profile (smooth start and stop: the commanded rate never changes by more than
  // accel * dt in one step). Returns false (and sets nothing) for a non-finite target or a
  // joint vector of the wrong size.
  bool setTarget(const Pose& target, const ControlFrame& frame, const MoveProfile& profile = {});
  bool setTarget(const JointVector& phiTarget, const MoveProfile& profile = {});
  void cancelTarget();
  bool hasTarget() const;
  // One step towards the target; StepCode::TargetReached once arrived and at rest.
  const StepResult& stepToTarget(double dt);

  // Whether a Cartesian component in {F} can be followed at the present pose (for SERS in
  // {F} = {P}, wx cannot); the GUI disables such controls.
  bool followable(TaskComponent component, const ControlFrame& frame) const;
  // The part of `rate` (in {F}) that the task cannot follow at the present pose, in {F}.
  Twist unfollowablePart(const Twist& rate, const ControlFrame& frame) const;

  // "L32 min", "theta2 max" for a JointLimit result; empty otherwise. Allocates.
  std::string limitLabel(const StepResult& result) const;
  std::string limitLabel() const { return limitLabel(state()); }

  // The present pose of {F} in {B}.
  Pose framePose(const ControlFrame& frame) const;

  // Smallest distance from any real truss member to any obstacle of the settings (infinity
  // without obstacles). Not for the hard real-time part (it rebuilds the truss).
  double obstacleDistance();

 private:
  void evaluateTask();
  void beginStep();
  const StepResult& invalid();
  Eigen::Matrix3d frameRotation(const ControlFrame& frame) const;
  void reanchorReference();
  const StepResult& cartesianStep(const Twist& rateBase, double dt);
  const StepResult& jointStep(double dt);
  bool commit(double dt);
  bool commitTrial(double dt);
  void accept(double dt);

  const Manipulator& manipulator_;
  ControllerSettings settings_;
  std::unique_ptr<const detail::ControllerModel> model_;
  std::unique_ptr<detail::ControllerData> data_;  // state between steps and their workspace
};

}  // namespace vgt
