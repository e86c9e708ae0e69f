// The minimum clearance in the runtime's final check: a law that does not know the work cell
// (the product's law with no obstacles in its settings: for the cell it is a buggy law) jogs
// a batten into a sphere; the runtime sends nothing that brings a member closer than the
// clearance, holds and names the member and the obstacle. Every command sent is measured with
// the test's own distances (tests/controller/independent_distance.hpp).
#include "../controller/independent_distance.hpp"
#include "test_backends.hpp"

#include "vgt/config.hpp"
#include "vgt/runtime/resolved_rate_law.hpp"
#include "vgt/runtime/runtime.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

using namespace vgt;
using vgt::test::CorruptingBackend;

namespace {

constexpr int kL11 = 2;
constexpr double kClearance = 2.0;
constexpr double kRadius = 1.5;

class ClearanceGuardTest : public ::testing::Test {
 protected:
  void build(const ControllerSettings& lawSettings = {}) {
    runtime.reset();
    manipulator = loadManipulator("sers-8dof");
    clock = std::make_unique<VirtualClock>();
    sim = std::make_unique<SimBackend>(*manipulator, *clock);
    backend = std::make_unique<CorruptingBackend>(*sim);
    law = std::make_unique<ResolvedRateLaw>(*manipulator, lawSettings);
    runtime = std::make_unique<Runtime>(*manipulator, *backend, *law, *clock);
    ASSERT_TRUE(runtime->connect());
    for (int i = 0; i < 10 && !runtime->snapshot().connected; ++i) runtime->step();
    ASSERT_TRUE(runtime->snapshot().connected);
  }
  void enable() {
    runtime->enable();
    runtime->step();
    ASSERT_EQ(runtime->snapshot().mode, Mode::Enabled);
  }
  // The test's own distance from the truss at real joints L to the sphere.
  double distance(const JointVector& real) const {
    JointVector phi;
    EXPECT_TRUE(manipulator->realToVirtual(real, phi).ok());
    const TrussGeometry g = manipulator->geometry(phi);
    double d = 1e300;
    for (const TrussMember& m : g.members)
      d = std::min(d, independent::segmentMinimum(
                          g.nodes[static_cast<std::size_t>(m.a)],
                          g.nodes[static_cast<std::size_t>(m.b)], [&](const Eigen::Vector3d& x) {
                            return independent::pointSphere(x, centre, kRadius);
                          }));
    return d;
  }
  // The sphere ahead of batten L11 as it lengthens, `gap` beyond the clearance from the
  // truss at L (by bisection with the test's distance).
  void placeAhead(const JointVector& real, double gap) {
    JointVector phi, longer = real, phi2;
    longer[kL11] += 1.0;
    ASSERT_TRUE(manipulator->realToVirtual(real, phi).ok());
    ASSERT_TRUE(manipulator->realToVirtual(longer, phi2).ok());
    const TrussGeometry g0 = manipulator->geometry(phi), g1 = manipulator->geometry(phi2);
    Eigen::Vector3d mid0 = Eigen::Vector3d::Zero(), mid1 = Eigen::Vector3d::Zero();
    for (const TrussMember& m : g0.members)
      if (m.kind == MemberKind::Actuator && m.realIndex == kL11)
        mid0 = 0.5 *
               (g0.nodes[static_cast<std::size_t>(m.a)] + g0.nodes[static_cast<std::size_t>(m.b)]);
    for (const TrussMember& m : g1.members)
      if (m.kind == MemberKind::Actuator && m.realIndex == kL11)
        mid1 = 0.5 *
               (g1.nodes[static_cast<std::size_t>(m.a)] + g1.nodes[static_cast<std::size_t>(m.b)]);
    const Eigen::Vector3d dir = (mid1 - mid0).normalized();
    double lo = 0.0, hi = 30.0;
    for (int it = 0; it < 60; ++it) {
      centre = mid0 + 0.5 * (lo + hi) * dir;
      (distance(real) < kClearance + gap ? lo : hi) = 0.5 * (lo + hi);
    }
    centre = mid0 + 0.5 * (lo + hi) * dir;
    cell.obstacles = {SphereObstacle{Eigen::Vector3d(0, 400, 0), 1.0},
                      SphereObstacle{centre, kRadius}};
    cell.names = {"drum", "pipe"};
  }
  void jog(int cycles, double rate) {
    for (int i = 0; i < cycles; ++i) {
      if (i % 10 == 0) runtime->jogReal(kL11, rate);
      runtime->step();
    }
  }

