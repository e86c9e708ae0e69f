// The runtime on the resolved-rate controller (through ResolvedRateLaw, the fixture's law):
// what only the controller does, and its settings handed over while the loop runs.
#include "runtime_fixture.hpp"

using namespace vgt;
using vgt::test::maxAbsDiff;
using vgt::test::RuntimeFixture;

namespace {

using ControllerRuntime = RuntimeFixture;

TEST_F(ControllerRuntime, UsesTheController) {
  // Null-space self-motion is the controller's alone: with the joint-limit avoidance objective
  // a Cartesian jog of zero twist held for a second moves the virtual joints (theta2 starts
  // on its minimum) while {P} stays where it is. A law without a null space (or a runtime
  // that ignored its law) holds Phi. The scale limit mode adds the objective to the DLS step.
  auto& rr = static_cast<ResolvedRateLaw&>(*law);
  ControllerSettings s = rr.controller().settings();
  s.limits.mode = LimitMode::Scale;
  s.nullspace.limits = 1.0;
  ASSERT_TRUE(rr.controller().setSettings(s));
  connectAndEnable();
  const RuntimeSnapshot before = runtime->snapshot();
  for (int i = 0; i < cyclesFor(1.0); ++i) {
    if (i % 10 == 0) runtime->jogCartesian(Twist::Zero(), {});
    step();
  }
  const RuntimeSnapshot after = runtime->snapshot();
  ASSERT_EQ(after.mode, Mode::Jogging);
  EXPECT_GT(maxAbsDiff(after.phi, before.phi), 1e-3);
  // {P} by the manipulator's own forward kinematics of each Phi, not the runtime's pose.
  const Pose p0 = manipulator->chain(VirtualModel::Exact).forward(before.phi);
  const Pose p1 = manipulator->chain(VirtualModel::Exact).forward(after.phi);
  EXPECT_LT((p1.translation() - p0.translation()).norm(), 1e-3);
  EXPECT_LT(Eigen::AngleAxisd(p0.linear().transpose() * p1.linear()).angle(), 1e-3);
}

TEST_F(ControllerRuntime, FirstCommandIsMeasuredThenCartesianJogUpAndDeadmanStop) {
  connectAndEnable();
  EXPECT_EQ(sim->lastCommand(), clampToLimits(runtime->snapshot().realMeasured));
  const Eigen::Vector3d p0 = runtime->snapshot().pose.translation();
  const Twist up = (Twist() << 0, 0, 2.0, 0, 0, 0).finished();
  JointVector prev = sim->lastCommand();
  double biggest = 0.0;
  for (int i = 0; i < 250; ++i) {
    if (i % 10 == 0) runtime->jogCartesian(up, {});
    step();
    biggest = std::max(biggest, maxAbsDiff(sim->lastCommand(), prev));
    prev = sim->lastCommand();
  }
  ASSERT_EQ(mode(), Mode::Jogging);
  const Eigen::Vector3d p1 = runtime->snapshot().pose.translation();
  EXPECT_GT(p1.z() - p0.z(), 1.5);
  // Drift correction holds x and y while z moves.
  EXPECT_LT(std::abs(p1.x() - p0.x()), 0.05);
  EXPECT_LT(std::abs(p1.y() - p0.y()), 0.05);
  EXPECT_LT(biggest, 6.0 * period() + 1e-9);  // the controller's real speed cap: no jump
  const int n = stepUntil([&] { return mode() == Mode::Enabled; }, 100);
  EXPECT_GT(n, 0);
  const JointVector stopped = sim->lastCommand();
  step(50);
  EXPECT_EQ(sim->lastCommand(), stopped);
}

TEST_F(ControllerRuntime, MoveToWaypointArrives) {
  connectAndEnable();
  MoveTarget t;
  t.kind = MoveTarget::Kind::Cartesian;
  t.pose = runtime->snapshot().pose;
  t.pose.translation() += Eigen::Vector3d(2.0, 0.0, 3.0);
  t.speed = 0.5;
  runtime->moveTo(t);
  const int n = stepUntil(
      [&] {
        runtime->deadman();
        return mode() == Mode::Enabled;
      },
      10000);
  ASSERT_GT(n, 0);
  EXPECT_TRUE(sawEvent(EventKind::Program, "target reached"));
  EXPECT_LT((runtime->snapshot().pose.translation() - t.pose.translation()).norm(), 1e-3);
}

TEST_F(ControllerRuntime, StuckActuatorFaultsAndResumesFromMeasured) {
  connectAndEnable();
  const int joint = 6;
  sim->injectStuck(joint);
  int c = 0;
  for (; c < 2000 && mode() != Mode::Fault; ++c) {
    if (c % 10 == 0) runtime->jogReal(joint, 1.0);
    step();
  }
  ASSERT_EQ(mode(), Mode::Fault);
  EXPECT_NE(std::string(runtime->snapshot().faultText).find("L22 does not follow"),
            std::string::npos);
  // 0.25 in of following error at 1 in/s is ~0.25 s, plus 10 confirmation cycles.
  EXPECT_LE(c, cyclesFor(0.25) + runtime->config().followingErrorCycles + 3 + 2);
  sim->clearInjections();
  runtime->resetFault();
  step();
  runtime->enable();
  step();
  EXPECT_EQ(sim->lastCommand(), clampToLimits(runtime->snapshot().realMeasured));
  JointVector prev = sim->lastCommand();
  for (int i = 0; i < 50; ++i) {
    if (i % 10 == 0) runtime->jogReal(joint, 1.0);
    step();
    EXPECT_LE(maxAbsDiff(sim->lastCommand(), prev), 1.0 * period() + 1e-9);
    prev = sim->lastCommand();
  }
  EXPECT_EQ(sim->refusedCommands(), 0);
}

TEST_F(ControllerRuntime, JogToALimitNeverCommandsBeyondIt) {
  connectAndEnable();
  for (int i = 0; i < 2000; ++i) {
    if (i % 10 == 0) runtime->jogReal(2, 3.0);  // L11 towards 55.5
    step();
  }
  EXPECT_LE(runtime->snapshot().realCommanded[2], manipulator->realMax()[2]);
  EXPECT_GT(runtime->snapshot().realCommanded[2], manipulator->realMax()[2] - 0.05);
  EXPECT_EQ(sim->refusedCommands(), 0);
}

TEST_F(ControllerRuntime, RequestedSettingsApplyAtTheNextStep) {
  connectAndEnable();
  auto& rr = static_cast<ResolvedRateLaw&>(*law);
  ControllerSettings s = rr.controller().settings();
  ASSERT_GT(s.motion.linearSpeed, 2.0);
  s.motion.linearSpeed = 1.0;  // in/s: caps the 5 in/s jog below
  ASSERT_TRUE(rr.requestSettings(s));
  EXPECT_GT(rr.controller().settings().motion.linearSpeed, 2.0);  // nothing changes until a step
  const Eigen::Vector3d p0 = runtime->snapshot().pose.translation();
  const int n = cyclesFor(1.0);
  for (int i = 0; i < n; ++i) {
    if (i % 10 == 0) runtime->jogCartesian((Twist() << 0, 0, 5.0, 0, 0, 0).finished(), {});
    step();
  }
  EXPECT_DOUBLE_EQ(rr.controller().settings().motion.linearSpeed, 1.0);
  // 1 in/s for 1 s (less the first cycle or two): the cap, not the 5 in/s asked for.
  const double dz = runtime->snapshot().pose.translation().z() - p0.z();
  EXPECT_GT(dz, 0.9);
  EXPECT_LT(dz, 1.05);
}

}  // namespace
