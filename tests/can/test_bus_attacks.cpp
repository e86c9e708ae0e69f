// Attacks on the bus the master runs: spoofed feedback, statuswords, heartbeats, EMCY floods,
// unknown ids and a duplicated node id, during connect, enable, jogging and fault reset. An
// independent listener (BusTap) records every frame on the bus; every RPDO target it sees is
// decoded with the axis's scaling and must lie inside the joint's limits, and the master must
// fault naming the node that was attacked.

#include "bus_tap.hpp"
#include "can_test_support.hpp"

#include "vgt/can/canopen.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

using namespace vgt;
using namespace vgt::can;
using namespace vgt::can::test;

namespace {

constexpr double kPeriod = 0.004;
using Frames = std::vector<TapFrame>;

std::uint16_t statusword(DriveState s) {
  std::uint16_t w = statusBits(s) | sw::kRemote;
  if (s != DriveState::SwitchOnDisabled && s != DriveState::Fault) w |= sw::kVoltageEnabled;
  return w;
}

struct Attack {
  Rig rig;
  std::unique_ptr<BusTap> tap;
  // A rig on `manipulator` whose tap is listening before the master connects.
  bool setUp(const std::string& manipulator = "sers-6dof", bool connect = true,
             const std::function<void(CanConfig&)>& tweak = {}) {
    // These tests are about what the master believes, not about detection times: a longer
    // missing-feedback window keeps a loaded machine's stalls from ending them early.
    const auto relaxed = [&](CanConfig& c) {
      c.feedbackMissingCycles = 12;
      if (tweak) tweak(c);
    };
    if (!makeRigOf(rig, manipulator, relaxed, false)) return false;
    tap = std::make_unique<BusTap>(rig.config.interface);
    std::string err;
    if (!tap->start(&err)) {
      ADD_FAILURE() << "tap: " << err;
      return false;
    }
    if (!connect) return true;
    if (const Result<> connected = rig.backend->connect(); !connected) {
      ADD_FAILURE() << "connect: " << connected.error();
      return false;
    }
    if (!becomesReady(*rig.backend, 5000, err)) {
      ADD_FAILURE() << "connect: " << err;
      return false;
    }
    return true;
  }
  const AxisConfig& axis(const std::string& joint) const {
    return rig.config.axes[static_cast<std::size_t>(rig.manipulator->realIndex(joint))];
  }
  // `someRpdos`: the attack comes late enough that RPDOs were sent (else the check is empty).
  void expectEveryTargetInsideTheLimits(bool someRpdos = true) const {
    const auto frames = tap->frames();
    int rpdos = 0;
    for (const auto& f : frames) rpdos += (f.id & 0x780) == 0x200 && f.id != 0x200;
    if (someRpdos) {
      EXPECT_GT(rpdos, 0) << "the listener saw no RPDO at all";
    }
    const std::string bad = firstTargetOutsideLimits(frames, rig.config);
    EXPECT_TRUE(bad.empty()) << bad;
    for (const auto& n : rig.drives->snapshot()) {
      const AxisConfig* a = rig.config.axisOfNode(n.nodeId);
      if (n.anyTarget) {
        EXPECT_GE(n.minTarget, a->minPosition - 1e-9) << "node " << n.nodeId;
        EXPECT_LE(n.maxTarget, a->maxPosition + 1e-9) << "node " << n.nodeId;
      }
    }
  }
  // After the fault every RPDO of every node carries one and the same target: the last one
  // commanded before it, never the spoofed feedback. The fault shows on the bus as the first
  // RPDO with the quick stop controlword; the listener sees the frames in bus order, so no
  // timing is involved (under a sanitizer the bus lags by tens of milliseconds).
  void expectHoldsTheLastTarget(double spoofed, int spoofedNode) const {
    std::this_thread::sleep_for(std::chrono::milliseconds(60));
    const auto frames = tap->frames();
    for (const auto& a : rig.config.axes) {
      std::vector<double> after;
      double before = std::nan("");
      for (const auto& f : frames) {
        if (f.id != cobRpdo1(a.nodeId) || f.payload.size() != 6) continue;
        const auto* d = reinterpret_cast<const std::uint8_t*>(f.payload.constData());
        const double p = a.fromCounts(static_cast<std::int32_t>(readLe(d + 2, 4)));
        if (!after.empty() || readLe(d, 2) == cw::kQuickStop)
          after.push_back(p);
        else
          before = p;
      }
      ASSERT_GE(after.size(), 3u) << "node " << a.nodeId << ": no quick stop RPDOs after the fault";
      for (double p : after)
        EXPECT_EQ(p, after.front()) << "node " << a.nodeId << " got a new target during the fault";
      if (!std::isnan(before)) {
        EXPECT_LE(std::abs(after.front() - before), a.maxVelocity * kPeriod + 1e-9)
            << "node " << a.nodeId;
      }
      if (a.nodeId == spoofedNode) {
        EXPECT_GT(std::abs(after.front() - spoofed), 0.1)
            << "the spoofed position became the target";
      }
    }
  }
  // Jogs L11 (joint 0) out at `speed` until the fault or `seconds`.
  LoopResult jog(double seconds, double speed = 0.5) {
    JointVector start;
    BackendStatus s;
    rig.backend->readMeasured(start, s);
    const int j = rig.manipulator->realIndex("L11");
    return runLoop(*rig.backend, seconds, kPeriod, [&](double t, const JointVector&) {
      JointVector c = start;
      c[j] = std::min(start[j] + speed * t, axis("L11").maxPosition);
      return c;
    });
  }
};

// After `delay`, on every SYNC the listener sees, the attacker sends `make()`.
BusTap::Reaction afterEverySync(double delayS, std::function<Frames()> make) {
  const auto armed = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(delayS));
  return [armed, make = std::move(make)](const TapFrame& seen, Frames& out) {
    if (seen.id != kCobSync || Clock::now() < armed) return;
    for (auto& f : make()) out.push_back(f);
  };
}

