// The recovery permission end to end in virtual time (docs/safety.md, "Recovery"): a drive
// that stands outside its limits faults at connect; with the permission it can be enabled and
// jogged back toward its range, and nothing else moves. Every command that leaves the runtime
// is checked against an independent statement of the invariant as it holds during a recovery.
#include "test_backends.hpp"

#include "vgt/config.hpp"
#include "vgt/runtime/resolved_rate_law.hpp"
#include "vgt/runtime/runtime.hpp"
#include "vgt/runtime/safety_supervisor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

using namespace vgt;
using vgt::test::CorruptingBackend;

namespace {

constexpr int kL11 = 2, kL22 = 6;
constexpr double kStart = 60.7;  // in; L11's limits are [39, 55.5]

// The invariant during a recovery, stated on its own: every joint finite; inside [min, max],
// or, for the recovering joint, outside on the same side as the previous command and no
// further out than it; and no step larger than the speed limit times the period (+1e-9).
std::string recoveryViolation(const Manipulator& m, const RuntimeConfig& c, const JointVector& cmd,
                              const JointVector& prev, int recovering) {
  for (int j = 0; j < m.realDof(); ++j) {
    const std::string name = m.realNames()[static_cast<std::size_t>(j)];
    const double v = cmd[j], p = prev[j], lo = m.realMin()[j], hi = m.realMax()[j];
    if (!std::isfinite(v)) return name + " not finite";
    const bool inside = v >= lo && v <= hi;
    const bool inward =
        j == recovering && ((v > hi && p > hi && v <= p) || (v < lo && p < lo && v >= p));
    if (!inside && !inward)
      return name + " = " + std::to_string(v) + " outside, previous " + std::to_string(p);
    const double rate = m.realIsAngle(j) ? c.maxRealAngleRate : c.maxRealLengthRate;
    if (std::abs(v - p) > rate * c.period + 1e-9)
      return name + " jumps from " + std::to_string(p) + " to " + std::to_string(v);
  }
  return {};
}

// A backend that forwards to the simulation but keeps Backend's own permitRecovery (refuses).
class NoRecoveryBackend final : public Backend {
 public:
  explicit NoRecoveryBackend(SimBackend& sim) : sim_(sim) {}
  std::string name() const override { return "plain"; }
  Result<> connect() override { return sim_.connect(); }
  void disconnect() override { sim_.disconnect(); }
  bool readMeasured(JointVector& l, BackendStatus& s) override { return sim_.readMeasured(l, s); }
  void writeCommand(const JointVector& c) override { sim_.writeCommand(c); }
  void quickStop() override { sim_.quickStop(); }
  Result<> resetFault() override { return sim_.resetFault(); }

