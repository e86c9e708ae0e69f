#include "vgt/runtime/safety_supervisor.hpp"
#include "enum_names.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

namespace vgt {

constexpr std::array<std::string_view, 10> kFaultKindNames{"none",
                                                           "E-stop",
                                                           "backend fault",
                                                           "feedback missing",
                                                           "following error",
                                                           "connect timeout",
                                                           "kinematics",
                                                           "command refused",
                                                           "measurement",
                                                           "overrun"};
static_assert(kFaultKindNames.size() == detail::countUpTo(FaultKind::Overrun));

std::string_view toString(FaultKind f) {
  return detail::nameOf(f, kFaultKindNames);
}

namespace {

void finding(SafetyFinding& f, FaultKind kind, int joint) {
  f.kind = kind;
  f.joint = joint;
}

}  // namespace

SafetySupervisor::SafetySupervisor(const Manipulator& manipulator, Backend& backend,
                                   const RuntimeConfig& config)
    : manipulator_(manipulator), backend_(backend), config_(config) {
  manipulator_.virtualToReal(manipulator_.neutralVirtual(), lastSent_);
}

double SafetySupervisor::show(int j, double v) const {
  return manipulator_.realIsAngle(j) ? radToDeg(v) : v;
}
const char* SafetySupervisor::unit(int j) const {
  return manipulator_.realIsAngle(j) ? "deg" : "in";
}

void SafetySupervisor::describe(char* buf, std::size_t n, int j, double v) const {
  std::snprintf(buf, n, "%s = %.3f %s",
                manipulator_.realNames()[static_cast<std::size_t>(j)].c_str(), show(j, v), unit(j));
}

double SafetySupervisor::maxStep(int j) const {
  return (manipulator_.realIsAngle(j) ? config_.maxRealAngleRate : config_.maxRealLengthRate) *
         config_.period;
}

// ---- operator input ---------------------------------------------------------------------------

bool SafetySupervisor::checkJog(const ControlCommand& c, char* why, std::size_t n) const {
  switch (c.kind) {
    case ControlCommand::Kind::Hold:
    case ControlCommand::Kind::MoveTo:
      return true;
    case ControlCommand::Kind::CartesianJog: {
      if (!c.twist.allFinite()) {
        std::snprintf(why, n, "jog refused: the Cartesian rate is not finite");
        return false;
      }
      // stableNorm: a component of 1e155 squares to infinity.
      const double v = c.twist.head<3>().stableNorm(), w = c.twist.tail<3>().stableNorm();
      if (v > config_.maxJogLinearRate) {
        std::snprintf(why, n, "jog refused: linear rate %.4g in/s is above %.4g in/s", v,
                      config_.maxJogLinearRate);
        return false;
      }
      if (w > config_.maxJogAngularRate) {
        std::snprintf(why, n, "jog refused: angular rate %.4g deg/s is above %.4g deg/s",
                      radToDeg(w), radToDeg(config_.maxJogAngularRate));
        return false;
      }
      if (c.frame.kind == ControlFrame::Kind::User && !c.frame.pose.matrix().allFinite()) {
        std::snprintf(why, n, "jog refused: the user frame is not finite");
        return false;
      }
      return true;
    }
    case ControlCommand::Kind::VirtualJog:
    case ControlCommand::Kind::RealJog: {
      const bool real = c.kind == ControlCommand::Kind::RealJog;
      const int dof = real ? manipulator_.realDof() : manipulator_.virtualDof();
      if (c.joint < 0 || c.joint >= dof) {
        std::snprintf(why, n, "jog refused: there is no %s joint %d (0 to %d)",
                      real ? "real" : "virtual", c.joint, dof - 1);
        return false;
      }
      const auto k = static_cast<std::size_t>(c.joint);
      const char* name =
          real ? manipulator_.realNames()[k].c_str() : manipulator_.virtualNames()[k].c_str();
      const bool angle =
          real ? manipulator_.realIsAngle(c.joint) : manipulator_.virtualIsAngle(c.joint);
      if (!std::isfinite(c.jointRate)) {
        std::snprintf(why, n, "jog refused: rate of %s = %g is not finite", name, c.jointRate);
        return false;
      }
      const double limit = angle ? config_.maxJogAngularRate : config_.maxJogLinearRate;
      if (std::abs(c.jointRate) > limit) {
        std::snprintf(why, n, "jog refused: rate of %s = %.4g %s is above %.4g %s", name,
                      angle ? radToDeg(c.jointRate) : c.jointRate, angle ? "deg/s" : "in/s",
                      angle ? radToDeg(limit) : limit, angle ? "deg/s" : "in/s");
        return false;
      }
      return true;
    }
  }
  return false;
}

bool SafetySupervisor::checkMoveTarget(const MoveTarget& t, char* why, std::size_t n) const {
  // Written so that NaN fails: a speed of 0 would mean "the controller's default" further in.
  if (!(t.speed > 0.0 && t.speed <= 1.0)) {
    std::snprintf(why, n, "move refused: speed %g is outside (0, 1]", t.speed);
    return false;
  }
  switch (t.kind) {
    case MoveTarget::Kind::Virtual:
      if (t.joints.size() != manipulator_.virtualDof()) {
        std::snprintf(why, n, "move refused: %d virtual joints given, the manipulator has %d",
                      static_cast<int>(t.joints.size()), manipulator_.virtualDof());
        return false;
      }
      for (int j = 0; j < manipulator_.virtualDof(); ++j)
        if (!std::isfinite(t.joints[j])) {
          std::snprintf(why, n, "move refused: target %s = %g is not finite",
                        manipulator_.virtualNames()[static_cast<std::size_t>(j)].c_str(),
                        t.joints[j]);
          return false;
        }
      return true;
    case MoveTarget::Kind::Real:
      if (t.joints.size() != manipulator_.realDof()) {
        std::snprintf(why, n, "move refused: %d real joints given, the manipulator has %d",
                      static_cast<int>(t.joints.size()), manipulator_.realDof());
        return false;
      }
      for (int j = 0; j < manipulator_.realDof(); ++j) {
        const double v = t.joints[j];
        if (!(v >= manipulator_.realMin()[j] && v <= manipulator_.realMax()[j])) {
          char d[64];
          describe(d, sizeof d, j, v);
          std::snprintf(why, n, "move refused: target %s is outside [%.3f, %.3f]", d,
                        show(j, manipulator_.realMin()[j]), show(j, manipulator_.realMax()[j]));
          return false;
        }
      }
      return true;
    case MoveTarget::Kind::Cartesian:
      if (!t.pose.matrix().allFinite() ||
          (t.frame.kind == ControlFrame::Kind::User && !t.frame.pose.matrix().allFinite())) {
        std::snprintf(why, n, "move refused: the target pose is not finite");
        return false;
      }
      return true;
  }
  return false;
}

bool SafetySupervisor::checkSpeedOverride(double f, char* why, std::size_t n) const {
  if (std::isfinite(f)) return true;
  std::snprintf(why, n, "speed override refused: %g is not a number", f);
  return false;
}

// ---- measurements -----------------------------------------------------------------------------

bool SafetySupervisor::checkMeasurement(const JointVector& l, SafetyFinding& f) const {
  if (l.size() != manipulator_.realDof()) {
    finding(f, FaultKind::Measurement, -1);
    std::snprintf(f.text, sizeof f.text, "measurement refused: %d values for %d real joints",
                  static_cast<int>(l.size()), manipulator_.realDof());
    return false;
  }
  for (int j = 0; j < manipulator_.realDof(); ++j) {
    const double v = l[j];
    const bool recovering = j == recovery_;
    const double tol = recovering
                           ? (manipulator_.realIsAngle(j) ? config_.recoveryMarginAngle
                                                          : config_.recoveryMarginLength)
                           : (manipulator_.realIsAngle(j) ? config_.measurementToleranceAngle
                                                          : config_.measurementToleranceLength);
    if (v >= manipulator_.realMin()[j] - tol && v <= manipulator_.realMax()[j] + tol)
      continue;  // NaN fails both
    finding(f, FaultKind::Measurement, j);
    const char* name = manipulator_.realNames()[static_cast<std::size_t>(j)].c_str();
    if (!std::isfinite(v))
      std::snprintf(f.text, sizeof f.text, "measurement refused: %s measured %g, not a position",
                    name, v);
    else
      std::snprintf(
          f.text, sizeof f.text,
          "measurement refused: %s measured %.3f %s, outside [%.3f, %.3f] by more than %.3f%s",
          name, show(j, v), unit(j), show(j, manipulator_.realMin()[j]),
          show(j, manipulator_.realMax()[j]), show(j, tol),
          recovering ? " (the recovery margin)" : "");
    return false;
  }
  return true;
}

void SafetySupervisor::noteFeedback(bool fresh) {
  missedFeedback_ = fresh ? 0 : missedFeedback_ + 1;
}

void SafetySupervisor::noteCycleEnd(bool overran) {
  overrunStreak_ = overran ? overrunStreak_ + 1 : 0;
}

void SafetySupervisor::afterReset() {
  missedFeedback_ = 0;
  followCount_.fill(0);
  resetGrace_ = config_.feedbackMissingCycles;
}

bool SafetySupervisor::supervise(const BackendStatus& status, bool commandsActive,
                                 const JointVector& measured, SafetyFinding& f) {
  if (config_.overrunFaultCycles > 0 && overrunStreak_ >= config_.overrunFaultCycles) {
    finding(f, FaultKind::Overrun, -1);
    std::snprintf(f.text, sizeof f.text,
                  "overrun: %d cycles in a row took longer than the period (%.1f ms)",
                  overrunStreak_, config_.period * 1e3);
    return false;
  }
  if (resetGrace_ > 0) {
    --resetGrace_;
  } else if (status.state == BackendState::Fault) {
    finding(f, FaultKind::Backend, status.faultJoint);
    std::snprintf(f.text, sizeof f.text, "backend fault: %s",
                  status.message.empty() ? "(no reason given)" : status.message.c_str());
    return false;
  }
  if (missedFeedback_ >= config_.feedbackMissingCycles) {
    finding(f, FaultKind::FeedbackMissing, -1);
    std::snprintf(f.text, sizeof f.text,
                  "feedback missing: no new measurement for %d cycles (%.0f ms)", missedFeedback_,
                  missedFeedback_ * config_.period * 1e3);
    return false;
  }
  if (!commandsActive) {
    followCount_.fill(0);
    return true;
  }
  for (int j = 0; j < manipulator_.realDof(); ++j) {
    const double tol =
        manipulator_.realIsAngle(j) ? config_.followingErrorAngle : config_.followingErrorLength;
    const double err = lastSent_[j] - measured[j];
    auto& n = followCount_[static_cast<std::size_t>(j)];
    // Written so that a NaN counts as beyond the tolerance (the measurement check faults on
    // it first; this does not switch itself off if it ever gets one).
    n = std::abs(err) <= tol ? 0 : n + 1;
    if (n >= config_.followingErrorCycles) {
      finding(f, FaultKind::FollowingError, j);
      std::snprintf(
          f.text, sizeof f.text,
          "following error: %s does not follow: commanded %.3f, measured %.3f %s for %d cycles",
          manipulator_.realNames()[static_cast<std::size_t>(j)].c_str(), show(j, lastSent_[j]),
          show(j, measured[j]), unit(j), n);
      return false;
    }
  }
  return true;
}

// ---- recovery ---------------------------------------------------------------------------------

const char* SafetySupervisor::name(int j) const {
  return j >= 0 && j < manipulator_.realDof()
             ? manipulator_.realNames()[static_cast<std::size_t>(j)].c_str()
             : "?";
}

bool SafetySupervisor::recoverable(int j, double v, char* why, std::size_t n) const {
  if (j < 0 || j >= manipulator_.realDof()) {
    std::snprintf(why, n, "recovery refused: there is no real joint %d (0 to %d)", j,
                  manipulator_.realDof() - 1);
    return false;
  }
  const double lo = manipulator_.realMin()[j], hi = manipulator_.realMax()[j];
  if (!std::isfinite(v)) {
    std::snprintf(why, n, "recovery refused: %s measured %g, not a position", name(j), v);
    return false;
  }
  if (v >= lo && v <= hi) {
    std::snprintf(why, n, "recovery refused: %s measured %.3f %s is inside its limits [%.3f, %.3f]",
                  name(j), show(j, v), unit(j), show(j, lo), show(j, hi));
    return false;
  }
  const double margin =
      manipulator_.realIsAngle(j) ? config_.recoveryMarginAngle : config_.recoveryMarginLength;
  if (v < lo - margin || v > hi + margin) {
    std::snprintf(why, n,
                  "recovery refused: %s measured %.3f %s is more than %.3f outside [%.3f, %.3f]: "
                  "check its encoder",
                  name(j), show(j, v), unit(j), show(j, margin), show(j, lo), show(j, hi));
    return false;
  }
  return true;
}

int SafetySupervisor::recoverableJoint(const JointVector& l) const {
  if (l.size() != manipulator_.realDof()) return -1;
  for (int j = 0; j < manipulator_.realDof(); ++j)
    if (outsideWithinMargin(j, l[j])) return j;
  return -1;
}

bool SafetySupervisor::outsideWithinMargin(int j, double v) const {
  const double lo = manipulator_.realMin()[j], hi = manipulator_.realMax()[j];
  const double margin =
      manipulator_.realIsAngle(j) ? config_.recoveryMarginAngle : config_.recoveryMarginLength;
  return (v < lo && v >= lo - margin) || (v > hi && v <= hi + margin);  // NaN fails both
}

bool SafetySupervisor::recoveryAdmits(const ControlCommand& c, double measured) const {
  if (recovery_ < 0 || c.kind != ControlCommand::Kind::RealJog || c.joint != recovery_)
    return false;
  if (measured > manipulator_.realMax()[recovery_]) return c.jointRate < 0.0;
  if (measured < manipulator_.realMin()[recovery_]) return c.jointRate > 0.0;
  return false;  // inside: the recovery is about to end; the jog starts again under the law
}

bool SafetySupervisor::recoveryDone(double measured, bool commandsActive) const {
  if (recovery_ < 0) return false;
  const double lo = manipulator_.realMin()[recovery_], hi = manipulator_.realMax()[recovery_];
  const double last = lastSent_.size() > recovery_ ? lastSent_[recovery_] : measured;
  return measured >= lo && measured <= hi && (!commandsActive || (last >= lo && last <= hi));
}

// ---- commands ---------------------------------------------------------------------------------

void SafetySupervisor::arm(const JointVector& hold) {
  lastSent_ = hold;
  followCount_.fill(0);
  if (clearance_) clearance_->rebase(hold);
}

void SafetySupervisor::swapClearanceGuard(std::unique_ptr<ClearanceGuard>& guard) {
  std::swap(clearance_, guard);
  if (clearance_ && lastSent_.size() == manipulator_.realDof()) clearance_->rebase(lastSent_);
}

bool SafetySupervisor::send(const JointVector& cmd, SafetyFinding& f) {
  if (cmd.size() != manipulator_.realDof() || lastSent_.size() != manipulator_.realDof()) {
    finding(f, FaultKind::CommandRefused, -1);
    std::snprintf(f.text, sizeof f.text, "command refused: %d values for %d real joints",
                  static_cast<int>(cmd.size()), manipulator_.realDof());
    return false;
  }
  for (int j = 0; j < manipulator_.realDof(); ++j) {
    const double v = cmd[j], prev = lastSent_[j];
    const char* name = manipulator_.realNames()[static_cast<std::size_t>(j)].c_str();
    if (!std::isfinite(v)) {
      finding(f, FaultKind::CommandRefused, j);
      std::snprintf(f.text, sizeof f.text,
                    "command refused: %s = %g is not a number (last %.4f %s)", name, v,
                    show(j, prev), unit(j));
      return false;
    }
    // During a recovery its joint may be commanded outside [min, max], but only on the side
    // it came from and never further out than the previous command: monotonically inward.
    const bool inward =
        j == recovery_ &&
        ((v > manipulator_.realMax()[j] && prev > manipulator_.realMax()[j] && v <= prev) ||
         (v < manipulator_.realMin()[j] && prev < manipulator_.realMin()[j] && v >= prev));
    if ((v < manipulator_.realMin()[j] || v > manipulator_.realMax()[j]) && j == recovery_ &&
        !inward) {
      finding(f, FaultKind::CommandRefused, j);
      std::snprintf(f.text, sizeof f.text,
                    "command refused: %s = %.4f %s moves away from its limits [%.4f, %.4f] during "
                    "recovery (last %.4f)",
                    name, show(j, v), unit(j), show(j, manipulator_.realMin()[j]),
                    show(j, manipulator_.realMax()[j]), show(j, prev));
      return false;
    }
    if ((v < manipulator_.realMin()[j] || v > manipulator_.realMax()[j]) && !inward) {
      finding(f, FaultKind::CommandRefused, j);
      std::snprintf(f.text, sizeof f.text,
                    "command refused: %s = %.4f %s is outside its limits [%.4f, %.4f]", name,
                    show(j, v), unit(j), show(j, manipulator_.realMin()[j]),
                    show(j, manipulator_.realMax()[j]));
      return false;
    }
    const double step = std::abs(v - prev), allowed = maxStep(j) + kCommandRounding;
    if (!(step <= allowed)) {
      finding(f, FaultKind::CommandRefused, j);
      std::snprintf(
          f.text, sizeof f.text,
          "command refused: %s = %.4f %s is a jump of %.4f from %.4f (at most %.4f per cycle)",
          name, show(j, v), unit(j), show(j, step), show(j, prev), show(j, allowed));
      return false;
    }
  }
  // Last, the work cell: what the per-joint checks cannot see.
  if (clearance_ && !clearance_->admits(cmd, f.text, sizeof f.text)) {
    finding(f, FaultKind::CommandRefused, -1);
    return false;
  }
  backend_.writeCommand(cmd);
  lastSent_ = cmd;
  if (clearance_) clearance_->accept();
  return true;
}

}  // namespace vgt