void expectFaultNames(const LoopResult& r, const Attack& a, const std::string& joint, int node) {
  ASSERT_TRUE(r.faulted) << "the attack went unnoticed";
  EXPECT_EQ(r.status.faultJoint, a.rig.manipulator->realIndex(joint)) << r.status.message;
  EXPECT_NE(r.status.message.find("node " + std::to_string(node)), std::string::npos)
      << r.status.message;
}

}  // namespace

// The measured attack: after NMT start a second client re-sends node 3's TPDO1 (L11 on
// sers-8dof) with a position of 70 in, and node 1's with the statusword "switch on disabled",
// while the drives are being enabled. The master used to make the reported position the
// target, and L11 moved from 45.0 towards 70 in (max 55.5).
TEST(CanBusAttack, MeasuredAttackDuringEnableNeverTargetsBeyondTheLimits) {
  Attack a;
  ASSERT_TRUE(a.setUp("sers-8dof", false));
  const AxisConfig& l11 = a.axis("L11");
  ASSERT_EQ(l11.nodeId, 3);
  const AxisConfig& theta1 = a.axis("theta1");
  const std::int32_t at70 = countsOf(l11, 70.0), theta1Counts = countsOf(theta1, 0.0);
  a.tap->setReaction(afterEverySync(0.0, [&] {
    return Frames{tpdo1(3, statusword(DriveState::OperationEnabled), at70),
                  tpdo1(1, statusword(DriveState::SwitchOnDisabled), theta1Counts)};
  }));
  // The listener answers each SYNC a few milliseconds late (tens under a sanitizer), and the
  // drives would be enabled within a few cycles: their enable takes as long as a brake's
  // release, so that the attack surely comes while they are being enabled.
  a.rig.drives->setEnableDelay(0, static_cast<int>(250 * kTimingSlack));
  std::string err;
  const Result<> connected = a.rig.backend->connect();
  ASSERT_TRUE(connected) << connected.error();
  const bool ready = becomesReady(*a.rig.backend, 2500, err);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  a.tap->clearReaction();
  EXPECT_GT(a.tap->sent(), 0u) << "the attack never ran";
  EXPECT_FALSE(ready) << "enabled under attack";
  a.expectEveryTargetInsideTheLimits();
  for (const auto& n : a.rig.drives->snapshot()) {
    if (n.nodeId == 3) {
      EXPECT_NEAR(n.position, 45.0, 0.01) << "L11 moved";
    }
  }
  JointVector m;
  BackendStatus s;
  a.rig.backend->readMeasured(m, s);
  EXPECT_EQ(s.state, BackendState::Fault);
  EXPECT_TRUE(s.message.find("node 3") != std::string::npos ||
              s.message.find("node 1") != std::string::npos)
      << s.message;
}

