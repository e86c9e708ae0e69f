// The 3D view's scene and camera logic, without rendering.
#include "gui_test_support.hpp"

#include "vgt/widgets/camera_rig.hpp"
#include "vgt/widgets/truss_scene.hpp"

#include <gtest/gtest.h>

#include <QtMath>

#include <algorithm>
#include <limits>
#include <variant>

using namespace vgt;
using namespace vgt::gui;

TEST(MarginBand, ThresholdsOnTheNearestLimit) {
  EXPECT_EQ(marginBand(50, 0, 100), MarginBand::Green);
  EXPECT_EQ(marginBand(16, 0, 100), MarginBand::Green);
  EXPECT_EQ(marginBand(10, 0, 100), MarginBand::Amber);
  EXPECT_EQ(marginBand(92, 0, 100), MarginBand::Amber);
  EXPECT_EQ(marginBand(4, 0, 100), MarginBand::Red);
  EXPECT_EQ(marginBand(100, 0, 100), MarginBand::Red);
  EXPECT_EQ(marginBand(-1, 0, 100), MarginBand::Red);
  EXPECT_EQ(marginBand(101, 0, 100), MarginBand::Red);
}

TEST(TrussScene, EveryRealMemberAndNodeIsDrawn) {
  const auto m = test::sers();
  const ConsoleState s = test::startState();
  TrussScene scene(m);
  const SceneContent c = scene.build(s, {}, {});
  const TrussGeometry g = m->geometry(s.phi);
  int actuators = 0, rigid = 0, nodes = 0, baseJoints = 0, statics = 0, tools = 0;
  for (const auto& cy : c.cylinders) {
    actuators += cy.role == SceneRole::Actuator;
    rigid += cy.role == SceneRole::Rigid || cy.role == SceneRole::NodeOffset;
    baseJoints += cy.role == SceneRole::BaseJoint;
    statics += cy.role == SceneRole::StaticSection;
  }
  for (const auto& sp : c.spheres) {
    nodes += sp.role == SceneRole::Node;
    tools += sp.role == SceneRole::Tool;
  }
  int geomActuators = 0;
  for (const auto& mem : g.members) geomActuators += mem.kind == MemberKind::Actuator;
  EXPECT_EQ(actuators, 6);  // three battens per module
  EXPECT_EQ(actuators, geomActuators);
  EXPECT_EQ(actuators + rigid, static_cast<int>(g.members.size()));
  EXPECT_EQ(nodes, static_cast<int>(g.nodes.size()));
  EXPECT_EQ(baseJoints, 2);   // theta1, theta2
  EXPECT_EQ(statics, 3 + 6);  // H1 to module 1's base plate, and the tapered H2 section
  EXPECT_EQ(tools, 1);
  EXPECT_TRUE(c.fromMeasured);
  // {P} is where the chain puts it, and rigid members are grey.
  EXPECT_LT((c.tool - toQt(m->chain(VirtualModel::Exact).forward(s.phi).translation())).length(),
            1e-3f);
  for (const auto& cy : c.cylinders)
    if (cy.role == SceneRole::Rigid) {
      EXPECT_EQ(cy.color, palette::rigid);
    }
}

TEST(TrussScene, ActuatorColourFollowsTheMarginOfTheMeasuredLength) {
  const auto m = test::sers();
  ConsoleState s = test::startState();
  TrussScene scene(m);
  for (const auto& cy : scene.build(s, {}, {}).cylinders)
    if (cy.role == SceneRole::Actuator) {
      EXPECT_EQ(cy.color, palette::actuatorGreen);
    }
  // Put L32 (real index 7) 2 % of its range above the minimum: red; L31 at 10 %: amber.
  const int l32 = m->realIndex("L32"), l31 = m->realIndex("L31");
  ASSERT_GE(l32, 0);
  ASSERT_GE(l31, 0);
  s.realMeasured[l32] = m->realMin()[l32] + 0.02 * (m->realMax()[l32] - m->realMin()[l32]);
  s.realMeasured[l31] = m->realMin()[l31] + 0.10 * (m->realMax()[l31] - m->realMin()[l31]);
  int red = 0, amber = 0;
  for (const auto& cy : scene.build(s, {}, {}).cylinders) {
    if (cy.role != SceneRole::Actuator) continue;
    if (cy.realIndex == l32) {
      EXPECT_EQ(cy.color, palette::actuatorRed);
    }
    if (cy.realIndex == l31) {
      EXPECT_EQ(cy.color, palette::actuatorAmber);
    }
    red += cy.color == palette::actuatorRed;
    amber += cy.color == palette::actuatorAmber;
  }
  EXPECT_EQ(red, 1);
  EXPECT_EQ(amber, 1);
}

