// The pieces of the master's safety without a bus: the target guard, feedback acceptance, the
// inward rounding of targets to counts, and the ranges of the hardware.can section.

#include "vgt/can/can_backend.hpp"
#include "vgt/can/can_config.hpp"
#include "vgt/can/canopen.hpp"
#include "vgt/can/feedback_check.hpp"
#include "vgt/can/target_guard.hpp"
#include "vgt/config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

using namespace vgt;
using namespace vgt::can;

namespace {

AxisConfig lengthAxis(double countsPerUnit = 10000.0, int direction = 1, double offset = 0.0) {
  AxisConfig a;
  a.joint = "L11";
  a.jointIndex = 0;
  a.nodeId = 1;
  a.countsPerUnit = countsPerUnit;
  a.direction = direction;
  a.offset = offset;
  a.minPosition = 39.0;
  a.maxPosition = 55.5;
  a.maxVelocity = 8.0;
  return a;
}

// The documented scaling, written out here rather than taken from AxisConfig.
double positionOf(const AxisConfig& a, std::int32_t c) {
  return a.offset + a.direction * static_cast<double>(c) / a.countsPerUnit;
}
std::int32_t nearestCounts(const AxisConfig& a, double p) {
  return static_cast<std::int32_t>(std::lround((p - a.offset) * a.countsPerUnit * a.direction));
}

}  // namespace

TEST(CanTargetCounts, TargetsRoundInwardAtTheLimits) {
  // A count of 0.001 in (the coarsest accepted) with an offset that puts no count on a limit:
  // the nearest count to 39 in is 38.9996 in, below the limit; the target must be 39.0006 in.
  const AxisConfig a = lengthAxis(1000.0, 1, 0.0006);
  EXPECT_LT(positionOf(a, nearestCounts(a, 39.0)), 39.0);
  EXPECT_NEAR(positionOf(a, a.toCounts(39.0)), 39.0006, 1e-9);
  // The same at the upper limit with an offset of 0.0004 in: nearest 55.5004, target 55.4994.
  const AxisConfig b = lengthAxis(1000.0, 1, 0.0004);
  EXPECT_GT(positionOf(b, nearestCounts(b, 55.5)), 55.5);
  EXPECT_NEAR(positionOf(b, b.toCounts(55.5)), 55.4994, 1e-9);
  // And with the encoder counting against the joint.
  const AxisConfig c = lengthAxis(1000.0, -1, 0.0004);
  EXPECT_GE(positionOf(c, c.toCounts(39.0)), 39.0);
  EXPECT_LE(positionOf(c, c.toCounts(55.5)), 55.5);
  // Beyond a limit, NaN and infinities: the innermost count at a limit, never past it.
  const double inf = std::numeric_limits<double>::infinity();
  for (double p : {0.0, 1e300, -1e300, std::nan(""), inf, -inf}) {
    const double t = positionOf(a, a.toCounts(p));
    EXPECT_GE(t, 39.0) << p;
    EXPECT_LE(t, 55.5) << p;
  }
}

TEST(CanTargetCounts, EveryConvertedTargetIsInsideAndWithinOneCountOfTheValue) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> offset(-100.0, 100.0), cpu(1000.0, 50000.0), p(35.0, 60.0);
  for (int i = 0; i < 2000; ++i) {
    const AxisConfig a = lengthAxis(cpu(rng), i % 2 ? 1 : -1, offset(rng));
    const double v = p(rng);
    const double t = positionOf(a, a.toCounts(v));
    ASSERT_GE(t, a.minPosition - 1e-9)
        << "cpu " << a.countsPerUnit << " offset " << a.offset << " value " << v;
    ASSERT_LE(t, a.maxPosition + 1e-9)
        << "cpu " << a.countsPerUnit << " offset " << a.offset << " value " << v;
    const double clamped = std::clamp(v, a.minPosition, a.maxPosition);
    ASSERT_LE(std::abs(t - clamped), 1.0 / a.countsPerUnit + 1e-9);
  }
}

namespace {
// The guard's verdict, with its reason in `why` (empty when admitted).
bool admitted(const Result<>& verdict, std::string& why) {
  why = verdict.error();
  return verdict.ok();
}
}  // namespace

