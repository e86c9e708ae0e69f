#pragma once
// The "hardware": {"can": {...}} section of a manipulator description (docs/can-interface.md):
// the bus, the timing of the CANopen master and, per real joint, the drive that moves it. The
// core config loader accepts the "hardware" key and ignores its content; it is read here.

#include "vgt/hardware/actuator_servo.hpp"
#include "vgt/manipulator.hpp"

#include <string>
#include <vector>

namespace vgt::can {

// One drive: a CANopen node that moves one real joint.
struct AxisConfig {
  std::string joint;    // real joint name, e.g. "L12"
  int jointIndex = -1;  // index into the manipulator's real joints
  bool angle = false;   // a revolute joint: values shown to the operator in degrees
  int nodeId = 0;       // 1..127
  // Position in core units = offset + direction * counts / countsPerUnit. The description
  // gives counts per inch or per degree; countsPerUnit here is per core unit (inch, radian).
  double countsPerUnit = 10000.0;
  int direction = 1;             // +1 or -1: the encoder counts against the joint
  double offset = 0.0;           // core units at zero counts
  double followingError = 0.25;  // core units: |command - actual| that is a following error
  double minPosition = 0.0, maxPosition = 0.0;  // the joint's limits, core units (copied)
  // Drive emulator only (vgt-drive-sim): its servo, vgt::ActuatorServo, the sim backend's
  // model; the defaults are the sim backend's, so that both paths move alike.
  double maxVelocity = kServoLengthRateLimit;  // core units per second
  double timeConstant = kServoTimeConstant;    // s, first-order lag

  // A target for the drive: to nearest, but never outside [minPosition, maxPosition]: a value
  // near a limit rounds inward (a whole count inside), and anything beyond is clamped to the
  // innermost count at that limit. Callers still check limits first; this only guarantees that
  // the conversion itself cannot carry a target past a limit.
  std::int32_t toCounts(double position) const;
  // A position as an encoder reports it: to nearest, no limits (the drive emulator's encoder).
  std::int32_t measuredCounts(double position) const;
  double fromCounts(std::int32_t counts) const;
  // The counts whose positions lie inside [minPosition, maxPosition]: lo <= hi when the range
  // holds at least one count.
  struct CountRange {
    std::int32_t lo = 0, hi = 0;
  };
  CountRange countLimits() const;
  // One count in core units.
  double countSize() const { return 1.0 / countsPerUnit; }
};

// The coarsest count accepted: a count must resolve the limits at least this finely (core
// units: inches, radians). Coarser encoders are refused at load.
inline constexpr double kMaxCountLength = 0.001;                                 // in
inline constexpr double kMaxCountAngle = 0.01 * 3.14159265358979323846 / 180.0;  // 0.01 deg in rad

struct CanConfig {
  std::string plugin = "socketcan";  // QCanBus plugin
  std::string interface = "can0";
  int bitrate = 500000;          // bit/s; the bus-load check uses it
  bool setBitrate = false;       // write it to the device (socketcan needs privileges)
  double controlRateHz = 250.0;  // SYNC rate
  int heartbeatProducerMs = 20;  // written to each drive's 0x1017
  int heartbeatTimeoutMs = 100;  // consumer: a node silent this long is a fault
  int sdoTimeoutMs = 100;
  int feedbackMissingCycles = 3;  // cycles without a TPDO from a node: fault
  int followingErrorCycles = 3;   // consecutive cycles over the window: fault
  int enableTimeoutMs = 2000;     // CiA 402 state machine to Operation Enabled
  int realtimePriority = 0;       // SCHED_FIFO priority of the bus thread; 0: normal scheduling
  std::vector<AxisConfig> axes;   // one per real joint, in real-joint order

  double periodSeconds() const { return 1.0 / controlRateHz; }
  // The axis of a node id, or null.
  const AxisConfig* axisOfNode(int nodeId) const;
};

// Reads /hardware/can of a manipulator description. Errors are vgt::ConfigError naming the
// source, the JSON path and the reason. Throws if the section is missing.
CanConfig parseCanConfig(const std::string& text, const std::string& source, const Manipulator& m);
// A built-in description name or a file path, as vgt::loadManipulator takes. If the
// description has no hardware.can section, returns defaultCanConfig(m).
CanConfig loadCanConfig(const std::string& nameOrPath, const Manipulator& m);
// Node ids 1..n in real-joint order, 10000 counts per inch (or per degree), direction +1,
// offset 0: what vgt-drive-sim and the backend agree on when a description has no section.
CanConfig defaultCanConfig(const Manipulator& m);

}  // namespace vgt::can
