#include "simple_rate_law.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <limits>

namespace vgt::test {
namespace {
using Small6 = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, 6, 6>;

Eigen::Matrix3d frameInBase(const ControlFrame& f, const Pose& toolInBase) {
  switch (f.kind) {
    case ControlFrame::Kind::Base:
      return Eigen::Matrix3d::Identity();
    case ControlFrame::Kind::Tool:
      return toolInBase.linear();
    case ControlFrame::Kind::User:
      return f.pose.linear();
  }
  return Eigen::Matrix3d::Identity();
}

Twist rotate(const Eigen::Matrix3d& r, const Twist& t) {
  Twist out;
  out.head<3>() = r * t.head<3>();
  out.tail<3>() = r * t.tail<3>();
  return out;
}
}  // namespace

SimpleRateLaw::SimpleRateLaw(const Manipulator& manipulator, SimpleRateLawOptions options)
    : manipulator_(manipulator), o_(options) {
  reset(manipulator_.neutralVirtual());
}

double SimpleRateLaw::maxRate(int i) const {
  return manipulator_.virtualIsAngle(i) ? o_.maxAngleRate : o_.maxLengthRate;
}

void SimpleRateLaw::reset(const JointVector& phi) {
  phi_ = phi;
  if (manipulator_.virtualToReal(phi_, real_) != KinematicsStatus::Ok)
    real_.setZero(manipulator_.realDof());
  profile_ = 0.0;
}

void SimpleRateLaw::resolve(const Twist& twistBase, const Pose& pose, JointVector& dPhi,
                            ControlResult& r) {
  // Eq. 4: the task is controlled in {P}; rotate both the Jacobian and the twist there and
  // drop the rows the task does not control.
  const Eigen::Matrix3d rPB = pose.linear().transpose();
  rotateJacobian(rPB, jacobian_);
  const Twist xP = rotate(rPB, twistBase);
  const TaskSelection sel = manipulator_.task();
  const int rows = sel.count(), n = manipulator_.virtualDof();
  task_.resize(rows, n);
  TaskVector x(rows);
  int k = 0;
  for (int c = 0; c < 6; ++c) {
    if (!sel.controls(static_cast<TaskComponent>(c))) continue;
    task_.row(k) = jacobian_.row(c);
    x(k) = xP(c);
    ++k;
  }
  Small6 a = task_ * task_.transpose();
  Eigen::SelfAdjointEigenSolver<Small6> eig(a, Eigen::EigenvaluesOnly);
  const double lmin = std::max(0.0, eig.eigenvalues().minCoeff());
  const double lmax = std::max(0.0, eig.eigenvalues().maxCoeff());
  r.sigmaMin = std::sqrt(lmin);
  r.conditionNumber = lmin > 0.0 ? std::sqrt(lmax / lmin) : std::numeric_limits<double>::infinity();
  // Damping rises only near a singularity, from the smallest singular value.
  double lambda2 = 0.0;
  if (r.sigmaMin < o_.sigmaThreshold) {
    const double s = r.sigmaMin / o_.sigmaThreshold;
    lambda2 = (1.0 - s * s) * o_.maxDamping * o_.maxDamping;
  }
  a.diagonal().array() += lambda2;
  const TaskVector y = a.ldlt().solve(x);
  dPhi.noalias() = task_.transpose() * y;
  if (lambda2 > 0.0) r.damped = true;
}

bool SimpleRateLaw::tryCommit(JointVector& dPhi, double dt, ControlResult& r, bool* scaled) {
  if (scaled) *scaled = false;
  // Two passes at most: the map Phi -> L is smooth, so one rescale by the worst ratio brings
  // every actuator within its rate (with a small margin for the curvature).
  for (int pass = 0; pass < 3; ++pass) {
    candidatePhi_ = phi_ + dPhi;
    if (manipulator_.virtualToReal(candidatePhi_, candidateReal_) != KinematicsStatus::Ok) {
      r.status.code = StepCode::Unassemblable;
      return false;
    }
    double worst = 0.0;
    for (int j = 0; j < manipulator_.realDof(); ++j) {
      const double maxStep =
          (manipulator_.realIsAngle(j) ? o_.maxRealAngleRate : o_.maxRealLengthRate) * dt;
      worst = std::max(worst, std::abs(candidateReal_[j] - real_[j]) / maxStep);
    }
    if (worst <= 1.0) break;
    if (pass == 2) {
      r.status.code = StepCode::Unassemblable;
      return false;
    }
    dPhi /= worst * 1.01;
    if (scaled) *scaled = true;
  }
  const JointVector& lo = manipulator_.realMin();
  const JointVector& hi = manipulator_.realMax();
  for (int j = 0; j < manipulator_.realDof(); ++j) {
    if (candidateReal_[j] < lo[j] || candidateReal_[j] > hi[j]) {
      r.status.code = StepCode::JointLimit;
      r.status.joint = j;
      r.status.atMax = candidateReal_[j] > hi[j];
      return false;
    }
  }
  phi_ = candidatePhi_;
  real_ = candidateReal_;
  return true;
}

ControlResult SimpleRateLaw::step(const ControlCommand& c, double dt, JointVector& phi,
                                  JointVector& real) {
  ControlResult r;
  r.sigmaMin = std::numeric_limits<double>::quiet_NaN();
  const int n = manipulator_.virtualDof();
  const double scale = std::clamp(c.scale, 0.0, 1.0);
  dPhi_.setZero(n);
  if (c.fresh) profile_ = 0.0;

  // Scale the whole step so that no virtual joint exceeds its rate limit, then commit it.
  auto commitWithinRates = [&] {
    double over = 1.0;
    for (int i = 0; i < n; ++i) over = std::max(over, std::abs(dPhi_[i]) / maxRate(i));
    dPhi_ *= dt / over;
    tryCommit(dPhi_, dt, r);
  };
  switch (c.kind) {
    case ControlCommand::Kind::Hold:
      r.status.code = StepCode::Held;
      break;

    case ControlCommand::Kind::VirtualJog:
      if (c.joint < 0 || c.joint >= n) {
        r.status.code = StepCode::InvalidCommand;
        break;
      }
      dPhi_[c.joint] = std::clamp(c.jointRate * scale, -maxRate(c.joint), maxRate(c.joint)) * dt;
      r.status.code = StepCode::Ok;
      tryCommit(dPhi_, dt, r);
      break;

    case ControlCommand::Kind::RealJog: {
      // Through the module Jacobian: the jogged actuator moves, the module's others hold.
      int element = -1;
      for (int e = 0; e < static_cast<int>(manipulator_.elements().size()); ++e) {
        const auto& sl = manipulator_.slice(e);
        const int rc = manipulator_.elements()[static_cast<std::size_t>(e)]->realCount();
        if (c.joint >= sl.realOffset && c.joint < sl.realOffset + rc) element = e;
      }
      const auto* el =
          element >= 0 ? manipulator_.elements()[static_cast<std::size_t>(element)].get() : nullptr;
      if (!el || el->realCount() != el->virtualCount() || el->realCount() > 9) {
        r.status.code = StepCode::InvalidCommand;
        break;
      }
      manipulator_.virtualToReal(phi_, candidateReal_, &moduleJacobian_);
      const auto& sl = manipulator_.slice(element);
      const int k = el->realCount();
      SmallSquare b(k, k);
      for (int i = 0; i < k; ++i)
        for (int j = 0; j < k; ++j)
          b(i, j) = moduleJacobian_.at(sl.realOffset + i, sl.virtualOffset + j);
      Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, 9, 1> rhs =
          Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, 9, 1>::Zero(k);
      rhs[c.joint - sl.realOffset] = c.jointRate * scale;
      Eigen::ColPivHouseholderQR<SmallSquare> qr(b);
      if (qr.rank() < k) {
        r.status.code = StepCode::Singular;
        break;
      }
      const auto x = qr.solve(rhs).eval();
      double over = 1.0;
      for (int i = 0; i < k; ++i)
        over = std::max(over, std::abs(x[i]) / maxRate(sl.virtualOffset + i));
      for (int i = 0; i < k; ++i) dPhi_[sl.virtualOffset + i] = x[i] / over * dt;
      r.status.code = StepCode::Ok;
      tryCommit(dPhi_, dt, r);
      break;
    }

    case ControlCommand::Kind::CartesianJog: {
      Pose pose;
      manipulator_.chain(o_.model).evaluate(phi_, pose, jacobian_);
      const Eigen::Matrix3d rBF = frameInBase(c.frame, pose);
      const Twist xB = rotate(rBF, c.twist * scale);
      r.status.code = StepCode::Ok;
      // What the task cannot follow: the uncontrolled components of the twist in {P}, shown in {F}.
      const Twist xP = rotate(pose.linear().transpose(), xB);
      Twist lost = Twist::Zero();
      for (int i = 0; i < 6; ++i)
        if (!manipulator_.task().controls(static_cast<TaskComponent>(i))) lost[i] = xP[i];
      r.unfollowable = rotate(rBF.transpose() * pose.linear(), lost);
      resolve(xB, pose, dPhi_, r);
      commitWithinRates();
      break;
    }

    case ControlCommand::Kind::MoveTo: {
      const MoveTarget& t = c.target;
      const double speed = std::clamp(t.speed, 0.0, 1.0) * scale;
      if (t.kind == MoveTarget::Kind::Cartesian) {
        Pose pose;
        manipulator_.chain(o_.model).evaluate(phi_, pose, jacobian_);
        const Pose frame = t.frame.kind == ControlFrame::Kind::User   ? t.frame.pose
                           : t.frame.kind == ControlFrame::Kind::Tool ? pose
                                                                      : Pose::Identity();
        const Pose goal = frame * t.pose;
        Twist err;
        err.head<3>() = goal.translation() - pose.translation();
        const Eigen::AngleAxisd aa(goal.linear() * pose.linear().transpose());
        err.tail<3>() = aa.angle() * aa.axis();
        // Arrival is judged on the controlled components only (in {P}).
        const Twist errP = rotate(pose.linear().transpose(), err);
        double worst = 0.0;
        for (int i = 0; i < 6; ++i)
          if (manipulator_.task().controls(static_cast<TaskComponent>(i)))
            worst = std::max(worst, std::abs(errP[i]));
        if (worst < o_.poseTolerance) {
          r.status.code = StepCode::TargetReached;
          break;
        }
        profile_ = std::min(1.0, profile_ + o_.acceleration * dt);
        Twist xB = err * o_.poseGain;
        const double lin = xB.head<3>().norm(), ang = xB.tail<3>().norm();
        const double lim = std::max({1.0, lin / (o_.maxLinearSpeed * speed + 1e-12),
                                     ang / (o_.maxAngularSpeed * speed + 1e-12)});
        xB *= profile_ / lim;
        r.status.code = StepCode::Ok;
        resolve(xB, pose, dPhi_, r);
        commitWithinRates();
        break;
      }
      if (c.fresh || targetPhi_.size() != n) {
        if (t.kind == MoveTarget::Kind::Virtual) {
          targetPhi_ = t.joints;
        } else if (manipulator_.realToVirtual(t.joints, targetPhi_, &phi_) !=
                   KinematicsStatus::Ok) {
          r.status.code = StepCode::Unreachable;
          break;
        }
      }
      if (targetPhi_.size() != n) {
        r.status.code = StepCode::Unreachable;
        break;
      }
      // A straight line in Phi, all joints arriving together; the speed factor ramps up with
      // the acceleration and down as sqrt(2 a d), so the commanded rate has no steps.
      const JointVector e = targetPhi_ - phi_;
      double d = 0.0;  // seconds at full speed
      for (int i = 0; i < n; ++i) d = std::max(d, std::abs(e[i]) / maxRate(i));
      if (d <= 0.0) {
        r.status.code = StepCode::TargetReached;
        break;
      }
      profile_ =
          std::min({speed, profile_ + o_.acceleration * dt, std::sqrt(2.0 * o_.acceleration * d)});
      // Never stall short of the target: creep at a small floor speed at the very end.
      const double advance = std::max(profile_, 0.01 * speed) * dt;
      r.status.code = StepCode::Ok;
      if (advance >= d) {
        dPhi_ = e;
        bool scaled = false;
        if (tryCommit(dPhi_, dt, r, &scaled) && !scaled) {
          phi_ = targetPhi_;
          if (manipulator_.virtualToReal(phi_, real_) != KinematicsStatus::Ok)
            r.status.code = StepCode::Unreachable;
          else
            r.status.code = StepCode::TargetReached;
        }
      } else {
        dPhi_ = e * (advance / d);
        tryCommit(dPhi_, dt, r);
      }
      break;
    }
  }
  phi = phi_;
  real = real_;
  return r;
}

}  // namespace vgt::test
