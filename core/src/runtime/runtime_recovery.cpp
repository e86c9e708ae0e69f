// The runtime's side of a recovery permission (docs/safety.md, "Recovery"): granting it,
// gating motion while it holds, moving the one joint back toward its range, and ending it.
// The checks themselves (what may be measured and commanded) are the SafetySupervisor's.
#include "vgt/runtime/runtime.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

namespace vgt {

namespace {

struct Shown {
  double lo, hi;
  const char* unit;
};

Shown limitsOf(const Manipulator& m, int j) {
  const bool a = m.realIsAngle(j);
  return {a ? radToDeg(m.realMin()[j]) : m.realMin()[j],
          a ? radToDeg(m.realMax()[j]) : m.realMax()[j], a ? "deg" : "in"};
}

}  // namespace

void Runtime::handleRecover(int joint) {
  if (check(ModeEvent::Recover).kind == Transition::Kind::Refuse) return;
  if (joint < 0 || joint >= manipulator_.realDof()) {
    event(Severity::Warning, EventKind::Refused,
          "recovery refused: there is no real joint %d (0 to %d)", joint,
          manipulator_.realDof() - 1);
    return;
  }
  // The latest reading, refused or not: a joint outside its limits faults the measurement
  // check, so measured_ never holds it. A bus backend that failed on that drive before it
  // delivered a full sample gives the position with its fault instead.
  const double reading = latestReading(joint);
  if (!std::isfinite(reading) && !haveReading_) {
    event(Severity::Warning, EventKind::Refused,
          "recovery refused: no measurement of %s from the backend yet", supervisor_.name(joint));
    return;
  }
  const int current = supervisor_.recoveryJoint();
  if (current >= 0 && current != joint) {
    event(Severity::Warning, EventKind::Refused,
          "recovery refused: %s is recovering; one joint at a time", supervisor_.name(current));
    return;
  }
  char why[160];
  if (!supervisor_.recoverable(joint, reading, why, sizeof why)) {
    event(Severity::Warning, EventKind::Refused, "%s", why);
    return;
  }
  // The backend enforces the same on its side. Its error text is the only allocation on this
  // path, which is an operator's request, not a normal cycle.
  if (const Result<> granted = backend_.permitRecovery(joint); !granted) {
    event(Severity::Warning, EventKind::Refused, "recovery refused by the %s backend: %s",
          backend_.name().c_str(), granted.error().c_str());
    return;
  }
  supervisor_.beginRecovery(joint);
  recoveryRefusedReported_ = false;
  // A connect that timed out on the refused readings waits again: they are accepted now.
  if (!connected_) {
    connecting_ = true;
    connectNs_ = clock_.nowNs();
  }
  const Shown l = limitsOf(manipulator_, joint);
  event(Severity::Warning, EventKind::Fault,
        "recovery permitted: %s may move only toward its limits [%.3f, %.3f] %s; reset the fault, "
        "enable and jog %s",
        supervisor_.name(joint), l.lo, l.hi, l.unit, supervisor_.name(joint));
}

double Runtime::latestReading(int joint) const {
  if (haveReading_) return reading_[joint];
  if (status_.state == BackendState::Fault && status_.faultJoint == joint)
    return status_.faultPosition;
  return std::numeric_limits<double>::quiet_NaN();
}

int Runtime::recoverableJoint() const {
  if (transition(mode_, ModeEvent::Recover).kind == Transition::Kind::Refuse ||
      supervisor_.recoveryJoint() >= 0)
    return -1;
  if (haveReading_) return supervisor_.recoverableJoint(reading_);
  const int j = status_.state == BackendState::Fault ? status_.faultJoint : -1;
  return j >= 0 && j < manipulator_.realDof() &&
                 supervisor_.outsideWithinMargin(j, status_.faultPosition)
             ? j
             : -1;
}

bool Runtime::recoveryRefuses(const ControlCommand* jog) {
  const int j = supervisor_.recoveryJoint();
  if (j < 0) return false;
  if (jog && supervisor_.recoveryAdmits(*jog, measured_[j])) return false;
  // A held jog is told once per press; a move or program each time it is asked for.
  if (!jog || !recoveryRefusedReported_)
    event(Severity::Warning, EventKind::Refused, "recovery: only %s toward its range",
          supervisor_.name(j));
  if (jog) recoveryRefusedReported_ = true;
  return true;
}

bool Runtime::stepRecoveryJog() {
  const int j = supervisor_.recoveryJoint();
  realCmd_ = supervisor_.lastSent();
  result_ = ControlResult{};
  result_.status = StepStatus{};
  // The law does not step a recovery, so there are no singularity metrics: unknown, not 0.
  result_.sigmaMin = result_.conditionNumber = std::numeric_limits<double>::quiet_NaN();
  limitJoint_ = -1;
  if (mode_ != Mode::Jogging || command_.kind != ControlCommand::Kind::RealJog ||
      command_.joint != j)
    return true;
  const double cap =
      manipulator_.realIsAngle(j) ? config_.recoveryAngleRate : config_.recoveryLengthRate;
  const double rate = std::clamp(command_.jointRate * command_.scale, -cap, cap);
  double x = realCmd_[j] + rate * config_.period;
  // Inward only (recoveryAdmits checked the sign); never on through the far limit.
  x = rate < 0.0 ? std::max(x, manipulator_.realMin()[j]) : std::min(x, manipulator_.realMax()[j]);
  realCmd_[j] = x;
  result_.status = StepStatus{StepCode::Ok};
  const int failed = manipulator_.realToVirtual(realCmd_, phi_, &phi_).element;
  if (failed != -1) {
    char text[160];
    std::snprintf(text, sizeof text, "recovery: module FK failed for %s at %s = %.3f",
                  failed >= 0
                      ? manipulator_.elements()[static_cast<std::size_t>(failed)]->name().c_str()
                      : "?",
                  supervisor_.name(j), x);
    enterFault(FaultKind::Kinematics, text);
    return false;
  }
  return true;
}

void Runtime::checkRecoveryDone(bool fresh) {
  const int j = supervisor_.recoveryJoint();
  if (j < 0 || !fresh || !supervisor_.recoveryDone(measured_[j], commandsActive_)) return;
  supervisor_.endRecovery();
  recoveryRefusedReported_ = false;
  event(Severity::Info, EventKind::Fault, "%s back inside its limits: recovery ended",
        supervisor_.name(j));
  if (!commandsActive_) return;  // enable re-syncs to the measurement
  // The law takes over from the last command, which is inside the limits; the next cycle
  // sends that command itself, so nothing jumps.
  realCmd_ = supervisor_.lastSent();
  const int failed = manipulator_.realToVirtual(realCmd_, phi_, &phi_).element;
  if (failed != -1) {
    char text[160];
    std::snprintf(text, sizeof text, "recovery ended: module FK failed for %s",
                  failed >= 0
                      ? manipulator_.elements()[static_cast<std::size_t>(failed)]->name().c_str()
                      : "?");
    enterFault(FaultKind::Kinematics, text);
    return;
  }
  law_.reset(phi_);
  synced_ = true;
  jogFresh_ = true;
}

}  // namespace vgt