TEST(TrussScene, OverlaysAppearOnlyWhenEnabled) {
  const auto m = test::sers();
  ConsoleState s = test::startState();
  s.cell.obstacles.push_back(SphereObstacle{Eigen::Vector3d(150, 40, 0), 10.0});
  Pose box = Pose::Identity();
  box.translation() = Eigen::Vector3d(100, -50, 0);
  s.cell.obstacles.push_back(BoxObstacle{box, Eigen::Vector3d(10, 10, 20)});
  s.frame = ControlFrame::user(Pose::Identity());
  s.frameName = "u1";
  std::vector<Eigen::Vector3d> path = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  std::vector<Pose> wps(2, Pose::Identity());
  TrussScene scene(m);
  auto count = [](const SceneContent& c, SceneRole r) {
    int n = 0;
    for (const auto& cy : c.cylinders) n += cy.role == r;
    for (const auto& sp : c.spheres) n += sp.role == r;
    for (const auto& b : c.boxes) n += b.role == r;
    return n;
  };
  SceneContent on = scene.build(s, path, wps);
  EXPECT_GT(count(on, SceneRole::Ghost), 3);
  EXPECT_GT(count(on, SceneRole::GhostAxis), 3);
  EXPECT_EQ(count(on, SceneRole::FrameAxis), 9);  // {B}, {P} and the user {F}
  EXPECT_EQ(count(on, SceneRole::Path), 2);
  EXPECT_EQ(count(on, SceneRole::Waypoint), 2);
  EXPECT_EQ(count(on, SceneRole::Obstacle), 2);
  EXPECT_GT(count(on, SceneRole::Grid), 4);
  scene.options = SceneOptions{false, false, false, false, false, false};
  SceneContent off = scene.build(s, path, wps);
  for (SceneRole r : {SceneRole::Ghost, SceneRole::FrameAxis, SceneRole::Path, SceneRole::Waypoint,
                      SceneRole::Obstacle, SceneRole::Grid})
    EXPECT_EQ(count(off, r), 0);
  EXPECT_EQ(count(off, SceneRole::Actuator), 6);  // the truss itself is always drawn
  EXPECT_DOUBLE_EQ(scene.gridSpacing(), 24.0);
}

TEST(PathTrail, DecimatesAndBoundsItsLength) {
  PathTrail t(0.5, 100);
  for (int i = 0; i < 1000; ++i) t.add(Eigen::Vector3d(i * 0.1, 0, 0));
  EXPECT_LE(t.points().size(), 101u);
  EXPECT_NEAR(t.points().back().x(), 99.5, 0.51);
  EXPECT_NEAR(t.points().front().x(), 0.0, 1e-12);  // the start of the path is kept
}

TEST(CameraRig, TargetProjectsToTheCentre) {
  CameraRig rig;
  rig.target = QVector3D(10, 20, 30);
  rig.aspect = 800.0f / 600.0f;
  for (ViewPreset p : {ViewPreset::Iso, ViewPreset::Top, ViewPreset::Side, ViewPreset::Front}) {
    rig.setPreset(p);
    const auto q = rig.project(rig.target, 800, 600);
    ASSERT_TRUE(q) << toString(p);
    EXPECT_NEAR(q->x(), 400, 1e-2) << toString(p);
    EXPECT_NEAR(q->y(), 300, 1e-2) << toString(p);
  }
}

