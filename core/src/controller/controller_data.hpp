#pragma once
// The resolved-rate controller apart from its interface, in the spirit of pinocchio's Model and
// Data: ControllerModel is what the manipulator fixes at construction, ControllerData the state
// between steps and the per-step workspace, allocated once with the controller. No step
// allocates: every buffer here has fixed capacity or is sized before the first step.

#include "controller/clearance_constraint.hpp"
#include "controller/obstacle_objective.hpp"
#include "controller/target_profile.hpp"
#include "controller/task_pseudoinverse.hpp"
#include "vgt/controller/resolved_rate_controller.hpp"
#include "vgt/manipulator.hpp"

#include <array>

namespace vgt::detail {

class LimitPolicy;

struct ControllerModel {
  explicit ControllerModel(const Manipulator& manipulator);

  // ^P J = diag(R^T, R^T) ^B J (Eq. 4 with {F} = {B}), the controlled rows only.
  void selectTaskRows(const Pose& pose, const Jacobian& jBase, TaskJacobian& out) const;

  const Manipulator& manipulator;
  int n = 0;      // virtual dof
  int nReal = 0;  // real dof
  int m = 0;      // task rows
  unsigned taskMask = 0;
  std::array<int, 6> taskRows{};
  int blockCount = 0;                         // blocks of dL/dPhi
  std::array<int, kMaxJoints> blockOfReal{};  // the block of each real joint
  // The joint-limit objective's H = 1/2 sum ((L_i - mid_i) / half_i)^2: mid_i and 1 / half_i^2.
  JointVector realMid, realCentring;
};

// Saturation in the null space: which actuators are held, and per dL/dPhi block the projector
// onto the motions that hold them.
struct SnsWorkspace {
  std::array<char, kMaxJoints> saturated{};
  std::array<char, kMaxJoints> blockSaturated{};
  std::array<Eigen::Matrix3d, kMaxJoints> projector;
  JointVector saturatedRate;  // the held actuators' rates
  JointVector dPhiN, bestDPhi;
  JointVector dPhiNc;      // dPhiN with the held clearance rows' rates added
  TaskJacobian jw;         // J P
  TaskPseudoinverse pinv;  // of J P
};

struct ControllerData {
  explicit ControllerData(const Manipulator& manipulator)
      : obstacles(manipulator), clearance(obstacles.memberCapacity()) {}

  // From the settings (setSettings).
  const VirtualChain* chain = nullptr;
  const LimitPolicy* policy = nullptr;
  JointVector realSpeed;

  // State between steps.
  bool valid = false;
  StepResult result;
  Pose reference = Pose::Identity();  // drift-correction reference of {P} in {B}
  Twist lastCommandBase = Twist::Zero();
  JointVector lastJointRate;
  Target target;
  // dL/dPhi at the present Phi and at a trial Phi.
  std::array<ModuleJacobian, 2> dRealdPhi;
  int current = 0;

  // The task at the present Phi.
  Pose pose = Pose::Identity();
  Jacobian jacobianBase, jacobianTmp;
  TaskJacobian J, Jtmp;
  TaskPseudoinverse pinv;

  // Per-step work.
  TaskVector xdot;
  JointVector dPhi, z, work, work2, phiTrial, realTrial, dReal, lo, hi;
  JointVector taskPart, basePart, aReal, bReal;
  SnsWorkspace sns;
  ObstacleObjective obstacles;
  ClearanceWorkspace clearance;  // after `obstacles`: sized by it

  const ModuleJacobian& jacobian() const { return dRealdPhi[static_cast<std::size_t>(current)]; }
  ModuleJacobian& trialJacobian() { return dRealdPhi[static_cast<std::size_t>(1 - current)]; }
};

// What the components of a step work on.
struct StepContext {
  const ControllerModel& model;
  const ControllerSettings& settings;
  ControllerData& data;
};

}  // namespace vgt::detail