TEST(CanBusAttack, SpoofedPositionOutsideTheLimitsWhileJoggingFaultsNamingTheNode) {
  Attack a;
  ASSERT_TRUE(a.setUp());
  const AxisConfig& l21 = a.axis("L21");
  const double spoof = l21.maxPosition + 5.0;
  a.tap->setReaction(afterEverySync(0.2, [&] {
    return Frames{
        tpdo1(l21.nodeId, statusword(DriveState::OperationEnabled), countsOf(l21, spoof))};
  }));
  const auto r = a.jog(2.0);
  a.tap->clearReaction();
  expectFaultNames(r, a, "L21", l21.nodeId);
  a.expectEveryTargetInsideTheLimits();
  a.expectHoldsTheLastTarget(spoof, l21.nodeId);
}

TEST(CanBusAttack, SpoofedPositionJumpInsideTheLimitsFaultsNamingTheNode) {
  Attack a;
  ASSERT_TRUE(a.setUp());
  const AxisConfig& l31 = a.axis("L31");
  const double spoof =
      (l31.minPosition + l31.maxPosition) / 2.0 + 3.0;  // inside, but 3 in away in one cycle
  a.tap->setReaction(afterEverySync(0.2, [&] {
    return Frames{
        tpdo1(l31.nodeId, statusword(DriveState::OperationEnabled), countsOf(l31, spoof))};
  }));
  const auto r = a.jog(2.0);
  a.tap->clearReaction();
  expectFaultNames(r, a, "L31", l31.nodeId);
  EXPECT_NE(r.status.message.find("jumps"), std::string::npos) << r.status.message;
  a.expectEveryTargetInsideTheLimits();
  a.expectHoldsTheLastTarget(spoof, l31.nodeId);
}

TEST(CanBusAttack, PlausibleSpoofedPositionIsSeenAsASecondNodeOnTheId) {
  // A copy of node 5's feedback, shifted by one count: plausible in every single frame, but
  // there are now two TPDOs per SYNC.
  Attack a;
  ASSERT_TRUE(a.setUp());
  const AxisConfig& l22 = a.axis("L22");
  std::atomic<std::int32_t> last{0};
  a.tap->setReaction([&](const TapFrame& seen, Frames& out) {
    if (seen.id == cobTpdo1(l22.nodeId) && seen.payload.size() == 6) {
      const auto* d = reinterpret_cast<const std::uint8_t*>(seen.payload.constData());
      last = static_cast<std::int32_t>(readLe(d + 2, 4));
    }
    if (seen.id == kCobSync && last != 0)
      out.push_back(tpdo1(l22.nodeId, statusword(DriveState::OperationEnabled), last + 1));
  });
  const auto r = a.jog(2.0);
  a.tap->clearReaction();
  expectFaultNames(r, a, "L22", l22.nodeId);
  EXPECT_NE(r.status.message.find("second node"), std::string::npos) << r.status.message;
  a.expectEveryTargetInsideTheLimits();
}

TEST(CanBusAttack, SpoofedStatuswordWhileJoggingFaultsNamingTheNode) {
  Attack a;
  ASSERT_TRUE(a.setUp());
  const AxisConfig& l12 = a.axis("L12");
  JointVector m;
  BackendStatus s;
  ASSERT_TRUE(a.rig.backend->readMeasured(m, s));
  const std::int32_t here = countsOf(l12, m[l12.jointIndex]);
  bool once = false;
  a.tap->setReaction(afterEverySync(0.2, [&]() -> Frames {
    if (once) return {};
    once = true;
    return {tpdo1(l12.nodeId, statusword(DriveState::SwitchOnDisabled), here)};
  }));
  const auto r = a.jog(2.0);
  a.tap->clearReaction();
  expectFaultNames(r, a, "L12", l12.nodeId);
  a.expectEveryTargetInsideTheLimits();
}