 private:
  SimBackend& sim_;
};

class Recovery : public ::testing::Test {
 protected:
  void build(double l11 = kStart, bool plainBackend = false) {
    runtime.reset();
    manipulator = loadManipulator("sers-8dof");
    clock = std::make_unique<VirtualClock>();
    SimBackendOptions o;
    JointVector start = *manipulator->startReal;
    start[kL11] = l11;
    o.start = start;
    sim = std::make_unique<SimBackend>(*manipulator, *clock, o);
    backend = std::make_unique<CorruptingBackend>(*sim);
    plain = std::make_unique<NoRecoveryBackend>(*sim);
    law = std::make_unique<ResolvedRateLaw>(*manipulator);
    runtime = std::make_unique<Runtime>(
        *manipulator, plainBackend ? static_cast<Backend&>(*plain) : *backend, *law, *clock);
    backend->onWrite = [this](const JointVector& cmd) {
      ++writes;
      if (writes == 1) {
        // The first command after enable is the measured position itself.
        for (int j = 0; j < manipulator->realDof(); ++j)
          if (std::abs(cmd[j] - backend->lastRead[j]) > 1e-12)
            violations.push_back("first command is not the measurement");
      } else {
        const std::string v =
            recoveryViolation(*manipulator, runtime->config(), cmd, previous, kL11);
        if (!v.empty()) violations.push_back(v);
      }
      previous = cmd;
    };
    const Result<> connected = runtime->connect();
    ASSERT_TRUE(connected) << connected.error();
  }
  void SetUp() override { build(); }
  void step(int n = 1) { runtime->step(n); }
  Mode mode() const { return runtime->snapshot().mode; }
  std::string faultText() const { return runtime->snapshot().faultText; }
  bool sawEvent(EventKind kind, const std::string& text) {
    runtime->pollEvents(all);
    for (const auto& e : all)
      if (e.kind == kind && std::string(e.message()).find(text) != std::string::npos) return true;
    return false;
  }
  int countEvents(const std::string& text) {
    runtime->pollEvents(all);
    int n = 0;
    for (const auto& e : all) n += std::string(e.message()).find(text) != std::string::npos;
    return n;
  }
  void jogL11(int cycles, double rate) {
    for (int i = 0; i < cycles; ++i) {
      if (i % 10 == 0) runtime->jogReal(kL11, rate);
      step();
    }
  }
  // Fault at connect, the permission, reset, enable: Enabled with L11 where it stands.
  void permitAndEnable() {
    step(3);
    ASSERT_EQ(mode(), Mode::Fault);
    runtime->permitRecovery(kL11);
    step();
    ASSERT_EQ(runtime->snapshot().recoveryJoint, kL11);
    runtime->resetFault();
    step(2);
    ASSERT_EQ(mode(), Mode::Disabled);
    ASSERT_TRUE(runtime->snapshot().connected);
    runtime->enable();
    step();
    ASSERT_EQ(mode(), Mode::Enabled);
  }
  double commandedL11() const { return runtime->snapshot().realCommanded[kL11]; }