TEST(CanTargetGuard, AdmitsOnlyTargetsInsideTheLimitsAndWithinOneSpeedStep) {
  const std::vector<AxisConfig> axes{lengthAxis()};
  TargetGuard g;
  g.configure(axes, 0.004);
  // 8 in/s * 4 ms = 0.032 in = 320 counts, plus one count.
  EXPECT_EQ(g.maxStep(0), 321);
  std::string why;
  const std::int32_t at45 = nearestCounts(axes[0], 45.0);
  EXPECT_TRUE(admitted(g.rebase(0, at45, false), why)) << why;
  EXPECT_TRUE(admitted(g.admit(0, cw::kEnableOperation, at45 + 321), why)) << why;
  EXPECT_FALSE(admitted(g.admit(0, cw::kEnableOperation, at45 + 321 + 322), why));
  EXPECT_NE(why.find("speed limit"), std::string::npos) << why;
  EXPECT_EQ(g.last(0), at45 + 321);  // a refused target changes nothing
  // Outside the limits: refused, however small the step.
  TargetGuard edge;
  edge.configure(axes, 0.004);
  const std::int32_t atMax = nearestCounts(axes[0], 55.5);
  ASSERT_TRUE(admitted(edge.rebase(0, atMax, false), why));
  EXPECT_FALSE(admitted(edge.admit(0, cw::kEnableOperation, atMax + 1), why));
  EXPECT_NE(why.find("outside the limits"), std::string::npos) << why;
  // Feedback outside the limits is no reference without a recovery permission.
  EXPECT_FALSE(admitted(edge.rebase(0, nearestCounts(axes[0], 60.7), false), why));
}

TEST(CanTargetGuard, ANewReferenceOnlyWhileTheDriveCannotFollow) {
  const std::vector<AxisConfig> axes{lengthAxis()};
  TargetGuard g;
  g.configure(axes, 0.004);
  std::string why;
  const std::int32_t at45 = nearestCounts(axes[0], 45.0), at50 = nearestCounts(axes[0], 50.0);
  ASSERT_TRUE(admitted(g.rebase(0, at45, false), why));
  ASSERT_TRUE(admitted(g.admit(0, cw::kEnableOperation, at45), why));
  EXPECT_FALSE(admitted(g.rebase(0, at50, false), why))
      << "re-based while the drive follows its target";
  ASSERT_TRUE(admitted(g.admit(0, cw::kQuickStop, at45), why));
  EXPECT_TRUE(admitted(g.rebase(0, at50, false), why)) << why;
}

TEST(CanTargetGuard, RecoveryOnlyMovesBackTowardsTheRange) {
  const std::vector<AxisConfig> axes{lengthAxis()};
  TargetGuard g;
  g.configure(axes, 0.004);
  std::string why;
  const std::int32_t out = nearestCounts(axes[0], 60.7);
  ASSERT_TRUE(admitted(g.rebase(0, out, true), why)) << why;
  EXPECT_TRUE(g.recovering(0));
  EXPECT_FALSE(admitted(g.admit(0, cw::kEnableOperation, out + 1), why)) << "moved further out";
  std::int32_t t = out;
  while (positionOf(axes[0], t) > 55.5) {
    t -= 300;
    ASSERT_TRUE(
        admitted(g.admit(0, cw::kEnableOperation, std::max(t, nearestCounts(axes[0], 55.0))), why))
        << why;
    t = g.last(0);
    // Never back out to where it has been.
    EXPECT_FALSE(admitted(g.admit(0, cw::kEnableOperation, t + 1), why) &&
                 positionOf(axes[0], t + 1) > 55.5);
    t = g.last(0);
  }
  EXPECT_FALSE(g.recovering(0));
  EXPECT_FALSE(admitted(g.admit(0, cw::kEnableOperation, nearestCounts(axes[0], 55.5) + 5), why))
      << "left the range again";
}