  std::unique_ptr<Manipulator> manipulator;
  std::unique_ptr<VirtualClock> clock;
  std::unique_ptr<SimBackend> sim;
  std::unique_ptr<CorruptingBackend> backend;
  std::unique_ptr<ResolvedRateLaw> law;
  std::unique_ptr<Runtime> runtime;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  ObstacleSet cell;
};

TEST_F(ClearanceGuardTest, ALawBlindToTheCellIsHeldBeforeTheClearanceNamingMemberAndObstacle) {
  build();
  placeAhead(sim->lastCommand(), 0.3);
  runtime->setCell(cell, kClearance);
  enable();
  std::vector<double> sent;
  backend->onWrite = [&](const JointVector& c) { sent.push_back(distance(c)); };
  jog(400, 1.0);  // 1 in/s for 1.6 s: without the check, far into the sphere
  EXPECT_EQ(runtime->snapshot().mode, Mode::Fault);
  EXPECT_EQ(runtime->snapshot().fault, FaultKind::CommandRefused);
  const std::string why = runtime->snapshot().faultText;
  EXPECT_NE(why.find("module 1 "), std::string::npos) << why;
  EXPECT_NE(why.find("from 'pipe'"), std::string::npos) << why;
  ASSERT_GT(sent.size(), 5U);
  for (std::size_t k = 0; k < sent.size(); ++k)
    EXPECT_GE(sent[k], kClearance - 1e-6) << "command " << k;
  // It got close first: the hold is at the clearance, not somewhere before it.
  EXPECT_LT(sent.back(), kClearance + 0.02);
}

TEST_F(ClearanceGuardTest, WithoutTheCellTheSameJogGoesThrough) {
  // The set-up can fail: the blind law does drive the truss into the sphere.
  build();
  placeAhead(sim->lastCommand(), 0.3);
  enable();
  double least = 1e300;
  backend->onWrite = [&](const JointVector& c) { least = std::min(least, distance(c)); };
  jog(400, 1.0);
  EXPECT_NE(runtime->snapshot().mode, Mode::Fault) << runtime->snapshot().faultText;
  EXPECT_LT(least, kClearance - 0.5);
}

TEST_F(ClearanceGuardTest, MovingAwayFromInsideTheClearanceIsSent) {
  build();
  placeAhead(sim->lastCommand(), -1.0);  // 1 in inside the clearance at the start
  runtime->setCell(cell, kClearance);
  enable();
  const double start = distance(sim->lastCommand());
  ASSERT_LT(start, kClearance);
  jog(100, -1.0);  // the batten shortens: away from the sphere
  EXPECT_NE(runtime->snapshot().mode, Mode::Fault) << runtime->snapshot().faultText;
  EXPECT_GT(distance(sim->lastCommand()), start + 0.05);
  // And back towards it: refused at once.
  jog(100, 1.0);
  EXPECT_EQ(runtime->snapshot().fault, FaultKind::CommandRefused);
}

TEST_F(ClearanceGuardTest, TheLawThatKnowsTheCellStopsFirstAndTheRuntimeNeverFaults) {
  build();
  placeAhead(sim->lastCommand(), 0.3);
  ControllerSettings s;
  s.obstacles = cell.obstacles;
  s.clearance = kClearance;
  build(s);
  runtime->setCell(cell, kClearance);
  enable();
  jog(400, 1.0);
  EXPECT_NE(runtime->snapshot().mode, Mode::Fault) << runtime->snapshot().faultText;
  std::vector<Event> events;
  runtime->pollEvents(events);
  bool named = false;
  for (const Event& e : events)
    named = named || std::string(e.message()).find("obstacle 1)") != std::string::npos;
  EXPECT_TRUE(named) << "the law's clearance stop names the obstacle";
  EXPECT_GE(distance(sim->lastCommand()), kClearance - 1e-6);
  EXPECT_LT(distance(sim->lastCommand()), kClearance + 0.1);
}

}  // namespace
