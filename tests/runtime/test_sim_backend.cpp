#include "vgt/config.hpp"
#include "vgt/hardware/sim_backend.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace vgt;

namespace {

struct Sim {
  std::unique_ptr<Manipulator> m = loadManipulator("sers-8dof");
  VirtualClock clock;
  std::unique_ptr<SimBackend> sim;
  JointVector measured;
  BackendStatus status;

  explicit Sim(SimBackendOptions o = {}) {
    sim = std::make_unique<SimBackend>(*m, clock, o);
    EXPECT_TRUE(sim->connect());
  }
  // Hold `cmd` for `seconds` in 4 ms cycles, reading each cycle.
  void run(const JointVector& cmd, double seconds) {
    for (int i = 0; i < static_cast<int>(std::lround(seconds / 0.004)); ++i) {
      clock.advance(0.004);
      sim->readMeasured(measured, status);
      sim->writeCommand(cmd);
    }
  }
};

TEST(SimBackend, ServoFollowsWithLagAndRateLimit) {
  Sim s;
  JointVector cmd = *s.m->startReal;
  cmd[2] += 3.0;  // L11: 3 in at the 8 in/s rate limit takes 0.375 s, plus the lag
  s.run(cmd, 0.25);
  // Half-way in time: not there yet, and never faster than the rate limit allows.
  const double moved = s.sim->truePositions()[2] - (*s.m->startReal)[2];
  EXPECT_GT(moved, 0.5);
  EXPECT_LT(moved, SimBackendOptions{}.lengthRateLimit * 0.25 + 1e-9);
  s.run(cmd, 1.0);
  EXPECT_NEAR(s.sim->truePositions()[2], cmd[2], 1e-6);
  EXPECT_EQ(s.status.state, BackendState::Ready);
}

TEST(SimBackend, MeasurementIsQuantized) {
  SimBackendOptions o;
  o.lengthQuantum = 0.01;
  Sim s(o);
  JointVector cmd = *s.m->startReal;
  cmd[3] += 0.123456;
  s.run(cmd, 1.0);
  const double counts = s.measured[3] / 0.01;
  EXPECT_NEAR(counts, std::round(counts), 1e-6);
  EXPECT_NEAR(s.measured[3], cmd[3], 0.005 + 1e-9);
}

TEST(SimBackend, SeededNoiseIsRepeatable) {
  SimBackendOptions o;
  o.lengthNoise = 0.01;
  o.seed = 42;
  Sim a(o), b(o);
  o.seed = 43;
  Sim c(o);
  const JointVector cmd = *a.m->startReal;
  a.run(cmd, 0.1);
  b.run(cmd, 0.1);
  c.run(cmd, 0.1);
  EXPECT_EQ(a.measured, b.measured);
  EXPECT_NE(a.measured, c.measured);
}

TEST(SimBackend, StuckActuatorStopsButStillReports) {
  Sim s;
  JointVector cmd = *s.m->startReal;
  s.sim->injectStuck(2);
  const std::uint64_t seq0 = s.status.feedbackSequence;
  cmd[2] += 1.0;
  cmd[3] += 1.0;
  s.run(cmd, 1.0);
  EXPECT_DOUBLE_EQ(s.sim->truePositions()[2], (*s.m->startReal)[2]);
  EXPECT_NEAR(s.sim->truePositions()[3], cmd[3], 1e-6);
  EXPECT_GT(s.status.feedbackSequence, seq0);
  EXPECT_EQ(s.status.state, BackendState::Ready);
}

TEST(SimBackend, FeedbackLossFreezesTheSequence) {
  Sim s;
  s.run(*s.m->startReal, 0.02);
  const std::uint64_t seq = s.status.feedbackSequence;
  s.sim->injectFeedbackLoss(true);
  s.run(*s.m->startReal, 0.1);
  EXPECT_EQ(s.status.feedbackSequence, seq);
  s.sim->clearInjections();
  s.run(*s.m->startReal, 0.02);
  EXPECT_GT(s.status.feedbackSequence, seq);
}

TEST(SimBackend, DriveFaultLatchesUntilReset) {
  Sim s;
  s.sim->injectDriveFault(5);
  JointVector cmd = *s.m->startReal;
  cmd[5] += 1.0;
  s.run(cmd, 0.2);
  EXPECT_EQ(s.status.state, BackendState::Fault);
  EXPECT_EQ(s.status.fault, BackendFault::DriveFault);
  EXPECT_EQ(s.status.faultJoint, 5);
  EXPECT_NE(s.status.message.find("L12"), std::string::npos) << s.status.message;
  EXPECT_NEAR(s.sim->truePositions()[5], (*s.m->startReal)[5], 1e-9);  // a faulted drive holds
  EXPECT_TRUE(s.sim->resetFault());
  s.run(*s.m->startReal, 0.01);
  EXPECT_EQ(s.status.state, BackendState::Ready);
}

TEST(SimBackend, RefusesCommandsOutsideTheLimits) {
  Sim s;
  JointVector cmd = *s.m->startReal;
  cmd[2] = s.m->realMax()[2] + 0.1;
  s.run(cmd, 0.1);
  EXPECT_EQ(s.sim->refusedCommands(), 25);
  EXPECT_EQ(s.status.state, BackendState::Fault);
  EXPECT_LE(s.sim->truePositions()[2], s.m->realMax()[2]);
}

TEST(SimBackend, QuickStopHoldsUntilReset) {
  Sim s;
  JointVector cmd = *s.m->startReal;
  cmd[2] += 2.0;
  s.run(cmd, 0.1);
  s.sim->quickStop();
  const double held = s.sim->truePositions()[2];
  s.run(cmd, 0.5);
  EXPECT_DOUBLE_EQ(s.sim->truePositions()[2], held);
  ASSERT_TRUE(s.sim->resetFault());
  s.run(cmd, 1.0);
  EXPECT_NEAR(s.sim->truePositions()[2], cmd[2], 1e-6);
}

}  // namespace

#include "vgt/runtime/backend_registry.hpp"

namespace {

TEST(BackendRegistry, SimIsBuiltInAndUnknownNamesAreExplained) {
  auto m = loadManipulator("sers-8dof");
  VirtualClock clock;
  auto sim = createBackend("sim", *m, clock, {});
  ASSERT_TRUE(sim) << sim.error();
  EXPECT_EQ(sim.value()->name(), "sim");
  const auto nope = createBackend("nope", *m, clock, {});
  EXPECT_FALSE(nope);
  EXPECT_NE(nope.error().find("unknown backend \"nope\""), std::string::npos) << nope.error();
  EXPECT_NE(nope.error().find("sim"), std::string::npos) << nope.error();
}

}  // namespace