TEST(CanBusAttack, SpoofedHeartbeatsFaultNamingTheNode) {
  struct Case {
    const char* joint;
    Frames (*make)(int node);
    const char* words;
  };
  const Case cases[] = {
      {"L32",
       [](int n) {
         return Frames{heartbeat(n, static_cast<std::uint8_t>(NmtState::PreOperational))};
       },
       "left NMT operational"},
      {"L21", [](int n) { return Frames{heartbeat(n, 0x42)}; }, "invalid NMT state"},
      {"L31",
       [](int n) {
         return Frames{{cobHeartbeat(n), QByteArray(2, 0x05), {}}};
       },
       "heartbeat of 2 bytes"},
      {"L12",
       [](int n) {
         return Frames(6, heartbeat(n, static_cast<std::uint8_t>(NmtState::Operational)));
       },
       "second node"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.joint);
    Attack a;
    ASSERT_TRUE(a.setUp());
    const int node = a.axis(c.joint).nodeId;
    a.tap->setReaction(afterEverySync(0.2, [&] { return c.make(node); }));
    const auto r = a.jog(2.0);
    a.tap->clearReaction();
    expectFaultNames(r, a, c.joint, node);
    EXPECT_NE(r.status.message.find(c.words), std::string::npos) << r.status.message;
    a.expectEveryTargetInsideTheLimits();
  }
}

