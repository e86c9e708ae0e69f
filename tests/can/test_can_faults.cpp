// Each fault of docs/can-interface.md section 5, injected in the emulated drives: the backend must
// react within the detection time plus 3 control periods, hold every axis (quick stop), never
// command anything outside the limits, say why, and after the reset resume from the measured
// positions without a jump.

#include "can_test_support.hpp"

#include <gtest/gtest.h>

#include <thread>

using namespace vgt;
using namespace vgt::can;
using namespace vgt::can::test;

namespace {

constexpr double kPeriod = 0.004;  // 250 Hz, the default control rate

struct Expectation {
  BackendFault fault;
  int joint;           // -1: any
  double detectionMs;  // the documented detection time of this fault
  const char* words;   // must appear in the operator message
};

void expectWithinLimits(const Rig& rig) {
  for (const auto& n : rig.drives->snapshot()) {
    const AxisConfig* a = rig.config.axisOfNode(n.nodeId);
    ASSERT_NE(a, nullptr);
    if (!n.anyTarget) continue;
    EXPECT_GE(n.minTarget, a->minPosition - 1e-9)
        << "node " << n.nodeId << " was commanded below its limit";
    EXPECT_LE(n.maxTarget, a->maxPosition + 1e-9)
        << "node " << n.nodeId << " was commanded above its limit";
  }
}

// Moves L11 out at `speed` (in/s) from where it is, until the fault or `seconds`.
LoopResult moveUntilFault(Rig& rig, double seconds, double speed,
                          std::vector<std::pair<Clock::time_point, double>>* log = nullptr) {
  JointVector start;
  BackendStatus s;
  rig.backend->readMeasured(start, s);
  return runLoop(*rig.backend, seconds, kPeriod, [&](double t, const JointVector&) {
    JointVector c = start;
    c[0] = std::min(start[0] + speed * t, rig.config.axes[0].maxPosition);
    if (log) log->emplace_back(Clock::now(), c[0]);
    return c;
  });
}

// `hearsUs`: the drives still receive the master (not so on a silent bus, where they hold
// because no SYNC reaches them).
void expectHoldsStill(Rig& rig, bool hearsUs = true) {
  // The quick stop takes effect at the next SYNC; let it settle, then keep writing moving
  // commands as a careless caller might: nothing may move.
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const auto before = rig.drives->snapshot();
  JointVector m;
  BackendStatus s;
  rig.backend->readMeasured(m, s);
  for (int i = 0; i < 25; ++i) {
    JointVector c = m;
    c[0] += 0.01 * i;
    rig.backend->writeCommand(c);
    std::this_thread::sleep_for(std::chrono::milliseconds(4));
  }
  const auto after = rig.drives->snapshot();
  for (std::size_t k = 0; k < after.size(); ++k) {
    EXPECT_EQ(after[k].target, before[k].target)
        << "node " << after[k].nodeId << " got a new target during the fault";
    if (hearsUs) {
      EXPECT_NE(after[k].state, DriveState::OperationEnabled)
          << "node " << after[k].nodeId << " still enabled";
    }
    EXPECT_LE(std::abs(after[k].actual - before[k].actual), 1)
        << "node " << after[k].nodeId << " moved during the fault";
  }
}

void expectResumesFromMeasured(Rig& rig) {
  std::string err;
  const Result<> reset = rig.backend->resetFault();
  ASSERT_TRUE(reset) << reset.error();
  ASSERT_TRUE(becomesReady(*rig.backend, 3000, err)) << err;
  JointVector m0;
  BackendStatus s;
  ASSERT_TRUE(rig.backend->readMeasured(m0, s));
  for (const auto& n : rig.drives->snapshot()) {
    EXPECT_EQ(n.state, DriveState::OperationEnabled);
    // Within one encoder count: the target is the actual position, quantized.
    EXPECT_LE(n.maxEnableJump, 1.0 / rig.config.axes[0].countsPerUnit + 1e-12)
        << "node " << n.nodeId << " was re-enabled away from its actual position";
  }
  // The runtime re-syncs: the first command is the measured position, then it moves on.
  const auto r = runLoop(*rig.backend, 0.4, kPeriod, [&](double t, const JointVector&) {
    JointVector c = m0;
    c[0] = std::max(m0[0] - 0.5 * t, rig.config.axes[0].minPosition);
    return c;
  });
  ASSERT_FALSE(r.faulted) << r.status.message;
  EXPECT_LT(r.lastMeasured[0], m0[0] - 0.1) << "motion did not resume";
  EXPECT_NEAR(r.lastMeasured[3], m0[3], 1e-3);
}

void runFaultCase(Rig& rig, const Expectation& e, const std::function<void()>& inject,
                  const std::function<void()>& clear, bool hearsUs = true, double speed = 0.5) {
  inject();
  const auto r = moveUntilFault(rig, 3.0, speed);
  ASSERT_TRUE(r.faulted) << "no fault detected";
  EXPECT_EQ(r.status.state, BackendState::Fault);
  EXPECT_EQ(static_cast<int>(r.status.fault), static_cast<int>(e.fault)) << r.status.message;
  if (e.joint >= 0) {
    EXPECT_EQ(r.status.faultJoint, e.joint) << r.status.message;
  }
  EXPECT_NE(r.status.message.find(e.words), std::string::npos) << r.status.message;
  const auto injected = rig.drives->injectionTime();
  ASSERT_NE(injected, Clock::time_point{}) << "the injection never took effect";
  const double latency = ms(rig.backend->faultTime() - injected);
  EXPECT_GE(latency, 0.0);
  EXPECT_LE(latency, (e.detectionMs + 3 * kPeriod * 1000.0) * kTimingSlack) << r.status.message;
  expectHoldsStill(rig, hearsUs);
  expectWithinLimits(rig);
  clear();
  // Heartbeats and PDOs come back before the operator resets.
  std::this_thread::sleep_for(std::chrono::milliseconds(2 * rig.config.heartbeatProducerMs + 10));
  expectResumesFromMeasured(rig);
  expectWithinLimits(rig);
}

}  // namespace