TEST(CameraRig, PresetsLookWhereTheySay) {
  CameraRig rig;
  rig.aspect = 1.0f;
  rig.setPreset(ViewPreset::Top);
  // Top: +x to the right, +y up on screen.
  auto o = *rig.project({0, 0, 0}, 500, 500), px = *rig.project({10, 0, 0}, 500, 500),
       py = *rig.project({0, 10, 0}, 500, 500);
  EXPECT_GT(px.x(), o.x() + 1);
  EXPECT_NEAR(px.y(), o.y(), 1e-2);
  EXPECT_LT(py.y(), o.y() - 1);
  rig.setPreset(ViewPreset::Side);
  // Side: +x to the right, +z up.
  o = *rig.project({0, 0, 0}, 500, 500);
  px = *rig.project({10, 0, 0}, 500, 500);
  auto pz = *rig.project({0, 0, 10}, 500, 500);
  EXPECT_GT(px.x(), o.x() + 1);
  EXPECT_LT(pz.y(), o.y() - 1);
  EXPECT_NEAR(pz.x(), o.x(), 1e-2);
  // Behind the camera: no projection.
  EXPECT_FALSE(rig.project(rig.position() + (rig.position() - rig.target), 500, 500));
}

TEST(CameraRig, FitKeepsTheBoxInsideTheViewport) {
  const QVector3D mn(-20, -30, -10), mx(230, 25, 40);
  for (float aspect : {0.5f, 1.0f, 2.5f}) {
    CameraRig rig;
    rig.aspect = aspect;
    rig.setPreset(ViewPreset::Iso);
    rig.fit(mn, mx);
    const int w = static_cast<int>(600 * aspect), h = 600;
    for (int k = 0; k < 8; ++k) {
      const QVector3D c(k & 1 ? mx.x() : mn.x(), k & 2 ? mx.y() : mn.y(), k & 4 ? mx.z() : mn.z());
      const auto q = rig.project(c, w, h);
      ASSERT_TRUE(q);
      EXPECT_GE(q->x(), 0);
      EXPECT_LE(q->x(), w);
      EXPECT_GE(q->y(), 0);
      EXPECT_LE(q->y(), h);
    }
  }
}

TEST(CameraRig, OrbitPanZoom) {
  CameraRig rig;
  rig.aspect = 1.0f;
  const float d0 = rig.distance;
  rig.zoom(2);
  EXPECT_LT(rig.distance, d0);
  rig.zoom(-2);
  EXPECT_NEAR(rig.distance, d0, d0 * 1e-4f);
  const float az = rig.azimuth;
  rig.orbit(100, 0);
  EXPECT_NE(rig.azimuth, az);
  rig.orbit(0, 10000);
  EXPECT_LE(rig.elevation, 90.0f);
  // A pan by (dx, 0) pixels moves the old target dx pixels to the right on screen... i.e. the
  // point under the cursor follows the cursor.
  rig.setPreset(ViewPreset::Iso);
  const QVector3D old = rig.target;
  rig.pan(50, 0, 500);
  const auto q = *rig.project(old, 500, 500);
  EXPECT_NEAR(q.x(), 250 + 50, 1.0);
  EXPECT_NEAR(q.y(), 250, 1.0);
}