  std::unique_ptr<Manipulator> manipulator;
  std::unique_ptr<VirtualClock> clock;
  std::unique_ptr<SimBackend> sim;
  std::unique_ptr<CorruptingBackend> backend;
  std::unique_ptr<NoRecoveryBackend> plain;
  std::unique_ptr<ResolvedRateLaw> law;
  std::unique_ptr<Runtime> runtime;
  std::vector<Event> all;
  std::vector<std::string> violations;
  JointVector previous;
  int writes = 0;
};

TEST_F(Recovery, AJointOutsideItsLimitsIsJoggedBackAndNothingElseMoves) {
  step(3);
  EXPECT_EQ(mode(), Mode::Fault);
  EXPECT_NE(faultText().find("L11 measured 60.700 in, outside [39.000, 55.500]"), std::string::npos)
      << faultText();
  EXPECT_EQ(runtime->snapshot().recoveryJoint, -1);
  runtime->resetFault();
  step();
  runtime->enable();
  step(5);
  EXPECT_NE(mode(), Mode::Enabled);
  EXPECT_TRUE(
      sawEvent(EventKind::Refused, "reset refused: measurement refused: L11 measured 60.700"));
  EXPECT_EQ(writes, 0);

  runtime->permitRecovery(kL11);
  step();
  EXPECT_TRUE(sawEvent(EventKind::Fault,
                       "recovery permitted: L11 may move only toward its limits [39.000, 55.500]"));
  EXPECT_EQ(runtime->snapshot().recoveryJoint, kL11);
  runtime->resetFault();
  step(2);
  ASSERT_EQ(mode(), Mode::Disabled);
  runtime->enable();
  step();
  ASSERT_EQ(mode(), Mode::Enabled) << faultText();
  EXPECT_NEAR(commandedL11(), kStart, 1e-9);  // no step to the limit

  // Inward: L11 comes down, at the recovery rate.
  jogL11(250, -1.0);
  EXPECT_EQ(mode(), Mode::Jogging);
  const double cmdAfterIn = commandedL11();
  EXPECT_LT(cmdAfterIn, kStart - 0.4);
  EXPECT_GE(cmdAfterIn,
            kStart - runtime->config().recoveryLengthRate * 250 * runtime->config().period - 1e-9);
  EXPECT_LT(sim->truePositions()[kL11], kStart - 0.3);
  // The law does not step a recovery: the singularity readout has nothing (NaN, shown as a
  // dash), not a false 0 that reads as singular.
  EXPECT_TRUE(std::isnan(runtime->snapshot().sigmaMin)) << runtime->snapshot().sigmaMin;

  // Away from the range: refused, and L11 is never commanded outward.
  runtime->jogReal(kL11, +1.0);
  step();
  jogL11(100, +1.0);
  EXPECT_TRUE(sawEvent(EventKind::Refused, "recovery: only L11 toward its range"));
  EXPECT_EQ(countEvents("recovery: only L11 toward its range"), 1);  // once per press
  EXPECT_NE(mode(), Mode::Jogging);
  EXPECT_LE(commandedL11(), cmdAfterIn);

  // Any other motion: refused, the commands hold.
  runtime->stopMotion();
  step();
  const JointVector held = runtime->snapshot().realCommanded;
  for (int i = 0; i < 50; ++i) {
    if (i % 10 == 0) runtime->jogCartesian((Twist() << 0, 0, 1.0, 0, 0, 0).finished(), {});
    step();
  }
  EXPECT_EQ(countEvents("recovery: only L11 toward its range"), 2);
  runtime->stopMotion();
  step();
  runtime->jogReal(kL22, 0.5);
  step(5);
  EXPECT_EQ(countEvents("recovery: only L11 toward its range"), 3);
  MoveTarget t;
  t.kind = MoveTarget::Kind::Virtual;
  t.joints = runtime->snapshot().phi;
  t.speed = 0.5;
  runtime->moveTo(t);
  step(5);
  EXPECT_EQ(countEvents("recovery: only L11 toward its range"), 4);
  EXPECT_EQ(mode(), Mode::Enabled);
  EXPECT_TRUE((runtime->snapshot().realCommanded - held).isZero(0.0));

  // In until the recovery ends by itself.
  runtime->stopMotion();
  step();
  int cycles = 0;
  for (; cycles < 6000 && runtime->snapshot().recoveryJoint >= 0; ++cycles) {
    if (cycles % 10 == 0) runtime->jogReal(kL11, -1.0);
    step();
  }
  ASSERT_EQ(runtime->snapshot().recoveryJoint, -1) << "recovery did not end";
  EXPECT_TRUE(sawEvent(EventKind::Fault, "L11 back inside its limits: recovery ended"));
  EXPECT_LE(sim->truePositions()[kL11], manipulator->realMax()[kL11]);
  EXPECT_LE(commandedL11(), manipulator->realMax()[kL11]);

  // Normal operation: a Cartesian jog moves {P}.
  runtime->stopMotion();
  step(50);
  const Pose before = runtime->snapshot().pose;
  for (int i = 0; i < 100; ++i) {
    if (i % 10 == 0) runtime->jogCartesian((Twist() << 0, 0, -1.0, 0, 0, 0).finished(), {});
    step();
  }
  EXPECT_EQ(mode(), Mode::Jogging) << faultText();
  EXPECT_GT((runtime->snapshot().pose.translation() - before.translation()).norm(), 0.1);

  EXPECT_GT(writes, 2000);
  EXPECT_TRUE(violations.empty()) << violations.size()
                                  << " violations, first: " << violations.front();
  EXPECT_EQ(sim->refusedCommands(), 0);
  EXPECT_NE(mode(), Mode::Fault) << faultText();
}

TEST_F(Recovery, AJointBelowItsMinimumIsJoggedUp) {
  build(36.0);
  step(3);
  ASSERT_EQ(mode(), Mode::Fault);
  runtime->permitRecovery(kL11);
  step();
  runtime->resetFault();
  step(2);
  runtime->enable();
  step();
  ASSERT_EQ(mode(), Mode::Enabled) << faultText();
  jogL11(100, -1.0);  // away: refused
  EXPECT_NEAR(commandedL11(), 36.0, 1e-9);
  EXPECT_TRUE(sawEvent(EventKind::Refused, "recovery: only L11 toward its range"));
  runtime->stopMotion();
  step();
  jogL11(200, +1.0);
  EXPECT_GT(commandedL11(), 36.3);
  EXPECT_TRUE(violations.empty()) << violations.front();
}

TEST_F(Recovery, TheGrantIsRefusedInsideTheLimitsWhileEnabledAndForNoSuchJoint) {
  build(50.0);  // inside [39, 55.5]
  for (int i = 0; i < 10 && !runtime->snapshot().connected; ++i) step();
  ASSERT_EQ(mode(), Mode::Disabled);
  runtime->permitRecovery(kL11);
  step();
  EXPECT_TRUE(
      sawEvent(EventKind::Refused,
               "recovery refused: L11 measured 50.000 in is inside its limits [39.000, 55.500]"));
  runtime->enable();
  step();
  ASSERT_EQ(mode(), Mode::Enabled);
  runtime->permitRecovery(kL11);
  step();
  EXPECT_TRUE(
      sawEvent(EventKind::Refused, "recovery refused in mode Enabled: only in Fault or Disabled"));
  EXPECT_EQ(runtime->snapshot().recoveryJoint, -1);

  build();
  step(3);
  ASSERT_EQ(mode(), Mode::Fault);
  runtime->permitRecovery(99);
  runtime->permitRecovery(-1);
  step();
  EXPECT_TRUE(sawEvent(EventKind::Refused, "recovery refused: there is no real joint 99 (0 to 7)"));
  EXPECT_TRUE(sawEvent(EventKind::Refused, "recovery refused: there is no real joint -1 (0 to 7)"));
  EXPECT_EQ(runtime->snapshot().recoveryJoint, -1);
  // A joint of the same manipulator that is inside: refused, the one outside is not it.
  runtime->permitRecovery(kL22);
  step();
  EXPECT_TRUE(sawEvent(EventKind::Refused, "recovery refused: L22 measured"));
  EXPECT_EQ(runtime->snapshot().recoveryJoint, -1);
  runtime->resetFault();
  step();
  EXPECT_EQ(mode(), Mode::Fault);
}

TEST_F(Recovery, AReadingBeyondTheMarginOrABackendWithoutThePermissionIsRefused) {
  build(55.5 + 12.5);  // beyond the 12 in recovery margin
  step(3);
  ASSERT_EQ(mode(), Mode::Fault);
  runtime->permitRecovery(kL11);
  step();
  EXPECT_TRUE(sawEvent(EventKind::Refused,
                       "recovery refused: L11 measured 68.000 in is more than 12.000 outside"));
  EXPECT_EQ(runtime->snapshot().recoveryJoint, -1);

  build(kStart, true);
  step(3);
  ASSERT_EQ(mode(), Mode::Fault);
  runtime->permitRecovery(kL11);
  step();
  EXPECT_TRUE(
      sawEvent(EventKind::Refused,
               "recovery refused by the plain backend: this backend has no recovery permission"));
  EXPECT_EQ(runtime->snapshot().recoveryJoint, -1);
  runtime->resetFault();
  runtime->enable();
  step(5);
  EXPECT_EQ(mode(), Mode::Fault);
}

TEST_F(Recovery, AReadingBeyondTheMarginDuringARecoveryFaults) {
  permitAndEnable();
  jogL11(50, -1.0);
  ASSERT_EQ(mode(), Mode::Jogging);
  backend->corrupt = [](JointVector& l) { l[kL11] = 55.5 + 12.1; };
  const int sent = writes;
  step();
  EXPECT_EQ(mode(), Mode::Fault);
  EXPECT_NE(faultText().find("L11 measured 67.600 in, outside [39.000, 55.500] by more than 12.000 "
                             "(the recovery margin)"),
            std::string::npos)
      << faultText();
  EXPECT_EQ(writes, sent);
}

TEST_F(Recovery, ADriveThatDriftsOutwardDuringARecoveryIsAFollowingError) {
  // The measurement check accepts L11 outside its limits, but not a drive that does not follow.
  permitAndEnable();
  backend->corrupt = [](JointVector& l) { l[kL11] = kStart + 0.3; };
  jogL11(60, -1.0);
  EXPECT_EQ(mode(), Mode::Fault);
  EXPECT_EQ(runtime->snapshot().fault, FaultKind::FollowingError) << faultText();
  EXPECT_TRUE(violations.empty()) << violations.front();
}

// ---- the command guard on its own -------------------------------------------------------------

TEST(RecoveryGuard, ACommandOutsideTheLimitsPassesOnlyForTheRecoveringJointAndOnlyInward) {
  const auto m = loadManipulator("sers-8dof");
  VirtualClock clock;
  SimBackendOptions o;
  JointVector start = *m->startReal;
  start[kL11] = kStart;
  o.start = start;
  SimBackend sim(*m, clock, o);
  CorruptingBackend backend(sim);
  RuntimeConfig config;
  SafetySupervisor guard(*m, backend, config);
  SafetyFinding f;
  const double step = guard.maxStep(kL11);

  guard.arm(start);
  JointVector cmd = start;
  EXPECT_FALSE(guard.send(cmd, f)) << "outside its limits without a recovery";
  EXPECT_NE(std::string(f.text).find("outside its limits"), std::string::npos) << f.text;

  guard.beginRecovery(kL11);
  EXPECT_TRUE(guard.send(cmd, f)) << f.text;  // where it stands
  cmd[kL11] -= step / 2;
  EXPECT_TRUE(guard.send(cmd, f)) << f.text;  // inward
  cmd[kL11] += step / 4;
  EXPECT_FALSE(guard.send(cmd, f)) << "outward";
  EXPECT_NE(std::string(f.text).find("L11 = 60.6880 in moves away from its limits"),
            std::string::npos)
      << f.text;
  cmd[kL11] = guard.lastSent()[kL11] - 2 * step;
  EXPECT_FALSE(guard.send(cmd, f)) << "inward, but a jump";
  cmd[kL11] = guard.lastSent()[kL11];
  cmd[kL22] = m->realMax()[kL22] + 0.001;
  EXPECT_FALSE(guard.send(cmd, f)) << "another joint outside";
  EXPECT_EQ(f.joint, kL22);
  cmd[kL22] = start[kL22];

  // From below the range: only upward.
  JointVector low = start;
  low[kL11] = 36.0;
  guard.arm(low);
  cmd = low;
  cmd[kL11] -= step / 2;
  EXPECT_FALSE(guard.send(cmd, f)) << "further below";
  cmd[kL11] = 36.0 + step / 2;
  EXPECT_TRUE(guard.send(cmd, f)) << f.text;

  guard.endRecovery();
  cmd[kL11] += step / 2;
  EXPECT_FALSE(guard.send(cmd, f)) << "after the recovery, the limits again";
  EXPECT_EQ(backend.writes, 3U);
}

TEST(RecoveryGuard, TheMeasurementCheckWidensOnlyTheRecoveringJoint) {
  const auto m = loadManipulator("sers-8dof");
  VirtualClock clock;
  SimBackend sim(*m, clock);
  RuntimeConfig config;
  SafetySupervisor guard(*m, sim, config);
  SafetyFinding f;
  JointVector l = *m->startReal;
  l[kL11] = kStart;
  EXPECT_FALSE(guard.checkMeasurement(l, f));
  guard.beginRecovery(kL11);
  EXPECT_TRUE(guard.checkMeasurement(l, f)) << f.text;
  l[kL22] = m->realMax()[kL22] + 1.0;
  EXPECT_FALSE(guard.checkMeasurement(l, f));
  EXPECT_EQ(f.joint, kL22);
  l[kL22] = (*m->startReal)[kL22];
  l[kL11] = m->realMax()[kL11] + config.recoveryMarginLength + 0.01;
  EXPECT_FALSE(guard.checkMeasurement(l, f));
  l[kL11] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(guard.checkMeasurement(l, f));
}

}  // namespace
