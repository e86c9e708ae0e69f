#pragma once
// The simulated backend: every real joint is a position servo (vgt::ActuatorServo, the same
// model as the emulated CAN drives) with a rate limit, a first-order lag, encoder quantization
// and optional (seeded) measurement noise. Time comes from a Clock:
// with a VirtualClock the servo physics advances only when the test advances the clock, in
// fixed sub-steps, so a run is bit-for-bit repeatable.
//
// Faults can be injected for tests and demos: an actuator that sticks (it stops moving but
// still reports, so only the runtime's following-error check can find it), feedback that stops
// arriving, and a drive fault (reported in the status, like a CiA 402 drive in Fault).
//
// Like a real drive, the backend refuses a command outside the manipulator's real limits: it
// faults, holds, and counts the refusal so that tests can assert there were none.

#include "vgt/hardware/actuator_servo.hpp"
#include "vgt/hardware/backend.hpp"
#include "vgt/manipulator.hpp"
#include "vgt/runtime/clock.hpp"

#include <cstdint>
#include <mutex>
#include <optional>
#include <random>
#include <vector>

namespace vgt {

struct SimBackendOptions {
  double lengthRateLimit = kServoLengthRateLimit;  // in/s (above the controller's 6 in/s cap)
  double angleRateLimit = kServoAngleRateLimit;    // rad/s
  double timeConstant = kServoTimeConstant;  // s, first-order lag behind the rate-limited target
  double lengthQuantum = 0.0005;             // in per encoder count
  double angleQuantum = degToRad(0.001);     // rad per encoder count
  double lengthNoise = 0.0;                  // in, standard deviation
  double angleNoise = 0.0;                   // rad, standard deviation
  std::uint64_t seed = 1;
  double physicsStep = kServoStep;   // s, integration sub-step
  double connectDelay = 0.0;         // s before the first feedback (0: at once)
  std::optional<JointVector> start;  // real joints at power-on; default: the config's start
};

class SimBackend final : public Backend {
 public:
  SimBackend(const Manipulator& manipulator, const Clock& clock, SimBackendOptions options = {});

  std::string name() const override { return "sim"; }
  Result<> connect() override;
  void disconnect() override;
  bool readMeasured(JointVector& measured, BackendStatus& status) override;
  void writeCommand(const JointVector& commanded) override;
  void quickStop() override;
  Result<> resetFault() override;
  // Like a drive with a recovery permission: refused unless the joint stands outside its
  // limits. Until it is back inside, a command outside the limits for that joint is accepted
  // only if it lies between the last one accepted (at first: the position, one encoder count
  // outwards) and the range; anything else is refused as above.
  Result<> permitRecovery(int joint) override;

  // Fault injection; any thread. A stuck actuator and lost feedback last until cleared; a
  // drive fault latches until resetFault(), like a real drive's.
  void injectStuck(int realJoint);
  void injectFeedbackLoss(bool lost);
  void injectDriveFault(int realJoint);
  void clearInjections();

  // For tests; any thread.
  JointVector truePositions() const;
  JointVector lastCommand() const;
  int refusedCommands() const;
  std::uint64_t commandCount() const;
  bool quickStopped() const;

 private:
  void advanceLocked(std::int64_t nowNs);
  void holdAllLocked();
  bool recoveryAdmitsLocked(int joint, double v) const;

  const Manipulator& manipulator_;
  const Clock& clock_;
  SimBackendOptions o_;
  mutable std::mutex mutex_;  // the runtime's thread and the injecting thread
  bool connected_ = false;
  std::int64_t connectNs_ = 0, lastNs_ = 0;
  std::vector<ActuatorServo> servos_;  // one per real joint
  JointVector lastCommand_;
  std::mt19937_64 rng_;
  int stuck_ = -1;
  bool feedbackLost_ = false;
  int driveFault_ = -1;
  bool otherFault_ = false;
  bool quickStop_ = false;
  int refused_ = 0;
  int recovery_ = -1;           // the joint with the recovery permission, or -1
  double recoveryBound_ = 0.0;  // its command may lie between this and the range
  std::uint64_t sequence_ = 0, commands_ = 0;
  std::string faultMessage_;
};

}  // namespace vgt