TEST(CanFeedbackCheck, AcceptsOnlyExactPlausibleConsistentTpdos) {
  const AxisConfig a = lengthAxis();
  FeedbackCheck c;
  c.configure(a, 0.004, 20);
  using T = FeedbackCheck::Time;
  const T t0 = T{} + std::chrono::seconds(10);
  c.restart(t0, 0);
  const auto enabled =
      static_cast<std::uint16_t>(statusBits(DriveState::OperationEnabled) | sw::kVoltageEnabled);
  const std::int32_t p = nearestCounts(a, 45.0);
  EXPECT_NE(c.tpdo(5, enabled, p, t0, 1), "");  // a byte short
  EXPECT_NE(c.tpdo(8, enabled, p, t0, 1), "");  // too long
  EXPECT_EQ(c.tpdo(6, enabled, p, t0, 1), "");
  // 4 ms later: 8 in/s allows 0.032 in plus the jitter allowance of 4 periods (0.128 in).
  const T t1 = t0 + std::chrono::milliseconds(4);
  EXPECT_EQ(c.tpdo(6, enabled, p + 1500, t1, 2), "");
  const std::string jump =
      c.tpdo(6, enabled, p + 1500 + 2000, t1 + std::chrono::milliseconds(4), 3);
  EXPECT_NE(jump.find("jumps"), std::string::npos) << jump;
  // Enabled without voltage, and a fault that clears straight into Operation enabled.
  EXPECT_NE(c.tpdo(6, statusBits(DriveState::OperationEnabled), p + 1500,
                   t1 + std::chrono::milliseconds(8), 4),
            "");
  EXPECT_EQ(
      c.tpdo(6, statusBits(DriveState::Fault), p + 1500, t1 + std::chrono::milliseconds(12), 5),
      "");
  EXPECT_NE(
      c.tpdo(6, enabled, p + 1500, t1 + std::chrono::milliseconds(16), 6).find("cannot become"),
      std::string::npos);
}

TEST(CanFeedbackCheck, TwoAnswersToOneIdAreDetected) {
  const AxisConfig a = lengthAxis();
  FeedbackCheck c;
  c.configure(a, 0.004, 20);
  using T = FeedbackCheck::Time;
  const T t0 = T{} + std::chrono::seconds(10);
  c.restart(t0, 100);
  const auto enabled =
      static_cast<std::uint16_t>(statusBits(DriveState::OperationEnabled) | sw::kVoltageEnabled);
  const std::int32_t p = nearestCounts(a, 45.0);
  // One TPDO per SYNC, with one late and the next on time: fine.
  EXPECT_EQ(c.tpdo(6, enabled, p, t0, 101), "");
  EXPECT_EQ(c.tpdo(6, enabled, p, t0 + std::chrono::milliseconds(8), 103), "");
  EXPECT_EQ(c.tpdo(6, enabled, p, t0 + std::chrono::milliseconds(9), 103), "");
  // Two per SYNC from here on: the surplus shows within a few SYNCs.
  std::string bad;
  for (int k = 0; k < 6 && bad.empty(); ++k) {
    bad = c.tpdo(6, enabled, p, t0 + std::chrono::milliseconds(12 + 4 * k), 104 + k);
    if (bad.empty())
      bad = c.tpdo(6, enabled, p + 1, t0 + std::chrono::milliseconds(12 + 4 * k), 104 + k);
  }
  EXPECT_NE(bad.find("second node"), std::string::npos) << bad;
  // Heartbeats at twice the producer rate.
  FeedbackCheck h;
  h.configure(a, 0.004, 20);
  h.restart(t0, 0);
  std::string hb;
  for (int k = 1; k < 60 && hb.empty(); ++k)
    hb = h.heartbeat(1, 0x05, t0 + std::chrono::milliseconds(10 * k));
  EXPECT_NE(hb.find("second node"), std::string::npos) << hb;
  FeedbackCheck ok;
  ok.configure(a, 0.004, 20);
  ok.restart(t0, 0);
  for (int k = 1; k < 200; ++k)
    ASSERT_EQ(ok.heartbeat(1, 0x05, t0 + std::chrono::milliseconds(20 * k)), "") << k;
  EXPECT_NE(ok.heartbeat(2, 0x05, t0 + std::chrono::seconds(5)), "");
  EXPECT_NE(ok.heartbeat(1, 0x42, t0 + std::chrono::seconds(5)), "");
}

