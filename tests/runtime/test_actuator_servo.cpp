// vgt::ActuatorServo, the servo model shared by the sim backend and the emulated CAN drives,
// against the closed-form responses of a first-order lag (x' = (r - x) / tau): to a step,
// x(t) = x0 + (u - x0)(1 - exp(-t / tau)); to a ramp r = v t from rest at 0,
// x(t) = v (t - tau (1 - exp(-t / tau))).
#include "vgt/hardware/actuator_servo.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

using namespace vgt;

namespace {

constexpr std::int64_t kMs = 1000000;  // ns

ServoParameters lagOnly(double tau) {
  ServoParameters p;
  p.rateLimit = 1e9;  // no slew limit: the pure lag
  p.timeConstant = tau;
  return p;
}

TEST(ActuatorServo, StepResponseIsTheClosedFormAtEverySubStep) {
  const double tau = 0.02, x0 = 34.62, u = 37.0;
  ActuatorServo s(lagOnly(tau), x0);
  s.setTarget(u);
  for (int ms = 1; ms <= 150; ++ms) {
    s.advanceNs(kMs);
    const double t = ms * 1e-3;
    EXPECT_NEAR(s.position(), x0 + (u - x0) * (1.0 - std::exp(-t / tau)), 1e-12) << "t = " << t;
  }
}

TEST(ActuatorServo, TimeIsSpentInWholeSubStepsAndTheRestCarried) {
  const double tau = 0.02, h = kServoStep;
  ActuatorServo s(lagOnly(tau), 0.0);
  s.setTarget(1.0);
  // 1.25 ms is two whole 0.5 ms sub-steps and a quarter of one left over.
  s.advanceNs(1250000);
  EXPECT_NEAR(s.position(), 1.0 - std::exp(-2 * h / tau), 1e-14);
  // The quarter left and another quarter make the third sub-step.
  s.advanceNs(250000);
  EXPECT_NEAR(s.position(), 1.0 - std::exp(-3 * h / tau), 1e-14);
}

TEST(ActuatorServo, HowTimeIsCutIntoCallsDoesNotMatter) {
  ServoParameters p;
  p.rateLimit = 8.0;
  ActuatorServo whole(p, 40.0), fine(p, 40.0), ragged(p, 40.0);
  for (auto* s : {&whole, &fine, &ragged}) s->setTarget(43.0);
  whole.advanceNs(300 * kMs);
  for (int i = 0; i < 3000; ++i) fine.advanceNs(100000);
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<std::int64_t> chunk(1, 3 * kMs);
  std::int64_t left = 300 * kMs;
  while (left > 0) {
    const std::int64_t d = std::min(left, chunk(rng));
    ragged.advanceNs(d);
    left -= d;
  }
  EXPECT_EQ(whole.position(), fine.position());
  EXPECT_EQ(whole.position(), ragged.position());
}

TEST(ActuatorServo, RateLimitedRampLiesWithinOneSlewStepOfTheClosedForm) {
  const double tau = 0.02, v = 8.0, h = kServoStep, u = 3.0;
  ServoParameters p;
  p.rateLimit = v;
  p.timeConstant = tau;
  ActuatorServo s(p, 0.0);
  s.setTarget(u);
  // The reference is a staircase that leads the ramp v t by at most one slew step v h; the lag
  // is a positive filter of unit gain, so the position leads the ramp's response by as much.
  double previous = 0.0;
  for (int ms = 1; ms <= 350; ++ms) {  // the ramp reaches u at u / v = 375 ms
    s.advanceNs(kMs);
    const double t = ms * 1e-3;
    const double ramp = v * (t - tau * (1.0 - std::exp(-t / tau)));
    EXPECT_GE(s.position(), ramp - 1e-12) << "t = " << t;
    EXPECT_LE(s.position(), ramp + v * h + 1e-12) << "t = " << t;
    EXPECT_LE(s.position() - previous, v * 1e-3 + 1e-12)
        << "faster than the rate limit at t = " << t;
    previous = s.position();
  }
  s.advanceNs(1000 * kMs);
  EXPECT_NEAR(s.position(), u, 1e-12);
}

TEST(ActuatorServo, MeasurementIsQuantizedToWholeCounts) {
  ServoParameters p = lagOnly(0.02);
  p.quantum = 0.0005;
  ActuatorServo s(p, 45.0);
  s.setTarget(45.123456);
  std::mt19937_64 rng(1);
  for (int i = 0; i < 40; ++i) {
    s.advanceNs(kMs);
    const double m = s.measure(rng);
    EXPECT_NEAR(m / p.quantum, std::round(m / p.quantum), 1e-6);
    EXPECT_LE(std::abs(m - s.position()), p.quantum / 2 + 1e-12);
  }
}

TEST(ActuatorServo, NoiseHasTheGivenStandardDeviation) {
  ServoParameters p;
  p.noise = 0.01;
  ActuatorServo s(p, 10.0);
  std::mt19937_64 rng(42);
  const int n = 20000;
  double sum = 0.0, sum2 = 0.0;
  for (int i = 0; i < n; ++i) {
    const double e = s.measure(rng) - 10.0;
    sum += e;
    sum2 += e * e;
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 4 * p.noise / std::sqrt(n));
  EXPECT_NEAR(sd, p.noise, 0.03 * p.noise);  // the sample sd's own spread is about 0.5 %
}

TEST(ActuatorServo, AStuckActuatorDoesNotMoveAndComesFreeWithoutALeap) {
  ServoParameters p;
  p.rateLimit = 8.0;
  ActuatorServo s(p, 40.0);
  s.setTarget(42.0);
  s.advanceNs(50 * kMs);
  const double at = s.position();
  s.setStuck(true);
  s.advanceNs(500 * kMs);
  EXPECT_EQ(s.position(), at);
  s.setStuck(false);
  EXPECT_EQ(s.reference(), s.position());  // not where the reference had run ahead to
  s.advanceNs(static_cast<std::int64_t>(kServoStep * 1e9));
  EXPECT_LE(s.reference() - at, p.rateLimit * kServoStep + 1e-12);
}

TEST(ActuatorServo, HoldStopsWhereItIs) {
  ActuatorServo s(ServoParameters{}, 40.0);
  s.setTarget(42.0);
  s.advanceNs(100 * kMs);
  s.hold();
  const double at = s.position();
  s.advanceNs(500 * kMs);
  EXPECT_EQ(s.position(), at);
  EXPECT_EQ(s.target(), at);
}

}  // namespace
