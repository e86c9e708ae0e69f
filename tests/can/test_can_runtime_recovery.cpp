// The recovery permission end to end through the runtime and the CAN master, on virtualcan:
// the emulated drive of L11 powers up outside its limits, the runtime faults naming it, the
// runtime's permission reaches the master, and after reset and enable only L11's jog back
// toward its range moves; every RPDO target on the bus obeys the recovery invariant.

#include "bus_tap.hpp"
#include "can_test_support.hpp"

#include "vgt/runtime/resolved_rate_law.hpp"
#include "vgt/runtime/runtime.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <functional>
#include <string>
#include <thread>
#include <vector>

using namespace vgt;
using namespace vgt::can;
using namespace vgt::can::test;

namespace {

bool waitFor(const std::function<bool()>& pred, double seconds) {
  const auto until =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds * kTimingSlack);
  while (std::chrono::steady_clock::now() < until) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return pred();
}

}  // namespace

TEST(CanRuntimeRecovery, TheRuntimesPermissionDrivesL11BackAndNothingElse) {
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

  SteadyClock clock;
  ResolvedRateLaw law(*rig.manipulator);
  RuntimeConfig rc;
  rc.period = 1.0 / rig.config.controlRateHz;
  rc.connectTimeout = 10.0;  // the CiA 402 enable may take seconds under load
  // Every frame crosses the loopback virtualcan server, and under ThreadSanitizer a fresh set
  // of measurements once came 20 ms (the default 5 cycles) late. This test is about the
  // recovery permission; the runtime's reaction to missing feedback is checked in virtual time
  // (tests/runtime/test_runtime.cpp), the master's in test_can_faults.cpp.
  rc.feedbackMissingCycles = kCrossProcessFeedbackMissingCycles;
  Runtime rt(*rig.manipulator, *rig.backend, law, clock, rc);
  std::vector<Event> events;
  auto saw = [&](const std::string& text) {
    rt.pollEvents(events);
    for (const auto& e : events)
      if (std::string(e.message()).find(text) != std::string::npos) return true;
    return false;
  };
  const Result<> connected = rt.connect();
  ASSERT_TRUE(connected) << connected.error();
  const Result<> started = rt.start();
  ASSERT_TRUE(started) << started.error();

  ASSERT_TRUE(waitFor([&] { return rt.snapshot().mode == Mode::Fault; }, 5.0));
  const std::string why = rt.snapshot().faultText;
  EXPECT_NE(why.find("L11 measured 60.7"), std::string::npos) << why;
  ASSERT_TRUE(waitFor([&] { return rt.snapshot().recoverableJoint == l11; }, 2.0))
      << "no reading of L11 to recover from";
  rt.enable();
  ASSERT_TRUE(waitFor([&] { return saw("enable refused"); }, 1.0));

  rt.permitRecovery(l11);
  ASSERT_TRUE(waitFor([&] { return saw("recovery permitted: L11"); }, 1.0))
      << (saw("recovery refused") ? "refused" : "no answer");
  ASSERT_TRUE(waitFor([&] { return rt.snapshot().recoveryJoint == l11; }, 1.0));
  rt.resetFault();
  ASSERT_TRUE(
      waitFor([&] { return rt.snapshot().mode == Mode::Disabled && rt.snapshot().connected; }, 8.0))
      << rt.snapshot().faultText;
  rt.enable();
  ASSERT_TRUE(waitFor([&] { return rt.snapshot().mode == Mode::Enabled; }, 8.0))
      << rt.snapshot().faultText;
  const double first = rt.snapshot().realCommanded[l11];
  EXPECT_NEAR(first, 60.7, 1e-3);

  // In: L11 comes down.
  auto jogFor = [&](double seconds, double rate) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < until) {
      rt.jogReal(l11, rate);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    rt.stopMotion();
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  };
  jogFor(1.0, -1.0);
  ASSERT_NE(rt.snapshot().mode, Mode::Fault) << rt.snapshot().faultText;
  const double in = rt.snapshot().realCommanded[l11];
  EXPECT_LT(in, first - 0.2);
  // Out, and a Cartesian jog: refused, nothing moves.
  jogFor(0.3, +1.0);
  rt.jogCartesian((Twist() << 0, 0, 1.0, 0, 0, 0).finished(), {});
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_TRUE(saw("recovery: only L11 toward its range"));
  EXPECT_LE(rt.snapshot().realCommanded[l11], in + 1e-12);
  EXPECT_NE(rt.snapshot().mode, Mode::Fault) << rt.snapshot().faultText;
  rt.stop();

  // On the bus: L11's targets only ever went down; every other target stayed in its limits.
  const auto& axis = rig.config.axes[static_cast<std::size_t>(l11)];
  const auto targets = targetsOf(tap.frames(), rig.config, axis.nodeId);
  ASSERT_GT(targets.size(), 100u);
  for (std::size_t i = 1; i < targets.size(); ++i)
    ASSERT_LE(targets[i], targets[i - 1] + 1e-12) << "target " << i << " moved out";
  EXPECT_LE(targets.front(), 60.7 + 1e-3);
  EXPECT_LT(targets.back(), 60.7 - 0.2);
  for (std::size_t k = 0; k < rig.config.axes.size(); ++k) {
    if (static_cast<int>(k) == l11) continue;
    const auto& a = rig.config.axes[k];
    for (double t : targetsOf(tap.frames(), rig.config, a.nodeId)) {
      ASSERT_GE(t, a.minPosition - 1e-9);
      ASSERT_LE(t, a.maxPosition + 1e-9);
    }
  }
}
