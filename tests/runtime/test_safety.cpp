// The safety supervisor in the runtime, one behaviour at a time (docs/safety.md, "Runtime"):
// measurements, enable, E-stop latching, the mailbox, overruns, refused inputs, the command
// guard and the obstacle cap. Virtual time, the product's law (ResolvedRateLaw).
#include "test_backends.hpp"

#include "vgt/config.hpp"
#include "vgt/runtime/resolved_rate_law.hpp"
#include "vgt/runtime/runtime.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

using namespace vgt;
using vgt::test::CorruptingBackend;

namespace {

constexpr int kL11 = 2, kL22 = 6;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A law that passes through to another and can be told to misbehave.
class FaultyLaw final : public ControlLaw {
 public:
  explicit FaultyLaw(ControlLaw& inner) : inner_(inner) {}
  const char* name() const override { return "faulty"; }
  void reset(const JointVector& phi) override { inner_.reset(phi); }
  ControlResult step(const ControlCommand& c, double dt, JointVector& phi,
                     JointVector& real) override {
    const ControlResult r = inner_.step(c, dt, phi, real);
    if (tamper) tamper(real);
    if (sleepUs > 0) {
      const auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(sleepUs);
      while (std::chrono::steady_clock::now() < until) {
      }
    }
    return r;
  }
  std::function<void(JointVector&)> tamper;
  int sleepUs = 0;

 private:
  ControlLaw& inner_;
};

class Safety : public ::testing::Test {
 protected:
  void build(SimBackendOptions o = {}, RuntimeConfig c = {}) {
    runtime.reset();
    manipulator = loadManipulator("sers-8dof");
    clock = std::make_unique<VirtualClock>();
    sim = std::make_unique<SimBackend>(*manipulator, *clock, o);
    backend = std::make_unique<CorruptingBackend>(*sim);
    inner = std::make_unique<ResolvedRateLaw>(*manipulator);
    law = std::make_unique<FaultyLaw>(*inner);
    runtime = std::make_unique<Runtime>(*manipulator, *backend, *law, *clock, c);
    const Result<> connected = runtime->connect();
    ASSERT_TRUE(connected) << connected.error();
  }
  void SetUp() override { build(); }
  void step(int n = 1) { runtime->step(n); }
  void connectAndEnable() {
    for (int i = 0; i < 10 && !runtime->snapshot().connected; ++i) step();
    ASSERT_TRUE(runtime->snapshot().connected);
    runtime->enable();
    step();
    ASSERT_EQ(mode(), Mode::Enabled);
  }
  Mode mode() const { return runtime->snapshot().mode; }
  std::string faultText() const { return runtime->snapshot().faultText; }
  bool sawEvent(EventKind kind, const std::string& text) {
    runtime->pollEvents(all);
    for (const auto& e : all)
      if (e.kind == kind && std::string(e.message()).find(text) != std::string::npos) return true;
    return false;
  }
  void jogFor(int cycles, int joint = kL11, double rate = 1.0) {
    for (int i = 0; i < cycles; ++i) {
      if (i % 10 == 0) runtime->jogReal(joint, rate);
      step();
    }
  }