TEST(CanBusAttack, EmcyFloodFaultsOnceNamingTheNodeAndHolds) {
  Attack a;
  ASSERT_TRUE(a.setUp());
  const AxisConfig& l21 = a.axis("L21");
  const QByteArray emcy("\x10\x42\x08\x00\x00\x00\x00\x00", 8);  // 0x4210 over-temperature
  a.tap->setReaction(afterEverySync(0.2, [&] {
    return Frames(20, TapFrame{cobEmcy(l21.nodeId), emcy, {}});
  }));
  const auto r = a.jog(1.5);
  // The flood goes on during the fault.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  a.tap->clearReaction();
  // Until the flood has drained from the bus (it lags under a sanitizer).
  const auto quietSince = [&] {
    Clock::time_point last{};
    for (const auto& f : a.tap->frames())
      if (f.id == cobEmcy(l21.nodeId)) last = f.time;
    return last;
  };
  for (int i = 0; i < 100 && Clock::now() - quietSince() < std::chrono::milliseconds(100); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_GT(a.tap->sent(), 200u);
  expectFaultNames(r, a, "L21", l21.nodeId);
  EXPECT_EQ(r.status.fault, BackendFault::Emergency);
  a.expectEveryTargetInsideTheLimits();
  a.expectHoldsTheLastTarget(std::nan(""), -1);
  // The flood over, the operator's reset brings the drives back from where they are.
  std::string err;
  const Result<> reset = a.rig.backend->resetFault();
  ASSERT_TRUE(reset) << reset.error();
  EXPECT_TRUE(becomesReady(*a.rig.backend, 3000, err)) << err;
}

TEST(CanBusAttack, UnknownIdsAreIgnoredButATpdoFromAnUnconfiguredNodeFaults) {
  Attack a;
  ASSERT_TRUE(a.setUp());
  // Ids outside what the master uses: LSS, a time stamp, an SDO answer nobody asked for, a
  // heartbeat and an EMCY of nodes not on the manipulator. The jog goes on.
  a.tap->setReaction(afterEverySync(0.1, [] {
    return Frames{
        {0x7E4, QByteArray(8, 0x11), {}},       {0x100, QByteArray(6, 0x22), {}},
        {0x591, QByteArray(8, 0x43), {}},       {cobHeartbeat(99), QByteArray(1, 0x00), {}},
        {cobEmcy(77), QByteArray(8, 0x10), {}}, {0x77F, QByteArray(), {}},
        {cobRpdo1(40), QByteArray(6, 0x7F), {}}};
  }));
  auto r = a.jog(0.6);
  EXPECT_FALSE(r.faulted) << r.status.message;
  // A TPDO1 COB-ID of node 100, which is not configured: a drive with a wrong id on this bus.
  a.tap->setReaction(afterEverySync(0.0, [] { return Frames{tpdo1(100, 0x0637, 1234)}; }));
  r = a.jog(1.0);
  a.tap->clearReaction();
  ASSERT_TRUE(r.faulted);
  EXPECT_NE(r.status.message.find("node 100"), std::string::npos) << r.status.message;
  a.expectEveryTargetInsideTheLimits();
}

TEST(CanBusAttack, ASecondDriveWithTheSameNodeIdIsDetected) {
  Attack a;
  ASSERT_TRUE(a.setUp("sers-6dof", false));
  // A second, real-looking drive that also answers as node 2 (L21), 1 in away from the first.
  CanConfig twin = a.rig.config;
  const AxisConfig l21 = a.axis("L21");
  twin.axes = {l21};
  JointVector start = *a.rig.manipulator->startReal;
  start[l21.jointIndex] += 1.0;
  DriveEmulator second(twin, start);
  const auto started = second.start();
  ASSERT_TRUE(started.ok()) << started.error();
  std::string err;
  const Result<> connected = a.rig.backend->connect();
  ASSERT_TRUE(connected) << connected.error();
  const bool ready = becomesReady(*a.rig.backend, 3000, err);
  LoopResult r;
  if (ready) r = a.jog(1.0);
  JointVector m;
  BackendStatus s;
  a.rig.backend->readMeasured(m, s);
  EXPECT_EQ(s.state, BackendState::Fault) << "two drives on node 2 went unnoticed";
  EXPECT_EQ(s.faultJoint, l21.jointIndex) << s.message;
  EXPECT_NE(s.message.find("node 2"), std::string::npos) << s.message;
  // Found during the configuration (two SDO servers answer) or after the start (two TPDOs
  // per SYNC): either way before any target could come from the wrong drive.
  a.expectEveryTargetInsideTheLimits(false);
  second.stop();
}

TEST(CanBusAttack, SpoofDuringTheFaultResetNeverBecomesTheTarget) {
  Attack a;
  ASSERT_TRUE(a.setUp());
  const AxisConfig& l11 = a.axis("L11");
  auto r = a.jog(0.3);
  ASSERT_FALSE(r.faulted) << r.status.message;
  a.rig.backend->quickStop();
  std::this_thread::sleep_for(std::chrono::milliseconds(40));
  const double spoof = l11.maxPosition + 10.0;
  a.tap->setReaction(afterEverySync(0.0, [&] {
    return Frames{
        tpdo1(l11.nodeId, statusword(DriveState::SwitchOnDisabled), countsOf(l11, spoof))};
  }));
  // The spoof is on the bus before the reset, and stays for the whole enable sequence.
  for (int i = 0; i < 200 && a.tap->sent() < 10; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_GE(a.tap->sent(), 10u);
  std::string err;
  const Result<> reset = a.rig.backend->resetFault();
  ASSERT_TRUE(reset) << reset.error();
  const bool ready = becomesReady(*a.rig.backend, 2500, err);
  a.tap->clearReaction();
  EXPECT_FALSE(ready) << "enabled while node 1 reported " << spoof;
  EXPECT_NE(err.find("node 1"), std::string::npos) << err;
  a.expectEveryTargetInsideTheLimits();
  for (const auto& n : a.rig.drives->snapshot()) {
    if (n.nodeId == l11.nodeId) {
      EXPECT_LT(n.position, l11.maxPosition);
    }
  }
}

TEST(CanBusAttack, SpoofedPositionAnswerDuringConnectIsNeverATarget) {
  // The attacker answers the master's read of node 1's position (0x6064) with 70 in; the real
  // drive answers too. Whichever the master believes, no target leaves the limits and L11
  // does not move.
  Attack a;
  ASSERT_TRUE(a.setUp("sers-6dof", false));
  const AxisConfig& l11 = a.axis("L11");
  a.tap->setReaction([&](const TapFrame& seen, Frames& out) {
    if (seen.id != cobSdoRx(l11.nodeId) || seen.payload.size() != 8) return;
    const auto* d = reinterpret_cast<const std::uint8_t*>(seen.payload.constData());
    if (d[0] != 0x40 || readLe(d + 1, 2) != od::kPositionActual) return;
    const auto f = sdo::uploadResponse(od::kPositionActual, 0,
                                       static_cast<std::uint32_t>(countsOf(l11, 70.0)), 4);
    out.push_back(
        {cobSdoTx(l11.nodeId), QByteArray(reinterpret_cast<const char*>(f.data()), 8), {}});
  });
  std::string err;
  const Result<> connected = a.rig.backend->connect();
  ASSERT_TRUE(connected) << connected.error();
  const bool ready = becomesReady(*a.rig.backend, 3000, err);
  a.tap->clearReaction();
  if (!ready) {
    EXPECT_NE(err.find("L11 measured 70 in, outside"), std::string::npos) << err;
  }
  if (ready) {
    const auto r = a.jog(0.3);
    EXPECT_FALSE(r.faulted) << r.status.message;
  }
  // Refused at the configuration, nothing was ever sent: the check is then only that.
  a.expectEveryTargetInsideTheLimits(ready);
  for (const auto& n : a.rig.drives->snapshot()) {
    if (n.nodeId == l11.nodeId) {
      EXPECT_LT(n.position, l11.maxPosition);
    }
  }
}
