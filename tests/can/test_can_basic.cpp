// The CANopen master against the emulated drives over virtualcan: SDO, the CiA 402 enable
// sequence, and cyclic synchronous position through SYNC and PDOs.

#include "can_test_support.hpp"

#include <gtest/gtest.h>

using namespace vgt;
using namespace vgt::can;
using namespace vgt::can::test;

TEST(CanSdo, ExpeditedRoundTripAndAbortCodes) {
  Rig rig;
  ASSERT_TRUE(makeRig(rig));
  auto& b = *rig.backend;
  // Device type: a CiA 402 servo drive.
  auto r = b.sdoUpload(1, od::kDeviceType, 0);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.value, od::kDeviceTypeServo402);
  // Write and read back a 32-bit parameter.
  r = b.sdoDownload(2, od::kFollowingErrorWindow, 0, 12345, 4);
  ASSERT_TRUE(r.ok) << r.error;
  r = b.sdoUpload(2, od::kFollowingErrorWindow, 0);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.value, 12345u);
  // What the master wrote during configuration: mode 8 and the TPDO mapping.
  r = b.sdoUpload(3, od::kModesOfOperation, 0);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(static_cast<std::int8_t>(r.value), 8);
  r = b.sdoUpload(3, od::kTpdo1Map, 2);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.value, 0x60640020u);
  // Abort codes: read-only object, missing object, missing sub-index, wrong length, bad mode.
  r = b.sdoDownload(1, od::kPositionActual, 0, 7, 4);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.abortCode, sdo::kAbortReadOnly);
  r = b.sdoUpload(1, 0x2345, 0);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.abortCode, sdo::kAbortNoObject);
  r = b.sdoUpload(1, od::kInterpolationPeriod, 9);
  EXPECT_EQ(r.abortCode, sdo::kAbortNoSubindex);
  r = b.sdoDownload(1, od::kFollowingErrorWindow, 0, 7, 2);
  EXPECT_EQ(r.abortCode, sdo::kAbortLength);
  r = b.sdoDownload(1, od::kTpdo1Map, 0, 9, 1);
  EXPECT_EQ(r.abortCode, sdo::kAbortValueRange);
  // The target, the controlword, the mode and the RPDO mapping are the master's guarded path
  // alone: a diagnostics write is refused before it reaches the bus, and the drive keeps its
  // target.
  const auto before = rig.drives->snapshot()[0].target;
  for (const auto index : {od::kTargetPosition, od::kControlword, od::kModesOfOperation,
                           od::kRpdo1Map, od::kRpdo1Comm}) {
    r = b.sdoDownload(1, index, 0, 7,
                      index == od::kModesOfOperation ? 1
                      : index == od::kControlword    ? 2
                                                     : 4);
    EXPECT_FALSE(r.ok) << hex(index, 4);
    EXPECT_EQ(r.abortCode, sdo::kAbortDeviceState) << hex(index, 4);
  }
  EXPECT_EQ(rig.drives->snapshot()[0].target, before);
  // A node that is not on the bus: the client times out with 0x05040000.
  const auto t0 = Clock::now();
  r = b.sdoUpload(99, od::kDeviceType, 0);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.abortCode, sdo::kAbortTimeout);
  EXPECT_GE(ms(Clock::now() - t0), rig.config.sdoTimeoutMs - 1.0);
  EXPECT_NE(r.error.find("timed out"), std::string::npos) << r.error;
}

TEST(CanCia402, EveryDriveReachesOperationEnabledWithoutAJump) {
  Rig rig;
  ASSERT_TRUE(makeRig(rig));
  const auto snap = rig.drives->snapshot();
  ASSERT_EQ(snap.size(), 6u);
  for (const auto& n : snap) {
    EXPECT_EQ(n.state, DriveState::OperationEnabled) << "node " << n.nodeId;
    EXPECT_EQ(n.nmt, NmtState::Operational) << "node " << n.nodeId;
    EXPECT_EQ(n.mode, od::kModeCyclicSyncPosition);
    EXPECT_EQ(n.enables, 1u);
    EXPECT_LE(n.maxEnableJump, 1e-9) << "node " << n.nodeId << " was enabled with target != actual";
  }
  JointVector measured;
  BackendStatus s;
  ASSERT_TRUE(rig.backend->readMeasured(measured, s));
  EXPECT_EQ(s.state, BackendState::Ready);
  EXPECT_TRUE(measured.isApprox(*rig.manipulator->startReal, 1e-4)) << measured.transpose();
}