  std::unique_ptr<Manipulator> manipulator;
  std::unique_ptr<VirtualClock> clock;
  std::unique_ptr<SimBackend> sim;
  std::unique_ptr<CorruptingBackend> backend;
  std::unique_ptr<ResolvedRateLaw> inner;
  std::unique_ptr<FaultyLaw> law;
  std::unique_ptr<Runtime> runtime;
  std::vector<Event> all;
};

// ---- measurements ----------------------------------------------------------------------------

TEST_F(Safety, ANaNMeasurementWhileJoggingFaultsAtOnceNamingTheJoint) {
  connectAndEnable();
  jogFor(50, kL22);
  ASSERT_EQ(mode(), Mode::Jogging);
  backend->corrupt = [](JointVector& l) { l[kL22] = kNaN; };
  const std::uint64_t sent = backend->writes;
  step();
  EXPECT_EQ(mode(), Mode::Fault);
  EXPECT_EQ(runtime->snapshot().fault, FaultKind::Measurement);
  EXPECT_NE(faultText().find("L22 measured nan"), std::string::npos) << faultText();
  EXPECT_EQ(backend->writes, sent);  // not even this cycle's command
  // Jogging on is refused, nothing is sent.
  jogFor(200, kL22);
  EXPECT_EQ(backend->writes, sent);
  EXPECT_GT(backend->quickStops, 0U);
}

TEST_F(Safety, AMeasurementOutsideTheLimitsAtConnectIsAFaultNotACommand) {
  // The drive reads 60 in on L11 (max 55.5): neither connect nor enable may make that a
  // 4.5 in step to the limit.
  SimBackendOptions o;
  JointVector start = *loadManipulator("sers-8dof")->startReal;
  start[kL11] = 60.0;
  o.start = start;
  build(o);
  step(3);
  EXPECT_EQ(mode(), Mode::Fault);
  EXPECT_EQ(runtime->snapshot().fault, FaultKind::Measurement);
  EXPECT_NE(faultText().find("L11 measured 60.000 in, outside [39.000, 55.500]"), std::string::npos)
      << faultText();
  runtime->resetFault();
  step();
  runtime->enable();
  step(10);
  EXPECT_EQ(mode(), Mode::Fault);
  EXPECT_EQ(backend->writes, 0U);
  EXPECT_EQ(sim->refusedCommands(), 0);
}

TEST_F(Safety, AMeasurementOutsideTheLimitsWhileEnabledFaults) {
  connectAndEnable();
  step(20);
  backend->corrupt = [](JointVector& l) { l[kL11] = 55.5 + 0.06; };  // 0.01 in beyond the tolerance
  const std::uint64_t sent = backend->writes;
  step();
  EXPECT_EQ(mode(), Mode::Fault);
  EXPECT_NE(faultText().find("L11 measured 55.560 in"), std::string::npos) << faultText();
  EXPECT_EQ(backend->writes, sent);
}

TEST_F(Safety, AMeasurementJustOutsideALimitWithinTheToleranceIsClampedNotRefused) {
  // theta2 sits on its minimum (1 deg); its encoder reads 0.3 deg below.
  SimBackendOptions o;
  JointVector start = *loadManipulator("sers-8dof")->startReal;
  start[1] = degToRad(0.7);
  o.start = start;
  build(o);
  connectAndEnable();
  const JointVector first = sim->lastCommand();
  EXPECT_DOUBLE_EQ(first[1], manipulator->realMin()[1]);
  EXPECT_EQ(backend->writes, 1U);
}

TEST_F(Safety, AMeasurementOfTheWrongSizeFaults) {
  connectAndEnable();
  backend->corrupt = [](JointVector& l) { l.conservativeResize(l.size() - 1); };
  step();
  EXPECT_EQ(mode(), Mode::Fault);
  EXPECT_NE(faultText().find("7 values for 8 real joints"), std::string::npos) << faultText();
}

// ---- enable ----------------------------------------------------------------------------------

TEST_F(Safety, EnableWaitsForTheBackendToBeReadyThenCommandsTheMeasuredPosition) {
  for (int i = 0; i < 5 && !runtime->snapshot().connected; ++i) step();
  ASSERT_TRUE(runtime->snapshot().connected);
  backend->notReady = 20;  // the drives take 80 ms to enable
  runtime->enable();
  for (int i = 0; i < 20; ++i) {
    step();
    ASSERT_EQ(mode(), Mode::Disabled) << i;
    ASSERT_EQ(backend->writes, 0U) << i;
  }
  step();
  ASSERT_EQ(mode(), Mode::Enabled);
  ASSERT_EQ(backend->writes, 1U);
  JointVector measured = backend->lastRead;
  for (int j = 0; j < measured.size(); ++j)
    measured[j] = std::clamp(measured[j], manipulator->realMin()[j], manipulator->realMax()[j]);
  EXPECT_EQ(sim->lastCommand(), measured);
}

TEST_F(Safety, EnableIsRefusedWhenTheBackendStaysNotReady) {
  for (int i = 0; i < 5 && !runtime->snapshot().connected; ++i) step();
  backend->notReady = 100000;
  runtime->enable();
  const int timeout =
      static_cast<int>(std::ceil(runtime->config().connectTimeout / runtime->config().period));
  step(timeout + 2);
  EXPECT_EQ(mode(), Mode::Disabled);
  EXPECT_EQ(backend->writes, 0U);
  EXPECT_TRUE(sawEvent(EventKind::Refused,
                       "enable refused: the backend was not ready within 2.0 s (connecting)"));
  backend->notReady = 0;
  step(10);
  EXPECT_EQ(mode(), Mode::Disabled);  // a refused enable does not come back by itself
}

// ---- E-stop ------------------------------------------------------------------------------------

TEST_F(Safety, AResetInTheSameCycleAsAnEStopDoesNotClearIt) {
  connectAndEnable();
  jogFor(20);
  runtime->emergencyStop();
  runtime->resetFault();
  runtime->enable();
  step();
  EXPECT_EQ(mode(), Mode::Fault);
  EXPECT_TRUE(runtime->snapshot().estop);
  EXPECT_TRUE(sawEvent(EventKind::Refused, "reset refused: E-stop pressed in this cycle"));
  step(10);
  EXPECT_EQ(mode(), Mode::Fault);
  EXPECT_TRUE(runtime->snapshot().estop);
  // A reset in a later cycle clears it.
  runtime->resetFault();
  step();
  EXPECT_EQ(mode(), Mode::Disabled);
  EXPECT_FALSE(runtime->snapshot().estop);
}

TEST_F(Safety, AnEStopDuringAnotherFaultIsLatchedAndSurvivesASameCycleReset) {
  connectAndEnable();
  backend->corrupt = [](JointVector& l) { l[0] = kNaN; };
  step();
  ASSERT_EQ(mode(), Mode::Fault);
  backend->corrupt = nullptr;
  runtime->emergencyStop();
  runtime->resetFault();
  step();
  EXPECT_EQ(mode(), Mode::Fault);
  EXPECT_TRUE(runtime->snapshot().estop);
}

// ---- the mailbox -------------------------------------------------------------------------------

MoveTarget farTarget(const RuntimeSnapshot& s) {
  MoveTarget t;
  t.joints = s.phi;
  t.joints[4] += 3.0;
  t.speed = 0.5;
  return t;
}

TEST_F(Safety, AStopIsNotOverwrittenByAFloodOfRequests) {
  connectAndEnable();
  const MoveTarget t = farTarget(runtime->snapshot());
  runtime->moveTo(t);
  step(5);
  ASSERT_EQ(mode(), Mode::MovingToTarget);
  for (int i = 0; i < 16; ++i) runtime->moveTo(t);  // the mailbox holds 16
  runtime->stopMotion();                            // the 17th request
  for (int i = 0; i < 20; ++i) runtime->moveTo(t);  // and the flood goes on
  step();
  EXPECT_EQ(mode(), Mode::Enabled);
  EXPECT_TRUE(sawEvent(EventKind::Program, "motion stopped by the operator"));
  EXPECT_TRUE(sawEvent(EventKind::Refused, "request(s) dropped"));
  step(20);
  EXPECT_EQ(mode(), Mode::Enabled);
}

TEST_F(Safety, ADisableIsNotOverwrittenByAFloodOfRequests) {
  connectAndEnable();
  const MoveTarget t = farTarget(runtime->snapshot());
  for (int i = 0; i < 16; ++i) runtime->moveTo(t);
  runtime->disable();
  for (int i = 0; i < 20; ++i) runtime->moveTo(t);
  runtime->stopMotion();  // a stop behind the disable adds nothing and takes nothing away
  step();
  EXPECT_EQ(mode(), Mode::Disabled);
  const std::uint64_t sent = backend->writes;
  step(20);
  EXPECT_EQ(backend->writes, sent);
}

// ---- overruns --------------------------------------------------------------------------------

TEST_F(Safety, SustainedOverrunsAreAFaultWithTheReason) {
  RuntimeConfig c;
  c.period = 0.001;
  c.overrunFaultCycles = 20;
  build({}, c);
  connectAndEnable();
  law->sleepUs = 1500;  // every cycle takes longer than the 1 ms period
  int faultedAfter = -1;
  for (int i = 1; i <= 40 && faultedAfter < 0; ++i) {
    step();
    if (mode() == Mode::Fault) faultedAfter = i;
  }
  ASSERT_GT(faultedAfter, 0);
  // The 20th late cycle is seen at the start of the 21st (one earlier if the host happened to
  // make the cycle before the first slow one late too).
  EXPECT_GE(faultedAfter, 20);
  EXPECT_LE(faultedAfter, 21);
  EXPECT_EQ(runtime->snapshot().fault, FaultKind::Overrun);
  EXPECT_NE(faultText().find("overrun: 20 cycles in a row"), std::string::npos) << faultText();
}

TEST_F(Safety, OverrunsThatDoNotLastAreNotAFault) {
  RuntimeConfig c;
  c.period = 0.001;
  c.overrunFaultCycles = 20;
  build({}, c);
  connectAndEnable();
  // Bursts of 12 late cycles, then 5 on time (five chances for the busy host to let one
  // through within 1 ms): the streak never reaches 20.
  for (int k = 0; k < 5; ++k) {
    law->sleepUs = 1500;
    step(12);
    law->sleepUs = 0;
    step(5);
  }
  EXPECT_EQ(mode(), Mode::Enabled) << faultText();
  EXPECT_GE(runtime->statistics().overruns, 60U);
}

// ---- refused inputs ----------------------------------------------------------------------------

TEST_F(Safety, NonFiniteAndOutOfRangeJogsAreRefusedWithTheReason) {
  connectAndEnable();
  const JointVector before = sim->lastCommand();
  struct Case {
    std::function<void()> post;
    const char* reason;
  };
  const std::vector<Case> cases = {
      {[&] { runtime->jogCartesian((Twist() << 0, 0, kNaN, 0, 0, 0).finished(), {}); },
       "the Cartesian rate is not finite"},
      {[&] { runtime->jogCartesian((Twist() << 0, 0, 1e155, 0, 0, 0).finished(), {}); },
       "linear rate 1e+155 in/s is above 60"},
      {[&] { runtime->jogCartesian((Twist() << 0, 0, 0, 0, 0, 100.0).finished(), {}); },
       "angular rate 5730 deg/s is above 900"},
      {[&] { runtime->jogReal(kL11, kNaN); }, "rate of L11 = nan is not finite"},
      {[&] { runtime->jogReal(kL11, 1e300); }, "rate of L11 = 1e+300 in/s is above 60 in/s"},
      {[&] { runtime->jogReal(99, 1.0); }, "there is no real joint 99"},
      {[&] { runtime->jogVirtual(-1, 1.0); }, "there is no virtual joint -1"},
      {[&] { runtime->jogVirtual(0, std::numeric_limits<double>::infinity()); }, "is not finite"},
  };
  for (const Case& c : cases) {
    c.post();
    step(3);
    EXPECT_EQ(mode(), Mode::Enabled) << c.reason;
    EXPECT_TRUE(sawEvent(EventKind::Refused, c.reason)) << c.reason;
  }
  step(50);
  EXPECT_LT((sim->lastCommand() - before).cwiseAbs().maxCoeff(), 1e-9);  // held: no jog ran
}

TEST_F(Safety, ARefusedJogDoesNotKeepTheDeadmanAlive) {
  connectAndEnable();
  runtime->jogReal(kL11, 1.0);
  step();
  ASSERT_EQ(mode(), Mode::Jogging);
  // Only bad refreshes from here on: the jog must stop at the deadman timeout.
  int n = 0;
  for (; n < 200 && mode() == Mode::Jogging; ++n) {
    runtime->jogReal(kL11, kNaN);
    step();
  }
  EXPECT_LE(
      n,
      static_cast<int>(std::ceil(runtime->config().deadmanTimeout / runtime->config().period)) + 1);
}

TEST_F(Safety, MovesWithABadSpeedOrTargetAreRefused) {
  connectAndEnable();
  const RuntimeSnapshot s = runtime->snapshot();
  auto refused = [&](MoveTarget t, const char* reason) {
    runtime->moveTo(t);
    step(2);
    EXPECT_EQ(mode(), Mode::Enabled) << reason;
    EXPECT_TRUE(sawEvent(EventKind::Refused, reason)) << reason;
  };
  MoveTarget t = farTarget(s);
  for (double speed : {0.0, -0.5, kNaN, 1.5, std::numeric_limits<double>::infinity()}) {
    t.speed = speed;
    refused(t, "move refused: speed");
  }
  t = farTarget(s);
  t.joints[0] = kNaN;
  refused(t, "is not finite");
  t.joints.resize(3);
  refused(t, "3 virtual joints given, the manipulator has 8");
  MoveTarget r;
  r.kind = MoveTarget::Kind::Real;
  r.joints = s.realMeasured;
  r.joints[kL11] = 60.0;
  refused(r, "move refused: target L11 = 60.000 in is outside [39.000, 55.500]");
  MoveTarget p;
  p.kind = MoveTarget::Kind::Cartesian;
  p.pose = s.pose;
  p.pose.translation().x() = kNaN;
  refused(p, "the target pose is not finite");
  // A good one still goes.
  runtime->moveTo(farTarget(s));
  step();
  EXPECT_EQ(mode(), Mode::MovingToTarget);
}

TEST_F(Safety, ANaNSpeedOverrideIsRefusedAndTheOldOneKept) {
  connectAndEnable();
  runtime->setSpeedOverride(0.5);
  runtime->setSpeedOverride(kNaN);
  step();
  EXPECT_DOUBLE_EQ(runtime->snapshot().speedOverride, 0.5);
  EXPECT_TRUE(sawEvent(EventKind::Refused, "speed override refused"));
}

TEST(ResolvedRateLawSpeed, AZeroOrNaNSpeedFailsInsteadOfRunningAtFullSpeed) {
  auto m = loadManipulator("sers-8dof");
  ResolvedRateLaw law(*m);
  JointVector phi, real;
  ASSERT_EQ(m->realToVirtual(*m->startReal, phi), KinematicsStatus::Ok);
  law.reset(phi);
  for (double speed : {0.0, kNaN, -1.0}) {
    ControlCommand c;
    c.kind = ControlCommand::Kind::MoveTo;
    c.fresh = true;
    c.target.joints = phi;
    c.target.joints[4] += 1.0;
    c.target.speed = speed;
    JointVector p, l;
    const ControlResult r = law.step(c, 0.004, p, l);
    EXPECT_EQ(r.status.code, StepCode::InvalidCommand) << speed;
    EXPECT_EQ(p, phi) << speed;
  }
}

// ---- the command guard -------------------------------------------------------------------------

struct Tamper {
  const char* name;
  std::function<void(JointVector&)> apply;
  const char* reason;
};

class CommandGuard : public Safety, public ::testing::WithParamInterface<int> {};

TEST_P(CommandGuard, ACommandThatBreaksTheInvariantIsNotSentAndFaultsNamingTheJoint) {
  const std::vector<Tamper> tampers = {
      {"nan", [](JointVector& l) { l[kL22] = kNaN; }, "command refused: L22 = nan is not a number"},
      {"beyond max", [](JointVector& l) { l[kL11] = 55.5 + 1e-6; },
       "command refused: L11 = 55.5000 in is outside its limits"},
      {"jump", [](JointVector& l) { l[kL11] += 0.1; }, "command refused: L11 = "},
      {"angle jump", [](JointVector& l) { l[0] += degToRad(1.0); }, "command refused: theta1 = "},
  };
  const Tamper& t = tampers[static_cast<std::size_t>(GetParam())];
  connectAndEnable();
  jogFor(20);
  std::vector<JointVector> seen;
  backend->onWrite = [&](const JointVector& c) { seen.push_back(c); };
  law->tamper = t.apply;
  step();
  EXPECT_TRUE(seen.empty()) << t.name;
  EXPECT_EQ(mode(), Mode::Fault) << t.name;
  EXPECT_EQ(runtime->snapshot().fault, FaultKind::CommandRefused);
  EXPECT_NE(faultText().find(t.reason), std::string::npos) << faultText();
}

INSTANTIATE_TEST_SUITE_P(Tampered, CommandGuard, ::testing::Range(0, 4));

TEST_F(Safety, AStepOfExactlyTheSpeedLimitIsSent) {
  // The guard's edge from the other side: 12 in/s * 4 ms = 0.048 in passes.
  connectAndEnable();
  const double step0 = runtime->config().maxRealLengthRate * runtime->config().period;
  bool once = true;
  law->tamper = [&](JointVector& l) {
    if (once) l[kL11] = sim->lastCommand()[kL11] + step0;
    once = false;
  };
  step();
  EXPECT_EQ(mode(), Mode::Enabled) << faultText();
  EXPECT_EQ(backend->writes, 2U);
}

// ---- the obstacle cap ------------------------------------------------------------------------

TEST(ObstacleCap, TheControllerAndTheLawRefuseMoreThanTheCap) {
  auto m = loadManipulator("sers-8dof");
  ControllerSettings s;
  const Obstacle far = SphereObstacle{Eigen::Vector3d(0, 500, 0), 1.0};
  for (std::size_t k = 0; k < kMaxObstacles; ++k) s.obstacles.push_back(far);
  ResolvedRateLaw law(*m, s);  // the cap itself is accepted
  EXPECT_TRUE(law.controller().setSettings(s));
  s.obstacles.push_back(far);
  EXPECT_THROW(ResolvedRateController(*m, s), std::invalid_argument);
  EXPECT_FALSE(law.controller().setSettings(s));
  EXPECT_EQ(law.controller().settings().obstacles.size(), kMaxObstacles);  // the old ones kept
  const Result<> requested = law.requestSettings(s);
  EXPECT_FALSE(requested);
  EXPECT_NE(requested.error().find("obstacles refused: at most"), std::string::npos)
      << requested.error();
}

}  // namespace
