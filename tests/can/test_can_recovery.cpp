// A drive measured outside its joint's limits: not enabled, with the reason; then, with the
// operator's recovery permission, enabled for motion back towards the range only.

#include "bus_tap.hpp"
#include "can_test_support.hpp"

#include <gtest/gtest.h>

#include <thread>

using namespace vgt;
using namespace vgt::can;
using namespace vgt::can::test;

namespace {
constexpr double kPeriod = 0.004;
}

TEST(CanRecovery, ADriveMeasuredOutsideItsLimitsIsNotEnabled) {
  Rig rig;
  const auto m = loadManipulator("sers-8dof");
  JointVector start = *m->startReal;
  const int l11 = m->realIndex("L11");
  start[l11] = 60.7;
  ASSERT_TRUE(makeRigOf(
      rig, "sers-8dof", [](CanConfig& c) { c.feedbackMissingCycles = 12; }, false, start));
  BusTap tap(rig.config.interface);
  std::string err;
  ASSERT_TRUE(tap.start(&err)) << err;
  const Result<> connected = rig.backend->connect();
  ASSERT_TRUE(connected) << connected.error();
  EXPECT_FALSE(becomesReady(*rig.backend, 3000, err));
  EXPECT_NE(err.find("L11 measured 60.7 in, outside [39, 55.5]"), std::string::npos) << err;
  JointVector measured;
  BackendStatus s;
  rig.backend->readMeasured(measured, s);
  EXPECT_EQ(s.faultJoint, l11);
  for (const auto& n : rig.drives->snapshot())
    EXPECT_EQ(n.enables, 0u) << "node " << n.nodeId << " was enabled";
  EXPECT_EQ(firstTargetOutsideLimits(tap.frames(), rig.config), "");
  // A reset alone does not change that.
  const Result<> reset = rig.backend->resetFault();
  ASSERT_TRUE(reset) << reset.error();
  EXPECT_FALSE(becomesReady(*rig.backend, 3000, err));
  EXPECT_NE(err.find("L11 measured 60.7 in"), std::string::npos) << err;
}

TEST(CanRecovery, WithThePermissionOnlyMotionBackTowardsTheRange) {
  Rig rig;
  const auto m = loadManipulator("sers-8dof");
  JointVector start = *m->startReal;
  const int l11 = m->realIndex("L11");
  start[l11] = 60.7;
  ASSERT_TRUE(makeRigOf(
      rig, "sers-8dof", [](CanConfig& c) { c.feedbackMissingCycles = 12; }, false, start));
  const AxisConfig& axis = rig.config.axes[static_cast<std::size_t>(l11)];
  BusTap tap(rig.config.interface);
  std::string err;
  ASSERT_TRUE(tap.start(&err)) << err;
  EXPECT_FALSE(rig.backend->permitRecovery(99));
  const Result<> permitted = rig.backend->permitRecovery(l11);
  ASSERT_TRUE(permitted) << permitted.error();
  const Result<> connected = rig.backend->connect();
  ASSERT_TRUE(connected) << connected.error();
  ASSERT_TRUE(becomesReady(*rig.backend, 3000, err)) << err;
  EXPECT_FALSE(rig.backend->permitRecovery(l11)) << "granted while Ready";
  // In at 2 in/s: accepted although the commands are outside the limits.
  JointVector m0;
  BackendStatus s;
  ASSERT_TRUE(rig.backend->readMeasured(m0, s));
  EXPECT_NEAR(m0[l11], 60.7, 1e-3);
  auto r = runLoop(*rig.backend, 1.0, kPeriod, [&](double t, const JointVector&) {
    JointVector c = m0;
    c[l11] = m0[l11] - 2.0 * t;
    return c;
  });
  ASSERT_FALSE(r.faulted) << r.status.message;
  EXPECT_LT(r.lastMeasured[l11], 59.5);
  // The targets of node 3 only ever went down.
  const auto targets = targetsOf(tap.frames(), rig.config, axis.nodeId);
  ASSERT_GT(targets.size(), 100u);
  for (std::size_t i = 1; i < targets.size(); ++i)
    ASSERT_LE(targets[i], targets[i - 1] + 1e-12) << "target " << i << " moved out";
  EXPECT_LE(targets.front(), 60.7 + 1e-3);
  // Back out, even a little: refused, and the drive holds.
  JointVector m1;
  ASSERT_TRUE(rig.backend->readMeasured(m1, s));
  r = runLoop(*rig.backend, 0.5, kPeriod, [&](double t, const JointVector&) {
    JointVector c = m1;
    c[l11] = m1[l11] + 0.5 + t;
    return c;
  });
  EXPECT_TRUE(r.faulted) << "moved away from the range";
  EXPECT_EQ(r.status.faultJoint, l11) << r.status.message;
  const auto after = targetsOf(tap.frames(), rig.config, axis.nodeId);
  for (std::size_t i = 1; i < after.size(); ++i)
    ASSERT_LE(after[i], after[i - 1] + 1e-12) << "target " << i << " moved out";
  for (std::size_t k = 0; k < rig.config.axes.size(); ++k) {
    if (static_cast<int>(k) == l11) continue;
    const auto& a = rig.config.axes[k];
    for (double t : targetsOf(tap.frames(), rig.config, a.nodeId)) {
      ASSERT_GE(t, a.minPosition - 1e-9);
      ASSERT_LE(t, a.maxPosition + 1e-9);
    }
  }
}