TEST(CanFault, HeartbeatTimeout) {
  Rig rig;
  ASSERT_TRUE(makeRig(rig));
  runFaultCase(
      rig,
      {BackendFault::HeartbeatTimeout, 2, double(rig.config.heartbeatTimeoutMs), "heartbeat lost"},
      [&] { rig.drives->injectHeartbeatLoss(3, 0.05); }, [&] { rig.drives->clearFaults(); });
}

TEST(CanFault, Emergency) {
  Rig rig;
  ASSERT_TRUE(makeRig(rig));
  runFaultCase(
      rig, {BackendFault::Emergency, 1, 0.0, "EMCY 0x4210"},
      [&] { rig.drives->injectEmcy(2, 0.05, 0x4210); }, [&] { rig.drives->clearFaults(); });
}

TEST(CanFault, DriveFaultStateWithoutEmcy) {
  Rig rig;
  ASSERT_TRUE(makeRig(rig));
  // Seen in the statusword of the next TPDO: one period.
  runFaultCase(
      rig, {BackendFault::DriveFault, 3, kPeriod * 1000.0, "Fault state"},
      [&] { rig.drives->injectDriveFault(4, 0.05, 0x2310, false); },
      [&] { rig.drives->clearFaults(); });
}

TEST(CanFault, DriveFaultWithEmcyReportsTheEmcyFirst) {
  Rig rig;
  ASSERT_TRUE(makeRig(rig));
  runFaultCase(
      rig, {BackendFault::Emergency, 4, 0.0, "0x2310"},
      [&] { rig.drives->injectDriveFault(5, 0.05, 0x2310, true); },
      [&] { rig.drives->clearFaults(); });
}

TEST(CanFault, FeedbackMissing) {
  Rig rig;
  ASSERT_TRUE(makeRig(rig));
  runFaultCase(
      rig,
      {BackendFault::FeedbackMissing, 5, rig.config.feedbackMissingCycles * kPeriod * 1000.0,
       "no feedback"},
      [&] { rig.drives->setDropTpdo(6, 1.0); }, [&] { rig.drives->clearFaults(); });
}

