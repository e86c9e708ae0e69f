// The runtime in virtual time: modes, deadman, E-stop, the first command, faults and their
// reset, limits and events.
#include "runtime_fixture.hpp"

#include <cmath>

using namespace vgt;
using vgt::test::maxAbsDiff;
using vgt::test::RuntimeFixture;

namespace {

constexpr int kL11 = 2;

TEST_F(RuntimeFixture, ConnectComputesPhiByModuleFk) {
  EXPECT_FALSE(runtime->snapshot().connected);
  ASSERT_GT(stepUntil([&] { return runtime->snapshot().connected; }, 5), 0);
  const RuntimeSnapshot s = runtime->snapshot();
  EXPECT_EQ(s.mode, Mode::Disabled);
  JointVector phi;
  ASSERT_EQ(manipulator->realToVirtual(s.realMeasured, phi), KinematicsStatus::Ok);
  EXPECT_LT(maxAbsDiff(s.phi, phi), 1e-9);
  EXPECT_TRUE(sawEvent(EventKind::Connection, "connected"));
  // Disabled: nothing is sent.
  EXPECT_EQ(sim->commandCount(), 0U);
}

TEST_F(RuntimeFixture, ConnectTimesOutWithoutFeedback) {
  SimBackendOptions o;
  o.connectDelay = 10.0;
  RuntimeConfig c;
  c.connectTimeout = 0.2;
  build(o, c);
  const int n = stepUntil([&] { return mode() == Mode::Fault; }, cyclesFor(0.2) + 3);
  ASSERT_GT(n, 0);
  EXPECT_EQ(runtime->snapshot().fault, FaultKind::ConnectTimeout);
  EXPECT_TRUE(sawEvent(EventKind::Fault, "no feedback"));
}

TEST_F(RuntimeFixture, ConnectReportsTheBackendsFaultNotATimeout) {
  // A drive already in Fault at power-on: the operator must read that, at once, and not a
  // "no feedback" two seconds later.
  sim->injectDriveFault(3);
  const int n = stepUntil([&] { return mode() == Mode::Fault; }, 3);
  ASSERT_GT(n, 0);
  const RuntimeSnapshot s = runtime->snapshot();
  EXPECT_EQ(s.fault, FaultKind::Backend);
  EXPECT_FALSE(s.connected);
  EXPECT_NE(std::string(s.faultText).find("connect failed"), std::string::npos) << s.faultText;
  EXPECT_NE(std::string(s.faultText).find("L21: drive fault"), std::string::npos) << s.faultText;
  EXPECT_EQ(sim->commandCount(), 0U);
}

TEST_F(RuntimeFixture, FirstCommandEqualsMeasuredPosition) {
  // Power on away from the config's start, off the encoder grid: the first command must be
  // the measurement itself, not the start configuration and not a model round trip.
  SimBackendOptions o;
  JointVector start = *loadManipulator("sers-8dof")->startReal;
  start[0] = 0.3;
  start[kL11] = 47.12345;
  start[6] = 36.2;
  o.start = start;
  build(o);
  connectAndEnable();
  ASSERT_EQ(sim->commandCount(), 1U);
  const RuntimeSnapshot s = runtime->snapshot();
  EXPECT_EQ(sim->lastCommand(), clampToLimits(s.realMeasured));
  EXPECT_LT(maxAbsDiff(sim->lastCommand(), start), 0.001);
  // Holding afterwards does not creep: IK(FK(L)) stays on L.
  step(100);
  EXPECT_LT(maxAbsDiff(sim->lastCommand(), s.realMeasured), 1e-6);
  EXPECT_LT(maxAbsDiff(sim->truePositions(), start), 0.001);
}

TEST_F(RuntimeFixture, EnableBeforeConnectIsRefused) {
  SimBackendOptions o;
  o.connectDelay = 0.1;
  build(o);
  runtime->enable();
  step();
  EXPECT_EQ(mode(), Mode::Disabled);
  EXPECT_TRUE(sawEvent(EventKind::Refused, "enable refused"));
}

TEST_F(RuntimeFixture, JogMovesWhileRefreshedAndDeadmanStopsIt) {
  connectAndEnable();
  const Twist up = (Twist() << 0, 0, 2.0, 0, 0, 0).finished();
  const double z0 = runtime->snapshot().pose.translation().z();
  // Held for 1 s, refreshed every 40 ms (well inside the 150 ms timeout).
  for (int i = 0; i < 25; ++i) {
    runtime->jogCartesian(up, {});
    step(10);
    ASSERT_EQ(mode(), Mode::Jogging) << i;
  }
  runtime->jogCartesian(up, {});  // the last refresh: released from here on
  const double z1 = runtime->snapshot().pose.translation().z();
  EXPECT_GT(z1 - z0, 1.5);  // ~2 in/s for 1 s
  // Within the timeout plus one cycle it stops.
  const int n = stepUntil([&] { return mode() == Mode::Enabled; }, 200);
  ASSERT_GT(n, 0);
  EXPECT_LE(n, cyclesFor(runtime->config().deadmanTimeout) + 1);
  EXPECT_GE(n, cyclesFor(runtime->config().deadmanTimeout) - 1);
  EXPECT_TRUE(sawEvent(EventKind::Deadman, "deadman released"));
  const JointVector stopped = sim->lastCommand();
  step(100);
  EXPECT_EQ(sim->lastCommand(), stopped);  // no motion commanded once released
  const double z2 = runtime->snapshot().pose.translation().z();
  EXPECT_LT(z2 - z1, 2.0 * (runtime->config().deadmanTimeout + 0.05));
}

TEST_F(RuntimeFixture, EStopHoldsAtOnceAndNeedsReset) {
  connectAndEnable();
  for (int i = 0; i < 10; ++i) {
    runtime->jogReal(kL11, 1.0);
    step(10);
  }
  ASSERT_EQ(mode(), Mode::Jogging);
  const std::uint64_t sent = sim->commandCount();
  runtime->emergencyStop();
  step();
  EXPECT_EQ(mode(), Mode::Fault);
  EXPECT_TRUE(runtime->snapshot().estop);
  EXPECT_EQ(runtime->snapshot().fault, FaultKind::EStop);
  EXPECT_TRUE(sim->quickStopped());
  EXPECT_EQ(sim->commandCount(), sent);  // nothing more was sent, not even this cycle
  const JointVector held = sim->truePositions();
  // The operator keeps pressing jog and enable: refused, nothing moves.
  for (int i = 0; i < 20; ++i) {
    runtime->jogReal(kL11, 1.0);
    runtime->enable();
    step(5);
  }
  EXPECT_EQ(mode(), Mode::Fault);
  EXPECT_EQ(sim->commandCount(), sent);
  EXPECT_LT(maxAbsDiff(sim->truePositions(), held), 1e-12);
  EXPECT_TRUE(sawEvent(EventKind::Refused, "jog refused: E-stop pressed"));
  EXPECT_TRUE(sawEvent(EventKind::Refused, "enable refused"));
  step(50);  // let the refused jog expire
  runtime->resetFault();
  step();
  EXPECT_EQ(mode(), Mode::Disabled);
  EXPECT_FALSE(runtime->snapshot().estop);
  runtime->enable();
  step();
  EXPECT_EQ(mode(), Mode::Enabled);
  EXPECT_EQ(sim->lastCommand(), clampToLimits(runtime->snapshot().realMeasured));
}

TEST_F(RuntimeFixture, DisableStopsCommands) {
  connectAndEnable();
  runtime->disable();
  step();
  const std::uint64_t n = sim->commandCount();
  runtime->jogReal(kL11, 1.0);
  step(10);
  EXPECT_EQ(mode(), Mode::Disabled);
  EXPECT_EQ(sim->commandCount(), n);
}

TEST_F(RuntimeFixture, JogStopsAtTheRealLimitWithAnEvent) {
  connectAndEnable();
  // L11 from 45 towards its max of 55.5 at 2 in/s: about 5.3 s.
  for (int i = 0; i < 200; ++i) {
    runtime->jogReal(kL11, 2.0);
    step(10);
  }
  const RuntimeSnapshot s = runtime->snapshot();
  EXPECT_EQ(s.mode, Mode::Jogging);
  EXPECT_EQ(s.limitJoint, kL11);
  EXPECT_TRUE(s.limitAtMax);
  EXPECT_LE(s.realCommanded[kL11], manipulator->realMax()[kL11]);
  EXPECT_GT(s.realCommanded[kL11], manipulator->realMax()[kL11] - 2.0 * 2 * period());
  EXPECT_TRUE(sawEvent(EventKind::LimitReached, "limit reached: L11 max"));
  EXPECT_EQ(sim->refusedCommands(), 0);
  // Exactly one limit event, not one per cycle.
  int n = 0;
  for (const auto& e : all) n += e.kind == EventKind::LimitReached;
  EXPECT_EQ(n, 1);
}

TEST_F(RuntimeFixture, SpeedOverrideScalesJogs) {
  connectAndEnable();
  runtime->setSpeedOverride(0.25);
  const double l0 = runtime->snapshot().realCommanded[kL11];
  for (int i = 0; i < 25; ++i) {
    runtime->jogReal(kL11, 2.0);
    step(10);
  }
  EXPECT_NEAR(runtime->snapshot().realCommanded[kL11] - l0, 0.25 * 2.0 * 250 * period(), 0.05);
}

// ---- faults ------------------------------------------------------------------------------------

enum class Injection { Stuck, FeedbackLost, DriveFault };

class FaultTest : public RuntimeFixture, public ::testing::WithParamInterface<Injection> {};

TEST_P(FaultTest, ReactsInTimeHoldsAndResumesWithoutJump) {
  connectAndEnable();
  const RuntimeConfig& cfg = runtime->config();
  const int jogJoint = 6;  // L22: the stuck actuator is the one being moved
  auto jog = [&] { runtime->jogReal(jogJoint, 1.0); };
  for (int i = 0; i < 10; ++i) {
    jog();
    step(10);
  }
  ASSERT_EQ(mode(), Mode::Jogging);

  switch (GetParam()) {
    case Injection::Stuck:
      sim->injectStuck(jogJoint);
      break;
    case Injection::FeedbackLost:
      sim->injectFeedbackLoss(true);
      break;
    case Injection::DriveFault:
      sim->injectDriveFault(jogJoint);
      break;
  }
  // Detection time: when the fault becomes observable plus the configured confirmation.
  int observable = -1, faulted = -1;
  for (int c = 1; c <= 1000 && faulted < 0; ++c) {
    if (c % 10 == 0) jog();
    const JointVector before = sim->lastCommand();
    step();
    if (observable < 0) {
      // The following error is observable once commanded minus measured exceeds the tolerance.
      if (GetParam() != Injection::Stuck ||
          std::abs(before[jogJoint] - sim->truePositions()[jogJoint]) > cfg.followingErrorLength)
        observable = c;
    }
    if (mode() == Mode::Fault) faulted = c;
  }
  ASSERT_GT(faulted, 0);
  const int confirm = GetParam() == Injection::Stuck          ? cfg.followingErrorCycles
                      : GetParam() == Injection::FeedbackLost ? cfg.feedbackMissingCycles
                                                              : 0;
  EXPECT_LE(faulted - observable, confirm + 3)
      << "observable at " << observable << ", fault at " << faulted;
  const RuntimeSnapshot f = runtime->snapshot();
  const char* expected = GetParam() == Injection::Stuck          ? "L22 does not follow"
                         : GetParam() == Injection::FeedbackLost ? "feedback missing"
                                                                 : "L22: drive fault";
  EXPECT_NE(std::string(f.faultText).find(expected), std::string::npos) << f.faultText;
  EXPECT_TRUE(sawEvent(EventKind::Fault, expected));
  EXPECT_TRUE(sim->quickStopped());

  // Holds: nothing moves and nothing is sent while the operator keeps jogging.
  const std::uint64_t sent = sim->commandCount();
  const JointVector held = sim->truePositions();
  for (int i = 0; i < 30; ++i) {
    jog();
    step(5);
  }
  EXPECT_EQ(sim->commandCount(), sent);
  EXPECT_LT(maxAbsDiff(sim->truePositions(), held), 1e-12);
  EXPECT_TRUE(sawEvent(EventKind::Refused, "jog refused"));
  EXPECT_EQ(sim->refusedCommands(), 0);

  // Repair, reset, enable: the first command is the measured position, then motion resumes
  // from there in small steps.
  sim->clearInjections();
  step(50);
  runtime->resetFault();
  step();
  ASSERT_EQ(mode(), Mode::Disabled);
  runtime->enable();
  step();
  ASSERT_EQ(mode(), Mode::Enabled);
  EXPECT_EQ(sim->lastCommand(), clampToLimits(runtime->snapshot().realMeasured));
  EXPECT_LT(maxAbsDiff(sim->lastCommand(), held), 0.001);
  JointVector prev = sim->lastCommand();
  double biggestStep = 0.0;
  for (int i = 0; i < 50; ++i) {
    if (i % 10 == 0) jog();
    step();
    biggestStep = std::max(biggestStep, maxAbsDiff(sim->lastCommand(), prev));
    prev = sim->lastCommand();
  }
  EXPECT_EQ(mode(), Mode::Jogging);
  EXPECT_LE(biggestStep, 1.0 * period() + 1e-9);  // 1 in/s jog: no jump
  EXPECT_GT(sim->lastCommand()[jogJoint] - held[jogJoint], 0.1);
}

INSTANTIATE_TEST_SUITE_P(Sim, FaultTest,
                         ::testing::Values(Injection::Stuck, Injection::FeedbackLost,
                                           Injection::DriveFault),
                         [](const auto& p) {
                           switch (p.param) {
                             case Injection::Stuck:
                               return std::string("ActuatorStuck");
                             case Injection::FeedbackLost:
                               return std::string("FeedbackLost");
                             case Injection::DriveFault:
                               return std::string("DriveFault");
                           }
                           return std::string("?");
                         });

TEST_F(RuntimeFixture, FaultWhileDisabledIsReportedToo) {
  connectAndEnable();
  runtime->disable();
  step();
  sim->injectFeedbackLoss(true);
  const int n = stepUntil([&] { return mode() == Mode::Fault; }, 20);
  EXPECT_GT(n, 0);
  EXPECT_LE(n, runtime->config().feedbackMissingCycles + 3);
}

TEST_F(RuntimeFixture, ResetWithoutFaultDoesNothing) {
  connectAndEnable();
  runtime->resetFault();
  step();
  EXPECT_EQ(mode(), Mode::Enabled);
}

// ---- moves ---------------------------------------------------------------------------------

TEST_F(RuntimeFixture, MoveToVirtualTargetArrivesSmoothly) {
  connectAndEnable();
  MoveTarget t;
  t.kind = MoveTarget::Kind::Virtual;
  t.joints = runtime->snapshot().phi;
  t.joints[0] += degToRad(10.0);
  t.joints[4] += 1.5;
  t.speed = 0.5;
  runtime->moveTo(t);
  JointVector prev = sim->lastCommand();
  double biggest = 0.0;
  const int n = stepUntil(
      [&] {
        if (runtime->snapshot().cycle % 10 == 0) runtime->deadman();
        biggest = std::max(biggest, maxAbsDiff(sim->lastCommand(), prev));
        prev = sim->lastCommand();
        return mode() == Mode::Enabled;
      },
      5000);
  ASSERT_GT(n, 0);
  EXPECT_LT(maxAbsDiff(runtime->snapshot().phi, t.joints), test::kJointTargetTolerance);
  EXPECT_TRUE(sawEvent(EventKind::Program, "target reached"));
  EXPECT_LT(biggest, 0.05);
}

TEST_F(RuntimeFixture, MoveIsPausedByTheDeadmanAndResumes) {
  connectAndEnable();
  MoveTarget t;
  t.joints = runtime->snapshot().phi;
  t.joints[4] += 1.0;
  t.speed = 0.3;
  runtime->moveTo(t);
  step(20);
  ASSERT_EQ(mode(), Mode::MovingToTarget);
  // Not refreshed: paused after the timeout, Phi frozen.
  step(cyclesFor(runtime->config().deadmanTimeout) + 2);
  RuntimeSnapshot s = runtime->snapshot();
  EXPECT_TRUE(s.paused);
  EXPECT_EQ(s.mode, Mode::MovingToTarget);
  const JointVector frozen = s.phi;
  step(50);
  EXPECT_EQ(runtime->snapshot().phi, frozen);
  EXPECT_TRUE(sawEvent(EventKind::Deadman, "paused"));
  // Held again: resumes and arrives.
  const int n = stepUntil(
      [&] {
        runtime->deadman();
        return mode() == Mode::Enabled;
      },
      5000);
  ASSERT_GT(n, 0);
  EXPECT_LT(maxAbsDiff(runtime->snapshot().phi, t.joints), test::kJointTargetTolerance);
  EXPECT_TRUE(sawEvent(EventKind::Program, "target reached"));
}

TEST_F(RuntimeFixture, MoveToPoseTarget) {
  connectAndEnable();
  MoveTarget t;
  t.kind = MoveTarget::Kind::Cartesian;
  t.pose = runtime->snapshot().pose;
  t.pose.translation() += Eigen::Vector3d(0, 0, 3.0);
  runtime->moveTo(t);
  const int n = stepUntil(
      [&] {
        runtime->deadman();
        return mode() == Mode::Enabled;
      },
      10000);
  ASSERT_GT(n, 0);
  EXPECT_LT((runtime->snapshot().pose.translation() - t.pose.translation()).norm(), 1e-3);
}

TEST_F(RuntimeFixture, JogRefusedDuringMove) {
  connectAndEnable();
  MoveTarget t;
  t.joints = runtime->snapshot().phi;
  t.joints[4] += 3.0;
  runtime->moveTo(t);
  step(5);
  runtime->jogReal(kL11, 1.0);
  step(2);
  EXPECT_EQ(mode(), Mode::MovingToTarget);
  EXPECT_TRUE(sawEvent(EventKind::Refused, "jog refused in mode MovingToTarget"));
  runtime->stopMotion();
  step();
  EXPECT_EQ(mode(), Mode::Enabled);
}

TEST_F(RuntimeFixture, StatisticsInVirtualTime) {
  connectAndEnable();
  step(500);
  const LoopStatistics st = runtime->statistics();
  EXPECT_EQ(st.cycles, 502U);
  EXPECT_DOUBLE_EQ(st.periodP50, 0.004);
  EXPECT_DOUBLE_EQ(st.periodP99, 0.004);
  EXPECT_DOUBLE_EQ(st.periodMax, 0.004);
  EXPECT_GT(st.execMax, 0.0);
  EXPECT_GE(st.execP99, st.execP50);
}

TEST_F(RuntimeFixture, RunsAreDeterministic) {
  auto run = [&] {
    build();
    connectAndEnable();
    for (int i = 0; i < 30; ++i) {
      runtime->jogCartesian((Twist() << 1.0, 0, 1.0, 0, 0.05, 0).finished(), {});
      step(10);
    }
    return sim->truePositions();
  };
  const JointVector a = run();
  const JointVector b = run();
  EXPECT_EQ(a, b);
}

}  // namespace

