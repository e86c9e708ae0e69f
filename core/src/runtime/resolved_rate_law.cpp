#include "vgt/runtime/resolved_rate_law.hpp"

#include <algorithm>
#include <cmath>

namespace vgt {

ResolvedRateLaw::ResolvedRateLaw(const Manipulator& manipulator, ControllerSettings settings)
    : m_(manipulator), controller_(manipulator, std::move(settings)) {}

void ResolvedRateLaw::reset(const JointVector& phi) {
  // Settings chosen while disabled apply from the first cycle after enable.
  applyRequestedSettings();
  // The runtime only resets to Phi computed by module FK from measured lengths, which the
  // controller accepts (being outside a real limit is allowed; it then only moves back in).
  controller_.reset(phi);
}

ControlFrame ResolvedRateLaw::toControlFrame(const CommandFrame& f) {
  switch (f.kind) {
    case FrameKind::Base:
      return ControlFrame::base();
    case FrameKind::Tool:
      return ControlFrame::tool();
    case FrameKind::User:
      return ControlFrame::user(f.userInBase);
  }
  return ControlFrame::base();
}

ControlResult ResolvedRateLaw::translate(const StepResult& s, bool targetMove) const {
  ControlResult r;
  r.sigmaMin = s.sigmaMin;
  r.conditionNumber = s.conditionNumber;
  r.unfollowable = s.unfollowable;
  r.limitJoint = s.limitJoint;
  r.limitAtMax = s.limitAtMax;
  switch (s.stopReason) {
    case StopReason::None:
      r.outcome = s.damping > 0.0 ? ControlOutcome::Singular : ControlOutcome::Ok;
      // sns reports the most critical saturated joint while it carries on; only a stop is a
      // "limit reached" for the runtime.
      r.limitJoint = -1;
      break;
    case StopReason::JointLimit:
      r.outcome = ControlOutcome::LimitReached;
      r.reason = "a real joint limit stops the motion";
      break;
    case StopReason::TargetReached:
      r.outcome = targetMove ? ControlOutcome::Arrived : ControlOutcome::Ok;
      break;
    case StopReason::Singular:
      r.outcome = ControlOutcome::Failed;
      r.reason = "singular: the undamped (paper) pseudoinverse has no solution here";
      break;
    case StopReason::Unassemblable:
      r.outcome = ControlOutcome::Failed;
      r.reason = "a module cannot be assembled there";
      break;
    case StopReason::NoTarget:
      r.outcome = ControlOutcome::Failed;
      r.reason = "no target";
      break;
    case StopReason::InvalidCommand:
      r.outcome = ControlOutcome::Failed;
      r.reason = "invalid command";
      break;
  }
  return r;
}

bool ResolvedRateLaw::requestSettings(const ControllerSettings& settings, std::string* error) {
  if (settings.obstacles.size() > kMaxObstacles) {
    if (error)
      *error = std::to_string(settings.obstacles.size()) + " obstacles refused: at most " +
               std::to_string(kMaxObstacles) + " fit the control period";
    return false;
  }
  std::lock_guard lock(requestMutex_);
  requested_ = settings;
  requestPending_.store(true, std::memory_order_release);
  return true;
}

void ResolvedRateLaw::applyRequestedSettings() {
  if (!requestPending_.load(std::memory_order_acquire)) return;
  // A caller writing new settings right now: take them next cycle rather than wait.
  std::unique_lock lock(requestMutex_, std::try_to_lock);
  if (!lock.owns_lock()) return;
  controller_.setSettings(requested_);
  requestPending_.store(false, std::memory_order_relaxed);
}

ControlResult ResolvedRateLaw::step(const ControlCommand& c, double dt, JointVector& phi,
                                    JointVector& real) {
  applyRequestedSettings();
  const double scale = std::clamp(c.scale, 0.0, 1.0);
  ControlResult r;
  switch (c.kind) {
    case ControlCommand::Kind::Hold: {
      controller_.cancelTarget();
      const StepResult& s = controller_.state();
      phi = s.phi;
      real = s.real;
      r.outcome = ControlOutcome::Held;
      r.sigmaMin = s.sigmaMin;
      r.conditionNumber = s.conditionNumber;
      return r;
    }
    case ControlCommand::Kind::CartesianJog:
      r = translate(controller_.stepCartesian(c.twist * scale, toControlFrame(c.frame), dt), false);
      break;
    case ControlCommand::Kind::VirtualJog:
      r = translate(controller_.stepVirtualJoint(c.joint, c.jointRate * scale, dt), false);
      break;
    case ControlCommand::Kind::RealJog:
      r = translate(controller_.stepRealJoint(c.joint, c.jointRate * scale, dt), false);
      break;
    case ControlCommand::Kind::MoveTo: {
      const MoveTarget& t = c.target;
      if (!(t.speed > 0.0 && t.speed <= 1.0)) {
        // The controller reads a zero profile speed as "its own maximum": a speed of 0 or NaN
        // must never get that far.
        r.outcome = ControlOutcome::Failed;
        r.reason = "the move's speed is outside (0, 1]";
        phi = controller_.state().phi;
        real = controller_.state().real;
        return r;
      }
      if (c.fresh || !controller_.hasTarget()) {
        // A profile at the waypoint's fraction of the controller's speeds; accelerations are
        // the controller's own (MoveProfile zero fields).
        const MotionLimits& lim = controller_.settings().motion;
        MoveProfile p;
        const double f = std::clamp(t.speed, 0.0, 1.0) * scale;
        p.linearSpeed = lim.linearSpeed * f;
        p.angularSpeed = lim.angularSpeed * f;
        bool ok = false;
        switch (t.kind) {
          case MoveTarget::Kind::Virtual:
            ok = controller_.setTarget(t.joints, p);
            break;
          case MoveTarget::Kind::Real:
            ok = m_.realToVirtual(t.joints, phiTarget_, &controller_.state().phi) ==
                     KinematicsStatus::Ok &&
                 controller_.setTarget(phiTarget_, p);
            break;
          case MoveTarget::Kind::Cartesian:
            ok = controller_.setTarget(t.pose, toControlFrame(t.frame), p);
            break;
        }
        if (!ok) {
          r.outcome = ControlOutcome::Failed;
          r.reason = "the target cannot be reached (no solution or wrong size)";
          phi = controller_.state().phi;
          real = controller_.state().real;
          return r;
        }
      }
      r = translate(controller_.stepToTarget(dt), true);
      break;
    }
  }
  const StepResult& s = controller_.state();
  phi = s.phi;
  real = s.real;
  return r;
}

}  // namespace vgt