// A drive that takes time to enable (its brake releases first) holds in Switched on, and the
// master waits for it, within its enable timeout, without a fault.
TEST(CanCia402, ADriveSlowToEnableIsWaitedFor) {
  Rig rig;
  ASSERT_TRUE(makeRig(rig, {}, false));
  const int delayMs = 300;
  rig.drives->setEnableDelay(3, delayMs);
  ASSERT_TRUE(rig.backend->connect());
  bool sawSwitchedOn = false;
  Clock::time_point othersEnabled{};
  const auto until = Clock::now() + std::chrono::seconds(5);
  JointVector m;
  BackendStatus s;
  while (Clock::now() < until) {
    rig.backend->readMeasured(m, s);
    if (s.state == BackendState::Ready || s.state == BackendState::Fault) break;
    bool others = true;
    for (const auto& n : rig.drives->snapshot()) {
      if (n.nodeId == 3) {
        sawSwitchedOn = sawSwitchedOn || n.state == DriveState::SwitchedOn;
      } else {
        others = others && n.state == DriveState::OperationEnabled;
      }
    }
    if (others && othersEnabled == Clock::time_point{}) othersEnabled = Clock::now();
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_EQ(s.state, BackendState::Ready) << s.message;
  const auto ready = Clock::now();
  EXPECT_TRUE(sawSwitchedOn) << "node 3 never waited in Switched on";
  ASSERT_NE(othersEnabled, Clock::time_point{});
  // Node 3 was asked together with the others and came the delay later.
  EXPECT_GE(ms(ready - othersEnabled), delayMs - 2 * 1000.0 / rig.config.controlRateHz);
  for (const auto& n : rig.drives->snapshot()) {
    EXPECT_EQ(n.state, DriveState::OperationEnabled) << "node " << n.nodeId;
    EXPECT_EQ(n.enables, 1u) << "node " << n.nodeId;
  }
}

TEST(CanCsp, TracksARampThroughSyncAndPdos) {
  Rig rig;
  ASSERT_TRUE(makeRig(rig));
  JointVector start;
  BackendStatus s;
  ASSERT_TRUE(rig.backend->readMeasured(start, s));
  // L11 out by 1 in/s for 1 s, L32 in by 0.5 in/s; the rest hold.
  const auto plan = [&](double t) {
    JointVector c = start;
    c[0] += 1.0 * std::min(t, 1.0);
    c[5] -= 0.5 * std::min(t, 1.0);
    return c;
  };
  double worst = 0.0;
  const auto r = runLoop(*rig.backend, 1.5, 0.004, [&](double t, const JointVector& m) {
    if (t > 0.1 && t < 1.0) worst = std::max(worst, (plan(t) - m).cwiseAbs().maxCoeff());
    return plan(t);
  });
  ASSERT_FALSE(r.faulted) << r.status.message;
  // While moving: lag of the servo (20 ms) plus the SYNC/PDO pipeline (a few periods).
  EXPECT_LT(worst, 0.1 * kTimingSlack);
  EXPECT_GT(worst, 0.0);
  // At rest: within one encoder count of the final command.
  EXPECT_NEAR(r.lastMeasured[0], start[0] + 1.0, 2e-4);
  EXPECT_NEAR(r.lastMeasured[5], start[5] - 0.5, 2e-4);
  EXPECT_NEAR(r.lastMeasured[2], start[2], 2e-4);
  const auto st = rig.backend->stats();
  EXPECT_GT(st.syncs, 300u);
  EXPECT_GE(st.tpdos, 6 * 300u);
}

TEST(CanCia402, AMissingDriveFailsTheConfigurationAndSaysWhich) {
  Rig rig;
  ASSERT_TRUE(makeRig(rig, {}, false));
  CanConfig wrong = rig.config;
  wrong.axes[5].nodeId = 42;  // the drive of L32 is not on the bus under that id
  CanBackend b(wrong);
  std::string err;
  const Result<> connected = b.connect();
  ASSERT_TRUE(connected) << connected.error();
  EXPECT_FALSE(becomesReady(b, 3000, err));
  EXPECT_NE(err.find("node 42 (L32): configuration failed"), std::string::npos) << err;
  EXPECT_NE(err.find("no answer"), std::string::npos) << err;
  // Nothing was enabled: the other drives wait, untouched, in Switch on disabled.
  for (const auto& n : rig.drives->snapshot())
    EXPECT_NE(n.state, DriveState::OperationEnabled) << "node " << n.nodeId;
}
