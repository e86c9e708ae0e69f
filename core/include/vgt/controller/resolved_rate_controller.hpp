#pragma once
// The resolved-rate controller of the virtual serial manipulator approach (paper Eq. 3 and
// Fig. 5, issue 3):
//
//   dPhi = J+ dX + (z - J+ (J z))
//
// on the virtual chain, with J the task rows of ^P J_V (Eq. 4), J+ a damped pseudoinverse,
// and z the sum of the enabled null-space objectives. Phi is integrated, mapped to the real
// joints L by module inverse kinematics, and no real joint is ever commanded outside
// realMin()/realMax(), whatever the limit mode and objectives.
//
// Real-time use: construct and reset() outside the loop, then call one step function per
// control period. A step does not allocate: every buffer lives in the controller and uses the
// fixed-capacity types of vgt/types.hpp. Not thread-safe; one controller per loop.

#include "vgt/controller/settings.hpp"
#include "vgt/controller/task_spectrum.hpp"
#include "vgt/frame.hpp"
#include "vgt/manipulator.hpp"
#include "vgt/step_status.hpp"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace vgt {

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
  explicit ResolvedRateController(const Manipulator& manipulator, ControllerSettings settings = {});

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
  const StepResult& state() const { return result_; }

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
  void cancelTarget() { target_.active = false; }
  bool hasTarget() const { return target_.active; }
  // One step towards the target; StepCode::TargetReached once arrived and at rest.
  const StepResult& stepToTarget(double dt);

  // Whether a Cartesian component in {F} can be followed at the present pose (for SERS in
  // {F} = {P}, wx cannot); the GUI disables such controls.
  bool followable(TaskComponent component, const ControlFrame& frame) const;
  // The part of `rate` (in {F}) that the task cannot follow at the present pose, in {F}.
  Twist unfollowablePart(const Twist& rate, const ControlFrame& frame) const;

  // "L32 min", "theta2 max" for a JointLimit result; empty otherwise. Allocates.
  std::string limitLabel(const StepResult& result) const;
  std::string limitLabel() const { return limitLabel(result_); }

  // The present pose of {F} in {B}.
  Pose framePose(const ControlFrame& frame) const;

  // Smallest distance from any real truss member to any obstacle of the settings (infinity
  // without obstacles). Not for the hard real-time part (it rebuilds the truss).
  double obstacleDistance();

 private:
  using SmallMatrix = TaskSquareMatrix;
  struct Target {
    bool active = false;
    bool joint = false;
    Pose start = Pose::Identity(), goal = Pose::Identity();  // Cartesian, in {B}
    Eigen::Vector3d axis = Eigen::Vector3d::UnitX();         // rotation axis in {B}
    double angle = 0.0;
    JointVector phiStart, phiGoal;
    double uSpeed = 0.0, uAccel = 0.0;  // limits on the normalized path parameter u in [0, 1]
    double u = 0.0, uDot = 0.0;
  };
  struct ElementInfo {
    enum class Kind { Other, DoubleOctahedral, Planar };
    const ChainElement* element = nullptr;
    ElementSlice slice;
    Kind kind = Kind::Other;
  };
  // One block of dL/dPhi: an element's real joints against its virtual joints.
  struct Block {
    int element = 0, realOffset = 0, virtualOffset = 0, rows = 0, cols = 0;
  };

  KinematicsStatus moduleIK(const JointVector& phi, JointVector& real, double* mData,
                            int* failedElement) const;
  void applyM(const JointVector& dPhi, JointVector& dReal) const;
  void applyMTransposed(const JointVector& gReal, JointVector& gPhi) const;
  void selectTaskRows(const Pose& pose, const Jacobian& jBase, TaskJacobian& out) const;
  void evaluateTask();
  void computeSingularValues();
  double dampingFor(double sigmaMin) const;
  bool factorize(const TaskJacobian& j, double lambda, const SmallMatrix* jjt = nullptr);
  void applyPseudoinverse(const TaskJacobian& j, const TaskVector& x, JointVector& out) const;
  void applyNullspacePseudoinverse(const TaskJacobian& j, const TaskVector& x,
                                   JointVector& out) const;
  void nullspaceGradient(JointVector& z);
  double logManipulability(const JointVector& phi);
  int trussSegments(const JointVector& phi);
  // Which obstacles obstacleMeasure() looks at: every one exactly (for the distance), or, in
  // the step, only those whose bounding sphere comes within reach of a member (Mark: and
  // remember which they are; Marked: only those remembered).
  enum class ObstacleScan : std::uint8_t { Exact, Mark, Marked };
  double obstacleMeasure(const JointVector& phi, double* minDistance,
                         ObstacleScan scan = ObstacleScan::Exact);
  void beginStep();
  const StepResult& invalid();
  Eigen::Matrix3d frameRotation(const ControlFrame& frame) const;
  Twist poseErrorInTool(const Pose& reference, const Pose& actual) const;
  void reanchorReference();
  const StepResult& cartesianStep(const Twist& rateBase, double dt);
  const StepResult& jointStep(double dt);
  void rateBounds(double dt);
  // Expects dReal_ = dL/dPhi dPhi_ (the callers have it, or one product away).
  bool scaleOrStop(double dt, double& scale);
  void updateProjector(int blockIndex);
  bool snsSolve(double dt, double& scale);
  bool commit(double dt);
  void accept(double dt);

  const Manipulator& manipulator_;
  ControllerSettings settings_;
  const VirtualChain* chain_ = nullptr;
  int n_ = 0;      // virtual dof
  int nReal_ = 0;  // real dof
  int m_ = 0;      // task rows
  std::array<int, 6> taskRows_{};
  std::vector<ElementInfo> elementInfo_;
  std::vector<Block> blocks_;
  std::array<int, kMaxJoints> blockOfReal_{};
  // dL/dPhi blocks (column-major, 9 doubles per block) at the present Phi and at a trial Phi.
  std::array<std::array<double, 9 * kMaxJoints>, 2> mData_{};
  int current_ = 0;
  std::vector<Eigen::Vector3d> segA_, segB_;  // real truss members, sized once
  // Per obstacle: a bounding sphere (centre, radius), and whether it is near the truss this
  // step. Sized by setSettings().
  std::vector<Eigen::Vector4d> obstacleBounds_;
  std::vector<std::uint8_t> obstacleNear_;
  JointVector realSpeed_;
  // The joint-limit objective's H = 1/2 sum ((L_i - mid_i) / half_i)^2: mid_i and 1 / half_i^2.
  JointVector realMid_, realCentring_;
  bool valid_ = false;

  StepResult result_;
  Pose reference_ = Pose::Identity();  // drift-correction reference of {P} in {B}
  Twist lastCommandBase_ = Twist::Zero();
  JointVector lastJointRate_;
  Target target_;

  // Per-step work buffers (no heap).
  Pose pose_ = Pose::Identity();
  Jacobian jacobianBase_, jacobianTmp_;
  TaskJacobian J_, Jw_, Jtmp_;
  SmallMatrix A_;                        // J J^T at the present Phi
  SmallMatrix gramWork_;                 // (J P)(J P)^T and other scratch Gram matrices
  detail::SmallCholesky cholA_;          // its Cholesky factor (!ok() when singular to round-off)
  detail::ExtremeEigenvalues spectrum_;  // of A_, warm-started along the motion
  detail::ExtremeEigenvalues spectrumSns_;  // of (J P)(J P)^T in the sns iterations
  // The factors the pseudoinverses use: J J^T + lambda^2 I, and J J^T for the null space.
  detail::SmallCholesky cholDamped_, cholWork_;
  const detail::SmallCholesky* cholExact_ = nullptr;
  // The factor of the particular solution: cholDamped_ when damped, else the exact one
  // itself (no copy).
  const detail::SmallCholesky* cholParticular_ = nullptr;
  bool dampedOnly_ = false, exactNullspace_ = true;
  TaskVector xdot_;
  JointVector dPhi_, z_, work_, work2_, phiTrial_, realTrial_, dReal_, lo_, hi_;
  JointVector dPhiN_, bestDPhi_, taskPart_, basePart_, aReal_, bReal_, saturatedRate_;
  std::array<char, kMaxJoints> saturated_{};
  std::array<char, kMaxJoints> blockSaturated_{};
  std::array<Eigen::Matrix3d, kMaxJoints> projector_;
  std::array<Pose, kMaxSteps> frames_;
};

}  // namespace vgt
