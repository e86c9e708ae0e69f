// The waypoint list, the strip charts, the hub and the 3D scene model, each alone against the
// fake console: what they send while a button is held, and what they show of a scripted state.
#include "view_fixture.hpp"

#include "vgt/widgets/charts_panel.hpp"
#include "vgt/widgets/truss_scene.hpp"
#include "vgt/widgets/waypoints_panel.hpp"

#include <QChart>
#include <QChartView>
#include <QLineSeries>
#include <QPushButton>

#include <cmath>

using namespace vgt;
using namespace vgt::gui;
using K = vgt::gui::test::SentCommand::Kind;

namespace {

class WaypointsView : public test::ViewTest {
 protected:
  void SetUp() override {
    ViewTest::SetUp();
    panel = std::make_unique<WaypointsPanel>(m, &fake);
    panel->confirm = [] { return WaypointsPanel::Choice::Discard; };
    QObject::connect(hub.get(), &ConsoleHub::stateChanged, panel.get(), &WaypointsPanel::setState);
    showActive(*panel);
    serve();
  }
  // Teach where the scripted state stands with joint `j` moved by `delta`.
  void teachAt(int j, double delta) {
    ConsoleState s = fake.state;
    s.phi[j] += delta;
    s.realCommanded = s.realMeasured = JointVector();
    JointVector real;
    ASSERT_EQ(m->virtualToReal(s.phi, real), KinematicsStatus::Ok);
    s.realCommanded = s.realMeasured = real;
    serve(s);
    panel->teach();
  }
  QPushButton* push(const char* name) const { return panel->findChild<QPushButton*>(name); }
  std::unique_ptr<WaypointsPanel> panel;
};

TEST_F(WaypointsView, GoToHeldSendsTheWaypointsTargetRefreshesAndStopsOnRelease) {
  teachAt(0, 0.0);
  teachAt(0, 0.05);
  ASSERT_EQ(panel->program().waypoints.size(), 2U);
  const JointVector taught = fake.state.phi;
  panel->setCurrentRow(1);
  fake.sent.clear();
  QTest::mousePress(push("wpGoTo"), Qt::LeftButton);
  panel->tick();
  panel->tick();
  QTest::mouseRelease(push("wpGoTo"), Qt::LeftButton);
  ASSERT_EQ(fake.sequence(), "MoveTo RefreshHold RefreshHold StopMotion");
  const MoveTarget& t = fake.sent.front().target;
  const MoveTarget expected = panel->program().target(1);
  EXPECT_EQ(t.kind, expected.kind);
  if (t.kind == MoveTarget::Kind::Virtual) {
    EXPECT_TRUE(t.joints.isApprox(taught, 1e-12));
  }
  EXPECT_TRUE(t.joints.isApprox(expected.joints, 1e-12));
  EXPECT_DOUBLE_EQ(t.speed, 0.5);  // the default waypoint speed, 50 %
}

TEST_F(WaypointsView, PlayAndStepSendTheProgramFromTheSelectedWaypoint) {
  teachAt(0, 0.0);
  teachAt(0, 0.05);
  teachAt(0, 0.10);
  panel->setCurrentRow(1);
  fake.sent.clear();
  QTest::mousePress(push("wpPlay"), Qt::LeftButton);
  // While it plays, the list follows the waypoint being played.
  ConsoleState s = fake.state;
  s.mode = Mode::PlayingProgram;
  s.programIndex = 2;
  serve(s);
  EXPECT_EQ(panel->currentRow(), 2);
  QTest::mouseRelease(push("wpPlay"), Qt::LeftButton);
  ASSERT_EQ(fake.sequence(), "PlayProgram StopMotion");
  const test::SentCommand& play = fake.sent.front();
  ASSERT_TRUE(play.program);
  EXPECT_EQ(play.program->waypoints.size(), 3U);
  EXPECT_EQ(play.index, 1);
  EXPECT_FALSE(play.singleStep);
  // The runtime plays a copy: editing the list afterwards does not change it.
  panel->remove(0);
  EXPECT_EQ(play.program->waypoints.size(), 3U);

  fake.sent.clear();
  panel->setCurrentRow(0);
  QTest::mousePress(push("wpStep"), Qt::LeftButton);
  QTest::mouseRelease(push("wpStep"), Qt::LeftButton);
  ASSERT_EQ(fake.sequence(), "PlayProgram StopMotion");
  EXPECT_TRUE(fake.sent.front().singleStep);
  EXPECT_EQ(fake.sent.front().index, 0);
}

TEST_F(WaypointsView, AHoldWhoseButtonIsHiddenStopsWithTheReason) {
  teachAt(0, 0.0);
  fake.sent.clear();
  QTest::mousePress(push("wpPlay"), Qt::LeftButton);
  push("wpPlay")->hide();
  panel->tick();
  panel->tick();
  ASSERT_EQ(fake.sequence(), "PlayProgram HoldLost");
  EXPECT_EQ(fake.latest()->text.rfind("program stopped: ", 0), 0U) << fake.latest()->text;
}

// ---------------------------------------------------------------------------------------------

using ChartsView = test::ViewTest;
using HubView = test::ViewTest;
using SceneView = test::ViewTest;

TEST_F(ChartsView, ChartsPlotEachShownJointAsAFractionOfItsRange) {
  ChartsPanel charts(m);
  QObject::connect(hub.get(), &ConsoleHub::stateChanged, &charts, &ChartsPanel::setState);
  auto* view = charts.findChild<QChartView*>("chartView");
  ASSERT_TRUE(view);
  ConsoleState s = fake.state;
  const double fraction[] = {0.25, 0.5, 0.9};
  std::vector<int> shown;  // by default the last three linear actuators
  for (int j = m->realDof() - 3; j < m->realDof(); ++j)
    if (!m->realIsAngle(j)) shown.push_back(j);
  ASSERT_FALSE(shown.empty());
  for (std::size_t k = 0; k < shown.size(); ++k) {
    const int j = shown[k];
    s.realMeasured[j] = m->realMin()[j] + fraction[k] * (m->realMax()[j] - m->realMin()[j]);
  }
  serve(s);
  serve(s);
  const auto series = view->chart()->series();
  ASSERT_EQ(series.size(), static_cast<qsizetype>(2 + shown.size()));  // min, max, the joints
  for (std::size_t k = 0; k < shown.size(); ++k) {
    auto* line = static_cast<QLineSeries*>(series[static_cast<qsizetype>(2 + k)]);
    EXPECT_EQ(line->name().toStdString(), m->realNames()[static_cast<std::size_t>(shown[k])]);
    ASSERT_EQ(line->count(), 2);
    EXPECT_NEAR(line->at(1).y(), fraction[k], 1e-12);
    EXPECT_DOUBLE_EQ(line->at(1).x(), fake.state.time);
  }
}

TEST_F(HubView, TheHubHandsOutEachSnapshotAndKeepsTheLastWhenBusy) {
  std::vector<double> seen;
  QObject::connect(hub.get(), &ConsoleHub::stateChanged,
                   [&seen](const ConsoleState& s) { seen.push_back(s.speedOverride); });
  ConsoleState s = fake.state;
  s.speedOverride = 0.3;
  serve(s);
  ASSERT_EQ(seen.size(), 1U);
  EXPECT_DOUBLE_EQ(seen.back(), 0.3);
  fake.busy = true;
  fake.state.speedOverride = 0.9;
  EXPECT_FALSE(hub->pump());
  EXPECT_EQ(seen.size(), 1U);
  EXPECT_DOUBLE_EQ(hub->state().speedOverride, 0.3);
  fake.busy = false;
  EXPECT_TRUE(hub->pump());
  EXPECT_DOUBLE_EQ(seen.back(), 0.9);
  EXPECT_TRUE(fake.sent.empty());  // reading the state sends nothing
}

TEST_F(SceneView, TheSceneDrawsEveryObstacleShapeOfTheState) {
  ConsoleState s = fake.state;
  s.cell.obstacles.push_back(SphereObstacle{Eigen::Vector3d(150, 40, 0), 10.0});
  Pose boxPose = Pose::Identity();
  boxPose.translation() = Eigen::Vector3d(100, -50, 0);
  boxPose.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  s.cell.obstacles.push_back(BoxObstacle{boxPose, Eigen::Vector3d(10, 5, 20)});
  s.cell.obstacles.push_back(
      CapsuleObstacle{Eigen::Vector3d(0, 80, 10), Eigen::Vector3d(60, 80, 10), 4.0});
  serve(s);
  TrussScene scene(m);
  const SceneContent c = scene.build(hub->state(), {}, {});
  std::vector<SceneSphere> spheres;
  std::vector<SceneCylinder> cylinders;
  std::vector<SceneBox> boxes;
  for (const auto& x : c.spheres)
    if (x.role == SceneRole::Obstacle) spheres.push_back(x);
  for (const auto& x : c.cylinders)
    if (x.role == SceneRole::Obstacle) cylinders.push_back(x);
  for (const auto& x : c.boxes)
    if (x.role == SceneRole::Obstacle) boxes.push_back(x);
  // The sphere, and the capsule as its segment closed by a sphere at each end.
  ASSERT_EQ(spheres.size(), 3U);
  EXPECT_EQ(spheres[0].center, QVector3D(150, 40, 0));
  EXPECT_FLOAT_EQ(spheres[0].radius, 10.0f);
  EXPECT_EQ(spheres[1].center, QVector3D(0, 80, 10));
  EXPECT_EQ(spheres[2].center, QVector3D(60, 80, 10));
  EXPECT_FLOAT_EQ(spheres[2].radius, 4.0f);
  ASSERT_EQ(cylinders.size(), 1U);
  EXPECT_EQ(cylinders[0].a, QVector3D(0, 80, 10));
  EXPECT_EQ(cylinders[0].b, QVector3D(60, 80, 10));
  EXPECT_FLOAT_EQ(cylinders[0].radius, 4.0f);
  // The box: edge lengths along its own axes, turned 90 degrees about z.
  ASSERT_EQ(boxes.size(), 1U);
  EXPECT_EQ(boxes[0].center, QVector3D(100, -50, 0));
  EXPECT_EQ(boxes[0].size, QVector3D(20, 10, 40));
  const QVector3D xAxis = boxes[0].rotation.rotatedVector(QVector3D(1, 0, 0));
  EXPECT_NEAR(xAxis.x(), 0.0f, 1e-6f);
  EXPECT_NEAR(xAxis.y(), 1.0f, 1e-6f);
  for (const auto& x : spheres) EXPECT_EQ(x.color, palette::obstacle);
  // With the overlay off, none of them.
  scene.options.obstacles = false;
  const SceneContent off = scene.build(hub->state(), {}, {});
  for (const auto& x : off.spheres) EXPECT_NE(x.role, SceneRole::Obstacle);
  for (const auto& x : off.cylinders) EXPECT_NE(x.role, SceneRole::Obstacle);
}

TEST_F(SceneView, TheSceneColoursEachActuatorByItsMeasuredMargin) {
  ConsoleState s = fake.state;
  int red = -1;
  for (int j = 0; j < m->realDof() && red < 0; ++j)
    if (!m->realIsAngle(j)) red = j;
  ASSERT_GE(red, 0);
  // 1 % of its range above its minimum, measured (the command may differ).
  s.realMeasured[red] = m->realMin()[red] + 0.01 * (m->realMax()[red] - m->realMin()[red]);
  serve(s);
  TrussScene scene(m);
  const SceneContent c = scene.build(hub->state(), {}, {});
  int actuators = 0;
  for (const auto& cy : c.cylinders) {
    if (cy.role != SceneRole::Actuator) continue;
    ++actuators;
    const MarginBand band = marginBand(hub->state().realMeasured[cy.realIndex],
                                       m->realMin()[cy.realIndex], m->realMax()[cy.realIndex]);
    EXPECT_EQ(cy.color, bandColor(band)) << cy.realIndex;
    if (cy.realIndex == red) {
      EXPECT_EQ(cy.color, palette::actuatorRed);
    }
  }
  EXPECT_GT(actuators, 0);
}

}  // namespace