namespace {
std::string withCan(const std::string& canJson) {
  std::string text = builtinConfigText("sers-6dof");
  const auto brace = text.rfind('}');
  return text.substr(0, brace) + ",\n\"hardware\": {\"can\": " + canJson + "}\n}";
}
std::string errorOf(const std::string& section, const std::string& node0 = "") {
  const auto m = loadManipulator("sers-6dof");
  const std::string nodes =
      R"("nodes": [{"joint": "L11", "node_id": 1)" + node0 + R"(}, {"joint": "L21", "node_id": 2},
      {"joint": "L31", "node_id": 3}, {"joint": "L12", "node_id": 4}, {"joint": "L22", "node_id": 5}, {"joint": "L32", "node_id": 6}])";
  try {
    parseCanConfig(withCan("{" + section + nodes + "}"), "test.json", *m);
  } catch (const ConfigError& e) {
    return e.path() + ": " + e.reason();
  }
  return "no error";
}
}  // namespace

TEST(CanConfigRanges, EveryTimingAndWindowValueIsRangeChecked) {
  EXPECT_EQ(errorOf(""), "no error");
  EXPECT_EQ(errorOf("", R"(, "following_error": 1e300)"),
            "/hardware/can/nodes/0/following_error: must be in (0, 10] in, found 1e+300");
  EXPECT_EQ(errorOf("", R"(, "following_error": 0.0001)"),
            "/hardware/can/nodes/0/following_error: is 1 counts; must be in [2, 1e9] counts");
  EXPECT_EQ(errorOf("", R"(, "counts_per_unit": 0.1)"),
            "/hardware/can/nodes/0/counts_per_unit: one count is 10 in, coarser than the 0.001 in "
            "the limits need");
  EXPECT_EQ(errorOf("", R"(, "max_velocity": 1e9)"),
            "/hardware/can/nodes/0/max_velocity: must be in (0, 100] in/s, found 1e+09");
  EXPECT_EQ(errorOf("", R"(, "time_constant_ms": 0)"),
            "/hardware/can/nodes/0/time_constant_ms: must be positive, found 0");
  EXPECT_EQ(errorOf(R"("control_rate_hz": 5, )"),
            "/hardware/can/control_rate_hz: must be at least 10 Hz, found 5");
  EXPECT_EQ(
      errorOf(R"("heartbeat_timeout_ms": 6, "heartbeat_producer_ms": 2, )"),
      "/hardware/can/heartbeat_timeout_ms: must be at least two control periods (8 ms), found 6");
  EXPECT_EQ(errorOf(R"("feedback_missing_cycles": 1000, )"),
            "/hardware/can/feedback_missing_cycles: must be in [1, 100], found 1000");
  EXPECT_EQ(errorOf(R"("following_error_cycles": 0, )"),
            "/hardware/can/following_error_cycles: must be in [1, 100], found 0");
  EXPECT_EQ(errorOf(R"("heartbeat_producer_ms": 5000, )"),
            "/hardware/can/heartbeat_producer_ms: must be in [1, 1000], found 5000");
  EXPECT_EQ(errorOf(R"("heartbeat_timeout_ms": 100000, )"),
            "/hardware/can/heartbeat_timeout_ms: must be in [2, 5000], found 100000");
  EXPECT_EQ(errorOf(R"("sdo_timeout_ms": 0, )"),
            "/hardware/can/sdo_timeout_ms: must be in [1, 5000], found 0");
  EXPECT_EQ(errorOf(R"("enable_timeout_ms": 1, )"),
            "/hardware/can/enable_timeout_ms: must be in [10, 60000], found 1");
}

TEST(CanConfigRanges, ARateOverriddenOutsideTheRangeIsRefusedAtConnect) {
  // The command line may override control_rate_hz after the section was checked.
  const auto m = loadManipulator("sers-6dof");
  for (double rate : {1e6, 5.0, std::nan("")}) {
    CanConfig c = defaultCanConfig(*m);
    c.plugin = "virtualcan";
    c.controlRateHz = rate;
    CanBackend b(c);
    const Result<> connected = b.connect();
    EXPECT_FALSE(connected) << rate;
    EXPECT_NE(connected.error().find("outside [10, 1000] Hz"), std::string::npos)
        << connected.error();
  }
}
