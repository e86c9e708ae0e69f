// What RuntimeConsole puts into the console state in the core's own types: the runtime's
// configured deadman, the events' kinds, the jog frame with its name, and every obstacle
// shape handed on to the controller, and the singularity metrics from the first snapshot
// after connecting.
#include "gui_test_support.hpp"

#include "vgt/runtime/resolved_rate_law.hpp"
#include "vgt/widgets/runtime_console.hpp"

#include <gtest/gtest.h>

#include <Eigen/SVD>

#include <algorithm>
#include <variant>

using namespace vgt;
using namespace vgt::gui;

namespace {

std::unique_ptr<RuntimeConsole> connectedConsole(double deadman) {
  RuntimeConsole::Options o;
  o.virtualTime = true;
  o.runtime.deadmanTimeout = deadman;
  auto made = RuntimeConsole::create(test::sers(), o);
  EXPECT_TRUE(made) << made.error();
  if (!made) return nullptr;
  auto rc = std::move(made).value();
  rc->connect();
  rc->advance(0.1);
  return rc;
}

TEST(RuntimeConsoleState, CarriesTheRuntimesDeadmanTimeout) {
  for (double deadman : {0.09, 0.3}) {
    auto rc = connectedConsole(deadman);
    ASSERT_TRUE(rc);
    ConsoleState s;
    ASSERT_TRUE(rc->snapshot(s));
    ASSERT_TRUE(s.connected) << s.connectError;
    EXPECT_DOUBLE_EQ(s.deadmanTimeout, deadman);
  }
}

TEST(RuntimeConsoleState, EventsKeepTheRuntimesKindAndSeverity) {
  auto rc = connectedConsole(0.15);
  ASSERT_TRUE(rc);
  rc->holdLost("jog stopped: window lost focus");
  rc->estop();
  rc->advance(0.05);
  ConsoleState s;
  ASSERT_TRUE(rc->snapshot(s));
  ASSERT_EQ(s.mode, Mode::Fault);
  const ConsoleEvent* lost = nullptr;
  const ConsoleEvent* fault = nullptr;
  for (const auto& e : s.events) {
    if (e.text == "jog stopped: window lost focus") lost = &e;
    if (e.kind == EventKind::Fault && e.severity == Severity::Error) fault = &e;
  }
  ASSERT_TRUE(lost);
  EXPECT_EQ(lost->kind, EventKind::Deadman);
  EXPECT_EQ(lost->severity, Severity::Warning);
  EXPECT_TRUE(lost->acknowledged);
  ASSERT_TRUE(fault);
  EXPECT_FALSE(fault->acknowledged);  // an error waits for the operator
  rc->reset();                        // refused: not acknowledged yet
  ASSERT_TRUE(rc->snapshot(s));
  EXPECT_EQ(s.events.back().kind, EventKind::Refused);
  EXPECT_NE(s.events.back().text.find("reset refused"), std::string::npos);
}

TEST(RuntimeConsoleState, TheJogFrameAndItsNameAndEveryObstacleShape) {
  auto rc = connectedConsole(0.15);
  ASSERT_TRUE(rc);
  Pose user = Pose::Identity();
  user.translation() = Eigen::Vector3d(5, 6, 7);
  rc->setJogFrame(ControlFrame::user(user), "bench");
  ConsoleState s;
  ASSERT_TRUE(rc->snapshot(s));
  EXPECT_EQ(s.frame.kind, ControlFrame::Kind::User);
  EXPECT_EQ(s.frameName, "bench");
  EXPECT_TRUE(s.frameInBase.isApprox(user));
  rc->setJogFrame(ControlFrame::tool(), "tool");
  ASSERT_TRUE(rc->snapshot(s));
  EXPECT_TRUE(s.frameInBase.isApprox(s.toolInBase));

  rc->setCell({{SphereObstacle{Eigen::Vector3d(150, 60, 0), 12.0},
                CapsuleObstacle{Eigen::Vector3d(0, 0, 50), Eigen::Vector3d(10, 0, 50), 2.0}},
               {"tank", ""}},
              "cell.json");
  rc->enable(true);
  rc->advance(0.1);  // the loop takes the settings over between two cycles
  const ControllerSettings& cs = rc->law().controller().settings();
  ASSERT_EQ(cs.obstacles.size(), 2U);
  EXPECT_TRUE(std::holds_alternative<CapsuleObstacle>(cs.obstacles[1]));
  // 3 in above the capsule's axis: 1 in from its surface.
  EXPECT_DOUBLE_EQ(distanceToObstacle(cs.obstacles[1], Eigen::Vector3d(5, 0, 53)), 1.0);
  ASSERT_TRUE(rc->snapshot(s));
  ASSERT_EQ(s.cell.obstacles.size(), 2U);
  EXPECT_EQ(s.cellSource, "cell.json");
  EXPECT_EQ(s.cell.names[0], "tank");
  EXPECT_EQ(s.cell.names[1], "obstacle 2");  // unnamed: numbered as files number them
}

TEST(RuntimeConsoleState, TheSingularityMetricsAreThoseOfTheMeasuredPoseBeforeAnyStep) {
  RuntimeConsole::Options o;
  o.virtualTime = true;
  auto made = RuntimeConsole::create(test::sers(), o);
  ASSERT_TRUE(made) << made.error();
  auto rc = std::move(made).value();
  ConsoleState s;
  ASSERT_TRUE(rc->snapshot(s));
  EXPECT_FALSE(s.connected);  // nothing measured yet: the readout shows no number
  rc->connect();
  rc->advance(0.1);
  ASSERT_TRUE(rc->snapshot(s));
  ASSERT_TRUE(s.connected) << s.connectError;
  ASSERT_EQ(s.mode, Mode::Disabled);  // never enabled: the law has not stepped
  // The task Jacobian ^P J of Phi with the task's rows (Eq. 6), and its singular values by
  // Eigen's SVD, not by the controller's own spectrum.
  const auto manipulator = test::sers();
  const Manipulator& m = *manipulator;
  Pose pose;
  Jacobian j;
  m.chain(VirtualModel::Exact).evaluate(s.phi, pose, j);
  rotateJacobian(pose.linear().transpose(), j);
  TaskJacobian rows;
  selectTaskRows(j, m.task(), rows);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd{Eigen::MatrixXd(rows)};
  const double sigmaMin = svd.singularValues().minCoeff();
  const double sigmaMax = svd.singularValues().maxCoeff();
  ASSERT_GT(sigmaMin, 0.0);
  EXPECT_NEAR(s.sigmaMin, sigmaMin, 1e-9 * sigmaMax);
  EXPECT_NEAR(s.conditionNumber, sigmaMax / sigmaMin, 1e-6 * sigmaMax / sigmaMin);
  // And the same after a first cycle that holds.
  rc->enable(true);
  rc->advance(0.1);
  ASSERT_TRUE(rc->snapshot(s));
  ASSERT_EQ(s.mode, Mode::Enabled);
  EXPECT_NEAR(s.sigmaMin, sigmaMin, 1e-6 * sigmaMax);
}

}  // namespace

