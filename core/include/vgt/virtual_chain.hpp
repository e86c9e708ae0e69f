#pragma once
// The virtual serial manipulator: forward kinematics and the analytic geometric Jacobian of a
// chain of elementary steps. Coupled columns (a joint that drives several steps, such as the
// two r_i columns of a double-octahedral module, or the dependent twist) are summed by the
// chain rule. Nothing here allocates once the chain is built.

#include "vgt/chain_step.hpp"
#include "vgt/types.hpp"

#include <array>
#include <vector>

namespace vgt {

class VirtualChain {
 public:
  VirtualChain() = default;
  // `tool` is the pose of {P} in the frame after the last step.
  VirtualChain(std::vector<ChainStep> steps, Pose tool, int dof);

  int dof() const { return dof_; }
  int stepCount() const { return static_cast<int>(steps_.size()); }
  const std::vector<ChainStep>& steps() const { return steps_; }
  const Pose& tool() const { return tool_; }

  // The value of step s's motion for virtual joints phi.
  double stepValue(int s, const JointVector& phi) const;

  // Pose of {P} in {B}.
  Pose forward(const JointVector& phi) const;
  // Pose of {P} in {B} and the geometric Jacobian in {B} with {P}'s origin as the reference
  // point: rows (v, w), columns the virtual joints.
  void evaluate(const JointVector& phi, Pose& pose, Jacobian& jacobian) const;
  // The frame after every step, frames[0..stepCount-1], in {B} (without the tool).
  void stepFrames(const JointVector& phi, Pose* frames) const;

 private:
  void applyStep(int s, const JointVector& phi, Pose& frame) const;

  // How a step's fixed transform is applied in the hot pass. Most are the identity or the
  // quarter turns of Table 1 (RotX(+-90)), which permute and negate columns: a full 3 x 3
  // product for those cost as much as the rest of the pass.
  enum class FixedKind : char { Identity, SignedPermutation, General };
  struct FixedPlan {
    FixedKind kind = FixedKind::General;
    bool translates = true;
    signed char column[3] = {0, 1, 2};  // new column j = sign[j] * old column[column[j]]
    signed char sign[3] = {1, 1, 1};
  };
  std::vector<FixedPlan> fixedPlan_;
  // Per step: the earlier steps whose cosine and sine are those of the dependent twist's alpha
  // and beta (plain revolute steps on the same joint, weight 1, offset 0), or -1.
  std::vector<std::array<int, 2>> twistTrigFrom_;

  std::vector<ChainStep> steps_;
  Pose tool_ = Pose::Identity();
  int dof_ = 0;
};

// The rows of a Jacobian (or the components of a twist) that the task controls, in Twist order:
// for SERS, ^P J without its fourth row (Eq. 6).
void selectTaskRows(const Jacobian& jacobian, TaskSelection task, TaskJacobian& rows);
void selectTaskRows(const Twist& twist, TaskSelection task, TaskVector& rows);

// ^F J = diag(R, R) ^B J for a rotation R = ^F_B R (the paper's Eq. 4); also for twists.
void rotateJacobian(const Eigen::Matrix3d& rotation, Jacobian& jacobian);
// Inline: the control step rotates half a dozen twists, and the call cost more than the work.
inline Twist rotateTwist(const Eigen::Matrix3d& rotation, const Twist& twist) {
  Twist out;
  out.head<3>() = rotation * twist.head<3>();
  out.tail<3>() = rotation * twist.tail<3>();
  return out;
}

}  // namespace vgt