namespace {

TEST_F(RuntimeFixture, AJogHeldThroughResetAndEnableDoesNotStartByItself) {
  connectAndEnable();
  runtime->emergencyStop();
  step();
  ASSERT_EQ(mode(), Mode::Fault);
  // The operator keeps the jog button pressed all along.
  for (int i = 0; i < 30; ++i) {
    runtime->jogReal(2, 1.0);
    if (i == 10) runtime->resetFault();
    if (i == 12) runtime->enable();
    step(5);
  }
  EXPECT_EQ(mode(), Mode::Enabled);
  // Released and pressed again: now it jogs.
  step(50);
  runtime->jogReal(2, 1.0);
  step();
  EXPECT_EQ(mode(), Mode::Jogging);
}

}  // namespace

namespace {

TEST_F(RuntimeFixture, AReleasedRefusedJogIsOverAtOnce) {
  // Pressed while disabled (refused), released, enabled, pressed again at once: the second
  // press is a new jog, it does not wait for the first press's deadman to run out.
  ASSERT_GT(stepUntil([&] { return runtime->snapshot().connected; }, 10), 0);
  runtime->jogReal(2, 1.0);
  step(3);
  EXPECT_EQ(mode(), Mode::Disabled);
  EXPECT_TRUE(sawEvent(EventKind::Refused, "jog refused"));
  runtime->stopMotion();  // the release
  runtime->enable();
  step();
  ASSERT_EQ(mode(), Mode::Enabled);
  const JointVector before = sim->lastCommand();
  runtime->jogReal(2, 1.0);  // well within the first press's 150 ms
  step(10);
  EXPECT_EQ(mode(), Mode::Jogging);
  EXPECT_GT(sim->lastCommand()[2] - before[2], 0.01);
}

TEST_F(RuntimeFixture, ABackendFaultWhileConnectingFailsAtOnceWithItsReason) {
  // A drive that is in Fault at power-on: the backend reports it with its first feedback, and
  // the runtime says so at once instead of waiting for the connect timeout.
  sim->injectDriveFault(kL11);
  const int n = stepUntil([&] { return mode() == Mode::Fault; }, 3);
  ASSERT_GT(n, 0);
  const RuntimeSnapshot s = runtime->snapshot();
  EXPECT_FALSE(s.connected);
  EXPECT_EQ(s.fault, FaultKind::Backend);
  EXPECT_NE(std::string(s.faultText).find("connect failed"), std::string::npos) << s.faultText;
  EXPECT_NE(std::string(s.faultText).find("L11: drive fault"), std::string::npos) << s.faultText;
  EXPECT_EQ(sim->commandCount(), 0U);
}

}  // namespace