namespace {
// The distance of the segment a-b to a sphere, computed here from the segment's closest point.
double segmentToSphere(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                       double r) {
  const Eigen::Vector3d d = b - a;
  const double t = std::clamp((c - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (a + t * d - c).norm() - r;
}
}  // namespace

TEST(TrussScene, MembersNearTheCellTakeProximityColours) {
  const auto m = test::sers();
  ConsoleState s = test::startState();
  const TrussGeometry g = m->geometry(s.phi);
  // A sphere 1.5 in from the middle of a rigid member (under the 2 in minimum: red) and one
  // 3 in from the middle of a batten (under twice the minimum: amber), each pushed out along a
  // direction perpendicular to its member.
  int rigid = -1, batten = -1;
  for (std::size_t k = 0; k < g.members.size(); ++k) {
    if (g.members[k].kind == MemberKind::Rigid && rigid < 0) rigid = static_cast<int>(k);
    if (g.members[k].kind == MemberKind::Actuator) batten = static_cast<int>(k);
  }
  ASSERT_GE(rigid, 0);
  ASSERT_GE(batten, 0);
  auto beside = [&](int k, double gap, double radius) {
    const Eigen::Vector3d a = g.nodes[static_cast<std::size_t>(g.members[k].a)];
    const Eigen::Vector3d b = g.nodes[static_cast<std::size_t>(g.members[k].b)];
    const Eigen::Vector3d out = (b - a).cross(Eigen::Vector3d::UnitZ()).normalized();
    return SphereObstacle{0.5 * (a + b) + out * (gap + radius), radius};
  };
  s.cell.obstacles = {beside(rigid, 1.5, 3.0), beside(batten, 3.0, 2.0)};
  s.cell.names = {"valve", "flange"};
  s.clearance = 2.0;
  TrussScene scene(m);
  const SceneContent c = scene.build(s, {}, {});
  int red = 0, amber = 0, members = 0;
  for (const auto& cy : c.cylinders) {
    if (cy.member < 0) continue;
    ++members;
    const TrussMember& mem = g.members[static_cast<std::size_t>(cy.member)];
    const Eigen::Vector3d a = g.nodes[static_cast<std::size_t>(mem.a)];
    const Eigen::Vector3d b = g.nodes[static_cast<std::size_t>(mem.b)];
    double d = std::numeric_limits<double>::infinity();
    for (const auto& o : s.cell.obstacles) {
      const auto& sp = std::get<SphereObstacle>(o);
      d = std::min(d, segmentToSphere(a, b, sp.centre, sp.radius));
    }
    EXPECT_NEAR(cy.clearance, d, 1e-3) << "member " << cy.member;
    // Members within a hair of a threshold could fall either way in floating point.
    if (std::abs(d - 2.0) < 1e-3 || std::abs(d - 4.0) < 1e-3) continue;
    if (d < 2.0) {
      ++red;
      EXPECT_EQ(cy.color, palette::actuatorRed) << "member " << cy.member << " at " << d;
    } else if (d < 4.0) {
      ++amber;
      EXPECT_EQ(cy.color, palette::actuatorAmber) << "member " << cy.member << " at " << d;
    } else if (mem.kind == MemberKind::Actuator) {
      EXPECT_EQ(cy.color, palette::actuatorGreen) << "member " << cy.member << " at " << d;
    } else {
      EXPECT_TRUE(cy.color == palette::rigid || cy.color == palette::nodeOffset)
          << "member " << cy.member << " at " << d;
    }
  }
  EXPECT_EQ(members, static_cast<int>(g.members.size()));
  EXPECT_GE(red, 1);
  EXPECT_GE(amber, 1);
  // Without the cell, the same truss has no proximity colour at all.
  s.cell = {};
  for (const auto& cy : scene.build(s, {}, {}).cylinders)
    if (cy.role == SceneRole::Rigid) {
      EXPECT_EQ(cy.color, palette::rigid);
    }
}

TEST(ClearanceBand, TwiceTheMinimumIsAmberTheMinimumIsRed) {
  EXPECT_EQ(clearanceBand(4.01, 2.0), MarginBand::Green);
  EXPECT_EQ(clearanceBand(3.99, 2.0), MarginBand::Amber);
  EXPECT_EQ(clearanceBand(2.0, 2.0), MarginBand::Amber);
  EXPECT_EQ(clearanceBand(1.99, 2.0), MarginBand::Red);
  EXPECT_EQ(clearanceBand(-1.0, 2.0), MarginBand::Red);
  EXPECT_EQ(clearanceBand(std::numeric_limits<double>::infinity(), 2.0), MarginBand::Green);
}
