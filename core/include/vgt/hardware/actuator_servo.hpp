#pragma once
// One actuator as a position servo: the model behind both the simulated backend (SimBackend)
// and the emulated CiA 402 drives of vgt-drive-sim (vgt::can::DriveEmulator). One class, so
// that a run through the CAN path and a run through the sim backend differ only by what the
// bus adds (latency, jitter, the drives' encoder resolution), never by two servo models.
//
// The model, per sub-step h:
//   reference += clamp(target - reference, -rateLimit h, +rateLimit h)   (slew-rate limit)
//   position  += (reference - position) (1 - exp(-h / timeConstant))     (first-order lag)
// The lag is the exact discretization of dx/dt = (r - x) / tau for r held over the sub-step,
// so a step response matches the closed form x0 + (u - x0)(1 - exp(-t / tau)) at every whole
// sub-step. Time advances in whole sub-steps of a fixed length (the remainder is carried), so
// the result depends only on the total time given, not on how it was cut into calls.
//
// The measurement is quantized to encoder counts and may carry Gaussian noise. A stuck
// actuator (a jammed screw) does not move, whatever it is told; when it comes free its
// reference restarts from where it is, so it does not leap to a target it fell behind.
//
// Plain C++, no allocation, not thread-safe: the owner serializes access.

#include "vgt/types.hpp"

#include <cstdint>
#include <random>

namespace vgt {

// Default servo of an actuator (inches) and of a revolute joint (radians). The rate limits lie
// above the controller's default real-joint caps (6 in/s, 30 deg/s) so that a drive follows
// every command the controller gives it; the 20 ms lag is a typical position loop.
inline constexpr double kServoLengthRateLimit = 8.0;            // in/s
inline constexpr double kServoAngleRateLimit = degToRad(90.0);  // rad/s
inline constexpr double kServoTimeConstant = 0.02;              // s
inline constexpr double kServoStep = 0.0005;                    // s, integration sub-step

struct ServoParameters {
  double rateLimit = kServoLengthRateLimit;  // units/s, slew rate of the reference
  double timeConstant = kServoTimeConstant;  // s, > 0
  double quantum = 0.0;                      // units per encoder count; 0: not quantized
  double noise = 0.0;                        // units, standard deviation of the measurement
  double step = kServoStep;                  // s, integration sub-step, > 0
};

class ActuatorServo {
 public:
  ActuatorServo() : ActuatorServo(ServoParameters{}, 0.0) {}
  ActuatorServo(const ServoParameters& parameters, double position);

  // At rest at `position`: target, reference and position all there; no time carried.
  void reset(double position);
  void setTarget(double target) { target_ = target; }
  // Stop where it is, without the lag's overshoot (a quick stop, a disabled drive).
  void hold() { target_ = reference_ = position_; }
  void setStuck(bool stuck);

  // Integrate dtNs nanoseconds in whole sub-steps; what is left of a sub-step is carried to
  // the next call. A negative dt is ignored.
  void advanceNs(std::int64_t dtNs);

  double position() const { return position_; }
  double reference() const { return reference_; }
  double target() const { return target_; }
  bool stuck() const { return stuck_; }
  const ServoParameters& parameters() const { return p_; }

  // The encoder's reading of x: rounded to whole counts (when quantum > 0).
  double quantize(double x) const;
  // One measurement of the position: noise (when noise > 0, drawn from rng) then quantization.
  double measure(std::mt19937_64& rng);

 private:
  ServoParameters p_;
  std::int64_t stepNs_;
  double alpha_, maxStep_;  // lag factor and slew per sub-step
  double position_ = 0.0, reference_ = 0.0, target_ = 0.0;
  std::int64_t carryNs_ = 0;
  bool stuck_ = false;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace vgt
