#include "vgt/runtime/resolved_rate_law.hpp"

#include <algorithm>
#include <cmath>

namespace vgt {

ResolvedRateLaw::ResolvedRateLaw(const Manipulator& manipulator, const ControllerSettings& settings)
    : manipulator_(manipulator), controller_(manipulator, settings) {}

void ResolvedRateLaw::reset(const JointVector& phi) {
  // Settings chosen while disabled apply from the first cycle after enable.
  applyRequestedSettings();
  // The runtime only resets to Phi computed by module FK from measured lengths, which the
  // controller accepts (being outside a real limit is allowed; it then only moves back in).
  controller_.reset(phi);
}

ControlResult ResolvedRateLaw::translate(const StepResult& s) const {
  ControlResult r;
  r.status = s.status;
  // sns names the most critical saturated joint while it carries on; only a stop is a limit
  // for the runtime.
  if (s.status.code != StepCode::JointLimit) r.status.joint = -1;
  r.damped = s.status.code == StepCode::Ok && s.damping > 0.0;
  r.sigmaMin = s.sigmaMin;
  r.conditionNumber = s.conditionNumber;
  r.unfollowable = s.unfollowable;
  return r;
}

ControlResult ResolvedRateLaw::held() const {
  // The controller evaluates the task at reset and after each step: its metrics are those of
  // the Phi it holds.
  const StepResult& s = controller_.state();
  ControlResult r;
  r.status.code = StepCode::Held;
  r.sigmaMin = s.sigmaMin;
  r.conditionNumber = s.conditionNumber;
  return r;
}

Result<> ResolvedRateLaw::requestSettings(const ControllerSettings& settings) {
  if (settings.obstacles.size() > kMaxObstacles)
    return fail(std::to_string(settings.obstacles.size()) + " obstacles refused: at most " +
                std::to_string(kMaxObstacles) + " fit the control period");
  std::lock_guard lock(requestMutex_);
  requested_ = settings;
  requestPending_.store(true, std::memory_order_release);
  return {};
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
  const double scale = c.scale;
  ControlResult r;
  switch (c.kind) {
    case ControlCommand::Kind::Hold: {
      controller_.cancelTarget();
      phi = controller_.state().phi;
      real = controller_.state().real;
      return held();
    }
    case ControlCommand::Kind::CartesianJog:
      r = translate(controller_.stepCartesian(c.twist * scale, c.frame, dt));
      break;
    case ControlCommand::Kind::VirtualJog:
      r = translate(controller_.stepVirtualJoint(c.joint, c.jointRate * scale, dt));
      break;
    case ControlCommand::Kind::RealJog:
      r = translate(controller_.stepRealJoint(c.joint, c.jointRate * scale, dt));
      break;
    case ControlCommand::Kind::MoveTo: {
      const MoveTarget& t = c.target;
      if (!(t.speed > 0.0 && t.speed <= 1.0)) {
        // The controller reads a zero profile speed as "its own maximum": a speed of 0 or NaN
        // must never get that far.
        r.status.code = StepCode::InvalidCommand;
        phi = controller_.state().phi;
        real = controller_.state().real;
        return r;
      }
      if (c.fresh || !controller_.hasTarget()) {
        // A profile at the waypoint's fraction of the controller's speeds; accelerations are
        // the controller's own (MoveProfile zero fields).
        const MotionLimits& lim = controller_.settings().motion;
        MoveProfile p;
        const double f = t.speed * scale;
        p.linearSpeed = lim.linearSpeed * f;
        p.angularSpeed = lim.angularSpeed * f;
        bool ok = false;
        switch (t.kind) {
          case MoveTarget::Kind::Virtual:
            ok = controller_.setTarget(t.joints, p);
            break;
          case MoveTarget::Kind::Real:
            ok = manipulator_.realToVirtual(t.joints, phiTarget_, &controller_.state().phi) ==
                     KinematicsStatus::Ok &&
                 controller_.setTarget(phiTarget_, p);
            break;
          case MoveTarget::Kind::Cartesian:
            ok = controller_.setTarget(t.pose, t.frame, p);
            break;
        }
        if (!ok) {
          r.status.code = StepCode::Unreachable;
          phi = controller_.state().phi;
          real = controller_.state().real;
          return r;
        }
      }
      r = translate(controller_.stepToTarget(dt));
      break;
    }
  }
  const StepResult& s = controller_.state();
  phi = s.phi;
  real = s.real;
  return r;
}

}  // namespace vgt
