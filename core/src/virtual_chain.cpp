#include "vgt/virtual_chain.hpp"

#include "sincos.hpp"

#include <array>
#include <stdexcept>

namespace vgt {

namespace {

Eigen::Matrix3d elementaryRotation(StepMotion m, double q) {
  const double c = std::cos(q), s = std::sin(q);
  Eigen::Matrix3d r;
  switch (m) {
    case StepMotion::RotX:
      r << 1, 0, 0, 0, c, -s, 0, s, c;
      break;
    case StepMotion::RotY:
      r << c, 0, s, 0, 1, 0, -s, 0, c;
      break;
    default:
      r << c, -s, 0, s, c, 0, 0, 0, 1;
      break;
  }
  return r;
}

int axisIndex(StepMotion m) {
  switch (m) {
    case StepMotion::RotX:
    case StepMotion::TransX:
      return 0;
    case StepMotion::RotY:
    case StepMotion::TransY:
      return 1;
    default:
      return 2;
  }
}

}  // namespace

VirtualChain::VirtualChain(std::vector<ChainStep> steps, Pose tool, int dof)
    : steps_(std::move(steps)), tool_(tool), dof_(dof) {
  if (dof_ > kMaxJoints) throw std::length_error("virtual chain has more joints than kMaxJoints");
  if (static_cast<int>(steps_.size()) > kMaxSteps)
    throw std::length_error("virtual chain has more steps than kMaxSteps");
  fixedPlan_.resize(steps_.size());
  twistTrigFrom_.assign(steps_.size(), {-1, -1});
  for (std::size_t s = 0; s < steps_.size(); ++s) {
    const Pose& f = steps_[s].fixed;
    FixedPlan& plan = fixedPlan_[s];
    plan.translates = f.translation().cwiseAbs().maxCoeff() > 0.0;
    if (f.isApprox(Pose::Identity(), 0.0)) {
      plan.kind = FixedKind::Identity;
    } else {
      // A rotation whose entries are 0 or +-1 to rounding (AngleAxis(pi/2) leaves 6e-17).
      bool permutation = true;
      for (int j = 0; permutation && j < 3; ++j) {
        int found = -1;
        for (int i = 0; i < 3; ++i) {
          const double v = f.linear()(i, j);
          if (std::abs(std::abs(v) - 1.0) < 1e-15) {
            if (found >= 0) permutation = false;
            found = i;
            plan.sign[j] = v > 0 ? 1 : -1;
          } else if (std::abs(v) > 1e-15) {
            permutation = false;
          }
        }
        if (found < 0) permutation = false;
        plan.column[j] = static_cast<signed char>(found);
      }
      plan.kind = permutation ? FixedKind::SignedPermutation : FixedKind::General;
    }
    const ChainStep& st = steps_[s];
    if (st.source != StepSource::DependentTwist) continue;
    for (int k = 0; k < 2; ++k)
      for (std::size_t e = 0; e < s; ++e) {
        const ChainStep& o = steps_[e];
        if (o.revolute() && o.source == StepSource::Linear && o.index[0] == st.index[k] &&
            o.weight == 1.0 && o.offset == 0.0)
          twistTrigFrom_[s][static_cast<std::size_t>(k)] = static_cast<int>(e);
      }
  }
}

double VirtualChain::stepValue(int s, const JointVector& phi) const {
  const ChainStep& st = steps_[static_cast<std::size_t>(s)];
  if (st.source == StepSource::DependentTwist)
    return twistOf(phi[st.index[0]], phi[st.index[1]]).tau;
  return st.offset + st.weight * phi[st.index[0]];
}

void VirtualChain::applyStep(int s, const JointVector& phi, Pose& frame) const {
  const ChainStep& st = steps_[static_cast<std::size_t>(s)];
  if (fixedPlan_[static_cast<std::size_t>(s)].kind != FixedKind::Identity) frame = frame * st.fixed;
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
  // The frame as a rotation and an origin of its own (an Isometry3d is a 4 x 4 product), and
  // per moving step its axis and origin in {B}, kept on the stack for the Jacobian pass.
  std::array<Eigen::Vector3d, kMaxSteps> axis;
  std::array<Eigen::Vector3d, kMaxSteps> origin;
  std::array<double, kMaxSteps> cosq, sinq;
  std::array<std::array<double, 2>, kMaxSteps> twistRate;  // d tau / d alpha, d tau / d beta
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  const int n = stepCount();
  for (int s = 0; s < n; ++s) {
    const auto us = static_cast<std::size_t>(s);
    const ChainStep& st = steps_[us];
    const FixedPlan& plan = fixedPlan_[us];
    if (plan.kind != FixedKind::Identity) {
      if (plan.translates) t += r * st.fixed.translation();
      if (plan.kind == FixedKind::SignedPermutation) {
        const Eigen::Matrix3d old = r;
        for (int j = 0; j < 3; ++j)
          r.col(j) = static_cast<double>(plan.sign[j]) * old.col(plan.column[j]);
      } else {
        r = r * st.fixed.linear();
      }
    }
    if (!st.moves()) continue;
    const int ax = axisIndex(st.motion);
    axis[us] = r.col(ax);
    origin[us] = t;
    if (!st.revolute()) {
      t += axis[us] * (st.offset + st.weight * phi[st.index[0]]);
      continue;
    }
    double c = 0.0, sn = 0.0;
    if (st.source == StepSource::DependentTwist) {
      // tau = 2 atan(u), u = tan(alpha/2) tan(beta/2): cos tau and sin tau are rational in u,
      // and tan(x/2) = sin x / (1 + cos x) reuses the gimbal steps' sines and cosines. No
      // tan, atan or sincos of its own (the module's |alpha|, |beta| stay far below pi).
      double half[2];
      for (int k = 0; k < 2; ++k) {
        const int from = twistTrigFrom_[us][static_cast<std::size_t>(k)];
        const double x = phi[st.index[k]];
        if (from >= 0 && cosq[static_cast<std::size_t>(from)] > -0.5)
          half[k] =
              sinq[static_cast<std::size_t>(from)] / (1.0 + cosq[static_cast<std::size_t>(from)]);
        else
          half[k] = std::tan(0.5 * x);
      }
      const double u = half[0] * half[1], k = 1.0 / (1.0 + u * u);
      c = (1.0 - u * u) * k;
      sn = 2.0 * u * k;
      // d/dx tan(x/2) = (1 + tan^2(x/2)) / 2, d atan(u) = du / (1 + u^2); the 2 cancels.
      twistRate[us] = {k * half[1] * (1.0 + half[0] * half[0]),
                       k * half[0] * (1.0 + half[1] * half[1])};
    } else {
      sinCos(st.offset + st.weight * phi[st.index[0]], sn, c);
    }
    cosq[us] = c;
    sinq[us] = sn;
    // r * Rot(axis, q): only the two columns across the axis change.
    const int i = (ax + 1) % 3, j = (ax + 2) % 3;
    const Eigen::Vector3d ci = r.col(i), cj = r.col(j);
    r.col(i) = c * ci + sn * cj;
    r.col(j) = c * cj - sn * ci;
  }
  pose.linear() = r * tool_.linear();
  pose.translation() = t + r * tool_.translation();
  pose.makeAffine();
  const Eigen::Vector3d end = pose.translation();
  jacobian.setZero(6, dof_);
  // The column's linear and angular halves as 3-vectors, never assembled into one 6-vector:
  // reading back the assembled vector in pairs stalled each product (Part/Chain).
  auto addColumn = [&jacobian](int c, double w, const Eigen::Vector3d& linear,
                               const Eigen::Vector3d* angular) {
    jacobian.col(c).head<3>() += w * linear;
    if (angular) jacobian.col(c).tail<3>() += w * *angular;
  };
  for (int s = 0; s < n; ++s) {
    const auto us = static_cast<std::size_t>(s);
    const ChainStep& st = steps_[us];
    if (!st.moves()) continue;
    const Eigen::Vector3d& a = axis[us];
    const bool revolute = st.revolute();
    const Eigen::Vector3d linear = revolute ? Eigen::Vector3d(a.cross(end - origin[us])) : a;
    const Eigen::Vector3d* angular = revolute ? &a : nullptr;
    if (st.source == StepSource::DependentTwist) {
      addColumn(st.index[0], twistRate[us][0], linear, angular);
      addColumn(st.index[1], twistRate[us][1], linear, angular);
    } else {
      addColumn(st.index[0], st.weight, linear, angular);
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

}  // namespace vgt
