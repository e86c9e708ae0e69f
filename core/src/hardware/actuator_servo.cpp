#include "vgt/hardware/actuator_servo.hpp"

#include <algorithm>
#include <cmath>

namespace vgt {

ActuatorServo::ActuatorServo(const ServoParameters& parameters, double position)
    : p_(parameters),
      // At least 1 ns, so that a sub-step of (nearly) zero cannot stall advanceNs().
      stepNs_(std::max<std::int64_t>(1, static_cast<std::int64_t>(p_.step * 1e9))),
      alpha_(1.0 - std::exp(-p_.step / p_.timeConstant)),
      maxStep_(p_.rateLimit * p_.step) {
  reset(position);
}

void ActuatorServo::reset(double position) {
  position_ = reference_ = target_ = position;
  carryNs_ = 0;
}

void ActuatorServo::setStuck(bool stuck) {
  // Freed, the reference restarts from the position: no leap towards a target left behind.
  if (stuck_ && !stuck) reference_ = position_;
  stuck_ = stuck;
}

void ActuatorServo::advanceNs(std::int64_t dtNs) {
  if (dtNs <= 0) return;
  carryNs_ += dtNs;
  while (carryNs_ >= stepNs_) {
    carryNs_ -= stepNs_;
    if (stuck_) continue;  // time passes, the actuator does not move
    reference_ += std::clamp(target_ - reference_, -maxStep_, maxStep_);
    position_ += (reference_ - position_) * alpha_;
  }
}

double ActuatorServo::quantize(double x) const {
  return p_.quantum > 0.0 ? std::round(x / p_.quantum) * p_.quantum : x;
}

double ActuatorServo::measure(std::mt19937_64& rng) {
  const double noise = p_.noise > 0.0 ? p_.noise * normal_(rng) : 0.0;
  return quantize(position_ + noise);
}

}  // namespace vgt
