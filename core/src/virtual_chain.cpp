#include "vgt/virtual_chain.hpp"

#include <array>
#include <stdexcept>

namespace vgt {

namespace {

Eigen::Matrix3d elementaryRotation(StepMotion m, double q) {
  const double c = std::cos(q), s = std::sin(q);
  Eigen::Matrix3d r;
  switch (m) {
    case StepMotion::RotX: r << 1, 0, 0, 0, c, -s, 0, s, c; break;
    case StepMotion::RotY: r << c, 0, s, 0, 1, 0, -s, 0, c; break;
    default: r << c, -s, 0, s, c, 0, 0, 0, 1; break;
  }
  return r;
}

int axisIndex(StepMotion m) {
  switch (m) {
    case StepMotion::RotX:
    case StepMotion::TransX: return 0;
    case StepMotion::RotY:
    case StepMotion::TransY: return 1;
    default: return 2;
  }
}

}  // namespace

VirtualChain::VirtualChain(std::vector<ChainStep> steps, Pose tool, int dof)
    : steps_(std::move(steps)), tool_(tool), dof_(dof) {
  if (dof_ > kMaxJoints) throw std::length_error("virtual chain has more joints than kMaxJoints");
  if (static_cast<int>(steps_.size()) > kMaxSteps) throw std::length_error("virtual chain has more steps than kMaxSteps");
  fixedIsIdentity_.reserve(steps_.size());
  for (const auto& s : steps_) fixedIsIdentity_.push_back(s.fixed.isApprox(Pose::Identity(), 0.0));
}

double VirtualChain::stepValue(int s, const JointVector& phi) const {
  const ChainStep& st = steps_[static_cast<std::size_t>(s)];
  if (st.source == StepSource::DependentTwist) return twistOf(phi[st.index[0]], phi[st.index[1]]).tau;
  return st.offset + st.weight * phi[st.index[0]];
}

void VirtualChain::applyStep(int s, const JointVector& phi, Pose& frame) const {
  const ChainStep& st = steps_[static_cast<std::size_t>(s)];
  if (!fixedIsIdentity_[static_cast<std::size_t>(s)]) frame = frame * st.fixed;
  if (!st.moves()) return;
  const double q = stepValue(s, phi);
  if (st.revolute()) {
    frame.linear() = frame.linear() * elementaryRotation(st.motion, q);
  } else {
    frame.translation() += frame.linear().col(axisIndex(st.motion)) * q;
  }
}

Pose VirtualChain::forward(const JointVector& phi) const {
  Pose frame = Pose::Identity();
  for (int s = 0; s < stepCount(); ++s) applyStep(s, phi, frame);
  return frame * tool_;
}

void VirtualChain::stepFrames(const JointVector& phi, Pose* frames) const {
  Pose frame = Pose::Identity();
  for (int s = 0; s < stepCount(); ++s) {
    applyStep(s, phi, frame);
    frames[s] = frame;
  }
}

void VirtualChain::evaluate(const JointVector& phi, Pose& pose, Jacobian& jacobian) const {
  // Axis and origin (in {B}) of every moving step, kept on the stack for the second pass.
  // The dependent twist's derivatives too: tan and atan are the dearest part of the pass.
  std::array<Eigen::Vector3d, kMaxSteps> axis;
  std::array<Eigen::Vector3d, kMaxSteps> origin;
  std::array<TwistValue, kMaxSteps> twist;
  Pose frame = Pose::Identity();
  for (int s = 0; s < stepCount(); ++s) {
    const ChainStep& st = steps_[static_cast<std::size_t>(s)];
    if (!fixedIsIdentity_[static_cast<std::size_t>(s)]) frame = frame * st.fixed;
    if (st.moves()) {
      axis[static_cast<std::size_t>(s)] = frame.linear().col(axisIndex(st.motion));
      origin[static_cast<std::size_t>(s)] = frame.translation();
      double q = 0.0;
      if (st.source == StepSource::DependentTwist) {
        twist[static_cast<std::size_t>(s)] = twistOf(phi[st.index[0]], phi[st.index[1]]);
        q = twist[static_cast<std::size_t>(s)].tau;
      } else {
        q = st.offset + st.weight * phi[st.index[0]];
      }
      if (st.revolute()) {
        frame.linear() = frame.linear() * elementaryRotation(st.motion, q);
      } else {
        frame.translation() += axis[static_cast<std::size_t>(s)] * q;
      }
    }
  }
  pose = frame * tool_;
  const Eigen::Vector3d end = pose.translation();
  jacobian.setZero(6, dof_);
  for (int s = 0; s < stepCount(); ++s) {
    const ChainStep& st = steps_[static_cast<std::size_t>(s)];
    if (!st.moves()) continue;
    const Eigen::Vector3d& a = axis[static_cast<std::size_t>(s)];
    Twist col;
    if (st.revolute()) {
      col << a.cross(end - origin[static_cast<std::size_t>(s)]), a;
    } else {
      col << a, Eigen::Vector3d::Zero();
    }
    if (st.source == StepSource::DependentTwist) {
      const TwistValue& tw = twist[static_cast<std::size_t>(s)];
      jacobian.col(st.index[0]) += tw.dAlpha * col;
      jacobian.col(st.index[1]) += tw.dBeta * col;
    } else {
      jacobian.col(st.index[0]) += st.weight * col;
    }
  }
}

void selectTaskRows(const Jacobian& jacobian, TaskSelection task, TaskJacobian& rows) {
  rows.resize(task.count(), jacobian.cols());
  int r = 0;
  for (int i = 0; i < 6; ++i)
    if (task.controls(static_cast<TaskComponent>(i))) rows.row(r++) = jacobian.row(i);
}

void selectTaskRows(const Twist& twist, TaskSelection task, TaskVector& rows) {
  rows.resize(task.count());
  int r = 0;
  for (int i = 0; i < 6; ++i)
    if (task.controls(static_cast<TaskComponent>(i))) rows[r++] = twist[i];
}

void rotateJacobian(const Eigen::Matrix3d& rotation, Jacobian& jacobian) {
  jacobian.topRows<3>() = rotation * jacobian.topRows<3>();
  jacobian.bottomRows<3>() = rotation * jacobian.bottomRows<3>();
}

Twist rotateTwist(const Eigen::Matrix3d& rotation, const Twist& twist) {
  Twist out;
  out << rotation * twist.head<3>(), rotation * twist.tail<3>();
  return out;
}

}  // namespace vgt