namespace {

// The batten L11's midpoint at real joints L (the test's own reading of the truss).
Eigen::Vector3d battenMid(const Manipulator& m, const JointVector& real, int joint) {
  JointVector phi;
  EXPECT_TRUE(m.realToVirtual(real, phi).ok());
  const TrussGeometry g = m.geometry(phi);
  for (const TrussMember& mem : g.members)
    if (mem.kind == MemberKind::Actuator && mem.realIndex == joint)
      return 0.5 *
             (g.nodes[static_cast<std::size_t>(mem.a)] + g.nodes[static_cast<std::size_t>(mem.b)]);
  ADD_FAILURE() << "no batten " << joint;
  return Eigen::Vector3d::Zero();
}

// The console hands its cell to the runtime's final check as well as to the law: with the
// law's own copy of the cell taken away (a law that does not keep the clearance), a jog of a
// batten towards a sphere is held by the runtime, which names the obstacle.
TEST(RuntimeConsoleState, TheCellReachesTheRuntimesFinalCheckAsWellAsTheLaw) {
  auto rc = connectedConsole(0.15);
  ASSERT_TRUE(rc);
  ConsoleState s;
  ASSERT_TRUE(rc->snapshot(s));
  const Manipulator& m = *test::sers();
  constexpr int kL11 = 2;
  JointVector longer = s.realMeasured;
  longer[kL11] += 1.0;
  const Eigen::Vector3d mid0 = battenMid(m, s.realMeasured, kL11);
  const Eigen::Vector3d dir = (battenMid(m, longer, kL11) - mid0).normalized();
  // 4 in ahead of the batten's middle, radius 1.5: about 2.5 in clear of it, and in its way.
  rc->setCell({{SphereObstacle{mid0 + 4.0 * dir, 1.5}}, {"pipe"}}, "");
  rc->setClearance(2.0);
  rc->enable(true);
  rc->advance(0.05);
  ControllerSettings blind = rc->law().controller().settings();
  ASSERT_EQ(blind.obstacles.size(), 1U);  // the law had it
  blind.obstacles.clear();
  ASSERT_TRUE(rc->law().requestSettings(blind));
  for (int i = 0; i < 60; ++i) {  // 3 s at 1 in/s, refreshed well within the deadman
    rc->jogReal(kL11, 1.0);
    rc->advance(0.05);
  }
  ASSERT_TRUE(rc->snapshot(s));
  EXPECT_EQ(s.mode, Mode::Fault);
  EXPECT_NE(s.faultReason.find("'pipe'"), std::string::npos) << s.faultReason;
  // Nothing sent came closer than the clearance (the test's distance, segment to sphere).
  const TrussGeometry g = [&] {
    JointVector phi;
    EXPECT_TRUE(m.realToVirtual(s.realCommanded, phi).ok());
    return m.geometry(phi);
  }();
  const Eigen::Vector3d c = mid0 + 4.0 * dir;
  for (const TrussMember& mem : g.members) {
    const Eigen::Vector3d a = g.nodes[static_cast<std::size_t>(mem.a)];
    const Eigen::Vector3d b = g.nodes[static_cast<std::size_t>(mem.b)];
    const double t = std::clamp((c - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    EXPECT_GE((a + t * (b - a) - c).norm() - 1.5, 2.0 - 1e-6);
  }
}

}  // namespace
