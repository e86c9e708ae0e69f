#pragma once
// What a Runtime is built with: the period, the deadman and every safety threshold. The
// safety supervisor (runtime/safety_supervisor.hpp) reads the thresholds from here, so each
// has one source. docs/runtime.md and docs/safety.md give the reasons for the defaults.

#include "vgt/types.hpp"

namespace vgt {

// The default deadman: a motion command not refreshed within this stops. A console that
// repeats a held button's command refreshes well inside it.
inline constexpr double kDefaultDeadmanTimeout = 0.150;  // s
// The speed override's range: Runtime::setSpeedOverride() clamps into it, and a ControlLaw
// scales every rate and speed by the override it is handed (ControlCommand::scale).
inline constexpr double kMinSpeedOverride = 0.01;
inline constexpr double kMaxSpeedOverride = 1.0;
// What a session starts at, the console's or vgt-runtime's: reduced speed while teaching.
inline constexpr double kStartSpeedOverride = 0.25;

struct RuntimeConfig {
  double period = 1.0 / 250.0;                     // s
  double deadmanTimeout = kDefaultDeadmanTimeout;  // s
  double followingErrorLength = 0.25;              // in
  double followingErrorAngle = degToRad(2.0);      // rad
  int followingErrorCycles = 10;  // consecutive cycles beyond tolerance before a fault
  int feedbackMissingCycles = 5;  // consecutive cycles without new feedback before a fault
  double connectTimeout = 2.0;    // s from connect() to the first feedback; also how long
                                  // enable() waits for the backend to be Ready
  // Last line of defence against a jump: no real joint may be commanded to move faster.
  double maxRealLengthRate = 12.0;            // in/s
  double maxRealAngleRate = degToRad(180.0);  // rad/s
  // A measurement may lie this far outside a joint's [min, max] (an encoder on a joint that
  // sits on its limit, noise); beyond it the measurement is a fault. Well below the
  // following-error tolerances, well above an encoder count.
  double measurementToleranceLength = 0.05;          // in
  double measurementToleranceAngle = degToRad(0.5);  // rad
  // Recovery (docs/safety.md, "Recovery"): a joint with the recovery permission may be
  // measured outside its [min, max] by at most this much; beyond it the reading is taken for
  // a broken encoder, not a joint to drive back, and faults as usual. Its recovery jog runs
  // at most at these rates, well below the laws' own speed limits: the operator is
  // overriding a limit and should see every inch of it.
  double recoveryMarginLength = 12.0;           // in
  double recoveryMarginAngle = degToRad(30.0);  // rad
  double recoveryLengthRate = 0.5;              // in/s
  double recoveryAngleRate = degToRad(5.0);     // rad/s
  // Consecutive cycles whose own work takes longer than the period before the loop faults: a
  // loop that cannot keep its period hands the drives stale set-points. (A late wake-up by
  // the host's scheduler counts in the statistics only.) 0 switches it off.
  int overrunFaultCycles = 25;
  // Jog rates above these are refused as caller errors (a law clamps anything below to its
  // own speed limits): five times the fastest an actuator may be commanded.
  double maxJogLinearRate = 60.0;              // in/s (Cartesian v, length joints)
  double maxJogAngularRate = degToRad(900.0);  // rad/s (Cartesian w, angle joints)
  VirtualModel model = VirtualModel::Exact;    // for the pose in the snapshot
  // Threaded mode: SCHED_FIFO priority (1..99) of the loop thread, so that builds, renderers
  // and the UI cannot delay its ticks; 0 keeps ordinary scheduling. Best effort: without the
  // privilege (CAP_SYS_NICE or an rtprio limit) the loop runs on, with a warning event.
  int realtimePriority = 0;
};

}  // namespace vgt