TEST(CanFault, BusSilence) {
  Rig rig;
  ASSERT_TRUE(makeRig(rig));
  runFaultCase(
      rig,
      {BackendFault::BusError, -1, rig.config.feedbackMissingCycles * kPeriod * 1000.0,
       "bus silent"},
      [&] { rig.drives->injectBusSilence(0.05); }, [&] { rig.drives->clearFaults(); }, false);
}

TEST(CanFault, FollowingErrorOfAStuckActuator) {
  Rig rig;
  ASSERT_TRUE(makeRig(rig));
  const double speed = 1.0;  // in/s
  rig.drives->injectStuck(1, 0.05);
  std::vector<std::pair<Clock::time_point, double>> log;
  const auto r = moveUntilFault(rig, 3.0, speed, &log);
  ASSERT_TRUE(r.faulted);
  EXPECT_EQ(r.status.fault, BackendFault::FollowingError) << r.status.message;
  EXPECT_EQ(r.status.faultJoint, 0);
  EXPECT_NE(r.status.message.find("following error"), std::string::npos) << r.status.message;
  // The detection time starts when the command first left the window around the stuck
  // actuator; from there it takes following_error_cycles periods.
  const double stuckAt = r.lastMeasured[0];
  const double window = rig.config.axes[0].followingError;
  Clock::time_point crossed{};
  for (const auto& [t, c] : log) {
    if (std::abs(c - stuckAt) > window) {
      crossed = t;
      break;
    }
  }
  ASSERT_NE(crossed, Clock::time_point{});
  const double latency = ms(rig.backend->faultTime() - crossed);
  EXPECT_LE(latency, (rig.config.followingErrorCycles + 3) * kPeriod * 1000.0 * kTimingSlack);
  expectHoldsStill(rig);
  expectWithinLimits(rig);
  rig.drives->clearFaults();
  expectResumesFromMeasured(rig);
}

TEST(CanSafety, RefusesACommandOutsideTheLimits) {
  Rig rig;
  ASSERT_TRUE(makeRig(rig));
  JointVector m;
  BackendStatus s;
  ASSERT_TRUE(rig.backend->readMeasured(m, s));
  rig.backend->writeCommand(m);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  JointVector bad = m;
  bad[2] = rig.config.axes[2].maxPosition + 0.5;
  rig.backend->writeCommand(bad);
  const auto t0 = Clock::now();
  ASSERT_TRUE(waitForFault(*rig.backend, s, 200));
  EXPECT_EQ(s.fault, BackendFault::Other) << s.message;
  EXPECT_EQ(s.faultJoint, 2);
  EXPECT_NE(s.message.find("outside its limits"), std::string::npos) << s.message;
  EXPECT_LE(ms(rig.backend->faultTime() - t0), 3 * kPeriod * 1000.0 * kTimingSlack);
  expectHoldsStill(rig);
  expectWithinLimits(rig);
  // Not a number is refused the same way.
  expectResumesFromMeasured(rig);
  ASSERT_TRUE(rig.backend->readMeasured(m, s));
  bad = m;
  bad[4] = std::nan("");
  rig.backend->writeCommand(bad);
  EXPECT_TRUE(waitForFault(*rig.backend, s, 200));
  EXPECT_NE(s.message.find("not a number"), std::string::npos) << s.message;
  expectWithinLimits(rig);
}

TEST(CanSafety, RefusesAFirstCommandThatJumps) {
  Rig rig;
  ASSERT_TRUE(makeRig(rig));
  JointVector m;
  BackendStatus s;
  ASSERT_TRUE(rig.backend->readMeasured(m, s));
  const auto before = rig.drives->snapshot();
  JointVector jump = m;
  jump[1] += 2.0;  // within the limits, but not where the actuator is
  rig.backend->writeCommand(jump);
  ASSERT_TRUE(waitForFault(*rig.backend, s, 200));
  EXPECT_NE(s.message.find("no jumps"), std::string::npos) << s.message;
  EXPECT_EQ(rig.drives->snapshot()[1].target, before[1].target);
}

