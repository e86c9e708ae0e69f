// The enabling rule of a 6-axis device: motion only with the enabling control held, the
// window focused and the device reporting; a release stops, a loss ends the hold; a device
// deflected at a press or at requireNeutral() commands nothing until back at neutral.
#include "vgt/teleop/enabling_gate.hpp"

#include <gtest/gtest.h>

namespace vgt::teleop {
namespace {

using K = GateAction::Kind;

struct Gate {
  EnablingGate gate;
  ShapingSettings s;
  GateInput in;
  Gate() {
    s.deadband = 0.1;
    in.focused = true;
    in.deviceLive = true;
  }
  GateAction step() { return gate.step(in, s); }
  void deflect(int c, double v) {
    in.deflection.setZero();
    in.deflection[c] = v;
  }
};

TEST(EnablingGate, NoMotionWithoutTheEnablingControl) {
  Gate g;
  g.deflect(0, 0.8);
  for (int k = 0; k < 5; ++k) EXPECT_EQ(g.step().kind, K::None);
  EXPECT_EQ(g.gate.state(), GateState::Idle);
}

TEST(EnablingGate, HeldControlJogsAtTheShapedRateAndReleaseStops) {
  Gate g;
  g.in.enabling = true;
  EXPECT_EQ(g.step().kind, K::None);  // at neutral: ready, nothing to send
  EXPECT_EQ(g.gate.state(), GateState::Ready);
  g.deflect(2, 0.55);            // half-way through a band 0.9 wide
  for (int k = 0; k < 3; ++k) {  // every step re-sends, which refreshes the deadman
    const GateAction a = g.step();
    ASSERT_EQ(a.kind, K::Jog);
    EXPECT_NEAR(a.rate[2], 0.5, 1e-12);
    EXPECT_NEAR(a.rate.norm(), 0.5, 1e-12);
  }
  g.in.enabling = false;
  const GateAction a = g.step();
  EXPECT_EQ(a.kind, K::Stop);
  EXPECT_STREQ(a.why, "enabling control released");
  EXPECT_EQ(g.step().kind, K::None);  // once
}

TEST(EnablingGate, BackAtNeutralStopsAndDeflectingAgainJogs) {
  Gate g;
  g.in.enabling = true;
  g.deflect(4, -0.9);
  EXPECT_EQ(g.step().kind, K::None);  // deflected at the press
  g.deflect(4, 0.0);
  EXPECT_EQ(g.step().kind, K::None);
  g.deflect(4, -0.9);
  EXPECT_EQ(g.step().kind, K::Jog);
  g.deflect(4, 0.05);
  EXPECT_EQ(g.step().kind, K::Stop);
  g.deflect(4, 0.9);
  EXPECT_EQ(g.step().kind, K::Jog);
}

TEST(EnablingGate, DeflectedAtThePressWaitsForNeutral) {
  Gate g;
  g.deflect(0, 0.7);
  g.in.enabling = true;
  for (int k = 0; k < 5; ++k) EXPECT_EQ(g.step().kind, K::None);
  EXPECT_EQ(g.gate.state(), GateState::AwaitNeutral);
  g.deflect(0, 0.3);  // less, but still outside the deadband: still waits
  EXPECT_EQ(g.step().kind, K::None);
  g.deflect(0, 0.02);
  EXPECT_EQ(g.step().kind, K::None);
  EXPECT_EQ(g.gate.state(), GateState::Ready);
  g.deflect(0, 0.7);
  EXPECT_EQ(g.step().kind, K::Jog);
}

TEST(EnablingGate, LockedOutComponentStillCountsAsDeflected) {
  // Rotation only, hand pushing x: nothing commanded, but the device is not at rest, so it
  // must not start the moment the lock is lifted.
  Gate g;
  g.s.lock = Lock::RotationOnly;
  g.deflect(0, 0.8);
  g.in.enabling = true;
  EXPECT_EQ(g.step().kind, K::None);
  g.s.lock = Lock::None;
  EXPECT_EQ(g.step().kind, K::None);
  EXPECT_EQ(g.gate.state(), GateState::AwaitNeutral);
}

TEST(EnablingGate, RequireNeutralStopsARunningJogAndWaits) {
  Gate g;
  g.in.enabling = true;
  g.step();
  g.deflect(1, 0.6);
  ASSERT_EQ(g.step().kind, K::Jog);
  EXPECT_EQ(g.gate.requireNeutral().kind, K::Stop);  // the console was reset
  for (int k = 0; k < 3; ++k) EXPECT_EQ(g.step().kind, K::None);
  g.deflect(1, 0.0);
  g.step();
  g.deflect(1, 0.6);
  EXPECT_EQ(g.step().kind, K::Jog);
}

TEST(EnablingGate, FocusLossEndsTheHoldUntilPressedAgain) {
  Gate g;
  g.in.enabling = true;
  g.step();
  g.deflect(5, 1.0);
  ASSERT_EQ(g.step().kind, K::Jog);
  g.in.focused = false;
  const GateAction a = g.step();
  EXPECT_EQ(a.kind, K::Lost);
  EXPECT_STREQ(a.why, "window lost focus");
  g.in.focused = true;  // back, control still held, device at rest: still nothing
  g.deflect(5, 0.0);
  EXPECT_EQ(g.step().kind, K::None);
  g.deflect(5, 1.0);
  EXPECT_EQ(g.step().kind, K::None);
  EXPECT_EQ(g.gate.state(), GateState::MustRelease);
  g.in.enabling = false;
  g.deflect(5, 0.0);
  EXPECT_EQ(g.step().kind, K::None);
  g.in.enabling = true;
  g.step();
  g.deflect(5, 1.0);
  EXPECT_EQ(g.step().kind, K::Jog);
}

TEST(EnablingGate, DeviceThatStopsReportingEndsTheJog) {
  Gate g;
  g.in.enabling = true;
  g.step();
  g.deflect(3, -0.5);
  ASSERT_EQ(g.step().kind, K::Jog);
  g.in.deviceLive = false;
  const GateAction a = g.step();
  EXPECT_EQ(a.kind, K::Lost);
  EXPECT_STREQ(a.why, "input device stopped reporting");
  EXPECT_EQ(g.step().kind, K::None);  // once
  g.in.deviceLive = true;             // reconnects with the stick still deflected
  EXPECT_EQ(g.step().kind, K::None);
}

}  // namespace
}  // namespace vgt::teleop
