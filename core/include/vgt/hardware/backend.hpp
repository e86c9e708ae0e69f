#pragma once
// The boundary between the controller runtime and the hardware. Measured real joints L and
// status come in; commanded real joints go out. The runtime calls these from its control
// thread only, once per cycle, and never blocks on them: a backend that talks to a bus does
// its I/O elsewhere and exchanges data through lock-free or briefly-locked buffers.
//
// Units are the core's: radians for revolute joints, inches for actuators.

#include "vgt/result.hpp"
#include "vgt/types.hpp"

#include <cstdint>
#include <limits>
#include <string>

namespace vgt {

enum class BackendState {
  Disconnected,
  Connecting,
  Ready,  // feedback arrives; commands are accepted
  Fault,  // see BackendStatus::fault
};

enum class BackendFault : std::uint8_t {
  None,
  HeartbeatTimeout,
  Emergency,        // an EMCY message
  DriveFault,       // a drive reports its fault state
  FeedbackMissing,  // no new feedback for too many cycles
  BusError,         // bus error or bus-off
  FollowingError,   // an actuator does not follow its command
  Other,
};

struct BackendStatus {
  BackendState state = BackendState::Disconnected;
  BackendFault fault = BackendFault::None;
  int faultJoint = -1;                 // real joint index, or -1
  std::uint64_t feedbackSequence = 0;  // increases with every new feedback sample
  // A short, operator-readable reason, e.g. "node 5 (L31): heartbeat lost for 120 ms".
  std::string message;
  // For a fault about faultJoint's position (measured outside its limits), that position in
  // core units; NaN otherwise. A bus backend may fail before it delivers a full sample (a
  // drive found outside its limits while it is configured): this is then the only reading.
  double faultPosition = std::numeric_limits<double>::quiet_NaN();
};

class Backend {
 public:
  virtual ~Backend() = default;

  virtual std::string name() const = 0;
  // Starts connecting; may return before the backend is Ready.
  virtual Result<> connect() = 0;
  virtual void disconnect() = 0;

  // Latest measured real joints; returns false if there is no feedback yet.
  virtual bool readMeasured(JointVector& measured, BackendStatus& status) = 0;
  // The commanded real joints for this cycle. The caller guarantees they lie within the
  // manipulator's limits; a backend still refuses (and faults) on values outside them.
  virtual void writeCommand(const JointVector& commanded) = 0;
  // Stop every axis where it is (quick stop) and hold.
  virtual void quickStop() = 0;
  // Clear a latched fault; the runtime re-syncs commands to the measured positions after.
  virtual Result<> resetFault() = 0;
  // The recovery permission for real joint `joint`, which stands outside its limits: the next
  // enable (connect or fault reset) enables that drive anyway, and its commands may then lie
  // outside the limits as long as each is no further out than the one before, until the joint
  // is back inside (docs/safety.md, "Recovery"). A backend that cannot enforce that on its
  // side refuses, which is this default.
  virtual Result<> permitRecovery(int joint) {
    (void)joint;
    return fail("this backend has no recovery permission");
  }
};

}  // namespace vgt
