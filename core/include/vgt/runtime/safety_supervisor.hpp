#pragma once
// The runtime's safety checks, gathered in one place (docs/safety.md, "Runtime"):
// - what comes in from the operator: jog rates, move targets and speeds, the speed override;
// - what comes in from the backend: every measurement, its freshness, the backend's state,
//   the following error; and the loop's own timing (sustained overruns);
// - what goes out: send() is the only path from the runtime to Backend::writeCommand, and it
//   sends a command only if every joint is finite, inside its [min, max], and no further
//   from the previous command than its speed limit times the period (plus a rounding
//   allowance, kCommandRounding). Anything else is a finding: the runtime faults and the
//   finding's text names the joint and the reason.
//
// The input checks are const and read only the manipulator and the configuration, so any
// thread may call them. Everything else belongs to the loop's thread. Nothing allocates.

#include "vgt/hardware/backend.hpp"
#include "vgt/manipulator.hpp"
#include "vgt/runtime/clearance_guard.hpp"
#include "vgt/runtime/control_law.hpp"
#include "vgt/runtime/runtime_config.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string_view>

namespace vgt {

enum class FaultKind : std::uint8_t {
  None,
  EStop,            // the operator pressed E-stop
  Backend,          // the backend reported a fault (heartbeat, EMCY, drive fault, bus error...)
  FeedbackMissing,  // no new feedback for N cycles
  FollowingError,   // an actuator does not follow its command
  ConnectTimeout,   // no feedback after connect
  Kinematics,       // the measured lengths cannot be assembled (module FK failed)
  CommandRefused,   // the runtime's own last check refused a command (a bug upstream)
  Measurement,      // a measurement is not finite, of the wrong size, or outside the limits
  Overrun,          // the loop did not keep its period for overrunFaultCycles cycles
};
std::string_view toString(FaultKind f);

// Why a check said no.
struct SafetyFinding {
  FaultKind kind = FaultKind::None;
  int joint = -1;  // real joint index, or -1
  char text[160] = {};
};

class SafetySupervisor {
 public:
  // The runtime has no encoder counts: a command is compared with the previous one in the
  // core's continuous units. Its "one count" of the invariant is this floating-point rounding
  // allowance (in or rad), far finer than any count; the CAN master rounds its counts inward
  // at the limits on its side.
  static constexpr double kCommandRounding = 1e-9;

  SafetySupervisor(const Manipulator& manipulator, Backend& backend, const RuntimeConfig& config);

  // ---- operator input, any thread -----------------------------------------------------------
  // False, with the reason in `why` (e.g. "jog refused: rate of L11 = nan is not finite").
  bool checkJog(const ControlCommand& jog, char* why, std::size_t n) const;
  bool checkMoveTarget(const MoveTarget& target, char* why, std::size_t n) const;
  bool checkSpeedOverride(double fraction, char* why, std::size_t n) const;

  // ---- measurements, the loop ---------------------------------------------------------------
  // A sample as read from the backend: one finite value per real joint, each inside
  // [min - tolerance, max + tolerance].
  bool checkMeasurement(const JointVector& measured, SafetyFinding& f) const;
  // Once per cycle while connected: whether this cycle brought a new sample.
  void noteFeedback(bool fresh);
  // Once per cycle, at its end: whether its work took longer than the period.
  void noteCycleEnd(bool overran);
  // Once per cycle while connected and not faulted: the backend's state, feedback missing,
  // the following error (only while commands are active) and sustained overruns.
  bool supervise(const BackendStatus& status, bool commandsActive, const JointVector& measured,
                 SafetyFinding& f);
  // After a fault reset: counters cleared, and the backend's own state ignored for
  // feedbackMissingCycles cycles (a bus backend may take a cycle or two to report its reset).
  void afterReset();

  // ---- recovery, the loop -------------------------------------------------------------------
  // A recovery permission for one real joint that stands outside its limits. While it holds,
  // checkMeasurement() accepts that joint within [min - margin, max + margin]
  // (RuntimeConfig::recoveryMargin*), and send() accepts a command for it outside [min, max]
  // only on the same side as the previous command and no further out than it. Every other
  // joint keeps its limits.
  // Whether `measured` (joint j's latest reading) allows a recovery: a real joint, finite,
  // outside [min, max] and within the margin. False with the reason.
  bool recoverable(int joint, double measured, char* why, std::size_t n) const;
  // The first joint of `reading` for which recoverable() would hold, or -1 (no text: cheap
  // enough for every cycle).
  int recoverableJoint(const JointVector& reading) const;
  // Joint j's value v is finite, outside [min, max] and within the recovery margin.
  bool outsideWithinMargin(int j, double v) const;
  void beginRecovery(int joint) { recovery_ = joint; }
  void endRecovery() { recovery_ = -1; }
  int recoveryJoint() const { return recovery_; }
  // A motion command a recovery admits: a real-joint jog of that joint, toward its range from
  // where it is measured.
  bool recoveryAdmits(const ControlCommand& c, double measured) const;
  // Whether the recovery is over: the joint is measured inside its limits and, if commands
  // are being sent, the last one is inside too.
  bool recoveryDone(double measured, bool commandsActive) const;
  // "L11 (outside [39.000, 55.500] in)" style: the joint's name.
  const char* name(int joint) const;

  // ---- commands, the loop -------------------------------------------------------------------
  // `hold` (the measured position, clamped into the limits) becomes the previous command: the
  // first command after this must be within one step of it.
  void arm(const JointVector& hold);
  // The one path to Backend::writeCommand: checks `command` and sends it, or sends nothing
  // and returns false with the finding.
  bool send(const JointVector& command, SafetyFinding& f);
  const JointVector& lastSent() const { return lastSent_; }
  // The work cell's minimum clearance in send() (clearance_guard.hpp): `guard` (null: none)
  // takes the place of the present one, which is handed back in `guard` to be freed outside
  // the loop; the new one's reference is the last command sent.
  void swapClearanceGuard(std::unique_ptr<ClearanceGuard>& guard);
  const ClearanceGuard* clearanceGuard() const { return clearance_.get(); }
  // The largest step joint j may take in one period.
  double maxStep(int j) const;

  int consecutiveOverruns() const { return overrunStreak_; }
  int missedFeedback() const { return missedFeedback_; }

 private:
  // "L11 = 60.000 in" / "theta2 = 95.000 deg" into buf.
  void describe(char* buf, std::size_t n, int joint, double value) const;
  double show(int joint, double v) const;
  const char* unit(int joint) const;

  const Manipulator& manipulator_;
  Backend& backend_;
  const RuntimeConfig config_;
  JointVector lastSent_;
  std::array<int, kMaxJoints> followCount_{};
  int missedFeedback_ = 0, resetGrace_ = 0, overrunStreak_ = 0;
  int recovery_ = -1;  // the real joint with the recovery permission, or -1
  std::unique_ptr<ClearanceGuard> clearance_;
};

}  // namespace vgt