TEST(CanSafety, QuickStopHoldsUntilReset) {
  Rig rig;
  ASSERT_TRUE(makeRig(rig));
  auto r = moveUntilFault(rig, 0.2, 0.5);
  ASSERT_FALSE(r.faulted) << r.status.message;
  rig.backend->quickStop();
  r = moveUntilFault(rig, 0.5, 0.5);
  ASSERT_TRUE(r.faulted);
  EXPECT_NE(r.status.message.find("quick stop"), std::string::npos);
  // The master latches the quick stop at once; the drives take it from the next controlword
  // frame, which on a slow machine (ASan) may still be on its way.
  auto allQuickStopped = [&] {
    for (const auto& n : rig.drives->snapshot())
      if (n.state != DriveState::QuickStopActive) return false;
    return true;
  };
  for (int i = 0; i < 100 && !allQuickStopped(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  for (const auto& n : rig.drives->snapshot())
    EXPECT_EQ(n.state, DriveState::QuickStopActive) << "node " << n.nodeId;
  expectHoldsStill(rig);
  expectResumesFromMeasured(rig);
}

TEST(CanFault, LateFramesWithinAPeriodAreTolerated) {
  Rig rig;
  ASSERT_TRUE(makeRig(rig));
  rig.drives->setLateTpdo(0, 1);
  const auto r = moveUntilFault(rig, 0.5, 0.5);
  EXPECT_FALSE(r.faulted) << r.status.message;
}

TEST(CanSafety, AResetWhileTheCausePersistsFaultsAgainWithTheReason) {
  Rig rig;
  ASSERT_TRUE(makeRig(rig));
  // A reset with nothing latched changes nothing.
  std::string err;
  const Result<> idleReset = rig.backend->resetFault();
  ASSERT_TRUE(idleReset) << idleReset.error();
  JointVector m;
  BackendStatus s;
  rig.backend->readMeasured(m, s);
  EXPECT_EQ(s.state, BackendState::Ready);
  rig.drives->injectHeartbeatLoss(2, 0.0);
  auto r = moveUntilFault(rig, 1.0, 0.2);
  ASSERT_TRUE(r.faulted);
  EXPECT_EQ(r.status.fault, BackendFault::HeartbeatTimeout);
  // Still silent: the reset is accepted, then the fault comes back, with its reason.
  const Result<> reset = rig.backend->resetFault();
  ASSERT_TRUE(reset) << reset.error();
  EXPECT_FALSE(becomesReady(*rig.backend, 1000, err));
  // Which reason latches first depends on timing (under ASan the drives' own quick stop can
  // be seen before the heartbeat timeout): either way the backend must say why.
  EXPECT_TRUE(err.find("node 2 (L21): heartbeat lost") != std::string::npos ||
              err.find("Quick stop") != std::string::npos)
      << err;
  expectWithinLimits(rig);
  // Once the drive talks again, the next reset works.
  rig.drives->clearFaults();
  std::this_thread::sleep_for(std::chrono::milliseconds(60));
  expectResumesFromMeasured(rig);
}

TEST(CanSafety, FactoryReadsTheDescriptionAndTheCommandLine) {
  const auto m = loadManipulator("sers-6dof");
  auto made = makeCanBackend(*m, "sers-6dof", "virtualcan", "can1");
  ASSERT_TRUE(made.ok()) << made.error();
  auto& b = *made;
  std::string err;
  EXPECT_EQ(b->config().plugin, "virtualcan");
  EXPECT_EQ(b->config().interface, "can1");
  EXPECT_EQ(b->config().axes.size(), 6u);
  EXPECT_EQ(b->name(), "can");
  // Not connected: no feedback, and a reset says why it cannot.
  JointVector measured;
  BackendStatus s;
  EXPECT_FALSE(b->readMeasured(measured, s));
  EXPECT_EQ(s.state, BackendState::Disconnected);
  EXPECT_FALSE(b->resetFault());
}
