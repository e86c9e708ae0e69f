// The waypoint list, the strip charts, the hub and the 3D scene model, each alone against the
// fake console: what they send while a button is held, and what they show of a scripted state.
#include "view_fixture.hpp"

#include "vgt/widgets/charts_panel.hpp"
#include "vgt/widgets/truss_scene.hpp"
#include "vgt/widgets/waypoint_table.hpp"
#include "vgt/widgets/waypoints_panel.hpp"

#include <QChart>
#include <QChartView>
#include <QLabel>
#include <QLineEdit>
#include <QLineSeries>
#include <QListWidget>
#include <QPushButton>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QValueAxis>

#include <cmath>
#include <set>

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

// Type `text` into the editor of the table's cell and press Enter, as the operator does.
void typeInto(QTableWidget* table, int row, int column, const QString& text) {
  QTableWidgetItem* item = table->item(row, column);
  ASSERT_TRUE(item);
  table->setCurrentItem(item);
  table->editItem(item);
  auto* editor = table->viewport()->findChild<QLineEdit*>();
  ASSERT_TRUE(editor) << "no editor for column " << column;
  editor->selectAll();
  QTest::keyClicks(editor, text);
  QTest::keyClick(editor, Qt::Key_Return);
  QCoreApplication::processEvents();
  QCoreApplication::sendPostedEvents(nullptr, QEvent::DeferredDelete);  // the closed editor
}

TEST_F(WaypointsView, TheTableShowsEachWaypointsTargetPoseSpeedAndDwell) {
  teachAt(0, 0.0);
  teachAt(1, 0.05);
  auto* table = panel->findChild<QTableWidget*>("waypointTable");
  ASSERT_TRUE(table);
  ASSERT_EQ(table->rowCount(), 2);
  for (int r = 0; r < 2; ++r) {
    const Waypoint& w = panel->program().waypoints[static_cast<std::size_t>(r)];
    ASSERT_TRUE(w.virtualJoints);
    EXPECT_EQ(table->item(r, WaypointTable::Name)->text().toStdString(), w.name);
    EXPECT_EQ(table->item(r, WaypointTable::Kind)->text(), "joints Phi");
    // {P} by forward kinematics of the taught Phi, in inches and degrees.
    const Pose p = m->chain(VirtualModel::Exact).forward(*w.virtualJoints);
    const QStringList xyz = table->item(r, WaypointTable::Position)->text().split(' ');
    ASSERT_EQ(xyz.size(), 3);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(xyz[k].toDouble(), p.translation()[k], 0.006);
    const QStringList rpy = table->item(r, WaypointTable::Rotation)->text().split(' ');
    ASSERT_EQ(rpy.size(), 3);
    const Eigen::Vector3d angles = rpyFromRotation(p.linear()) * 180.0 / M_PI;
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(rpy[k].toDouble(), angles[k], 0.06);
    EXPECT_EQ(table->item(r, WaypointTable::Speed)->text(), "50");
    EXPECT_EQ(table->item(r, WaypointTable::Dwell)->text(), "0");
  }
  // The two waypoints differ where the taught Phi did.
  EXPECT_NE(table->item(0, WaypointTable::Rotation)->text(),
            table->item(1, WaypointTable::Rotation)->text());
}

TEST_F(WaypointsView, SpeedAndDwellEditedInPlaceChangeTheProgramAndAreSavedWithIt) {
  teachAt(0, 0.0);
  teachAt(0, 0.05);
  auto* table = panel->findChild<QTableWidget*>("waypointTable");
  ASSERT_TRUE(table);
  bool dirty = false;
  QObject::connect(panel.get(), &WaypointsPanel::dirtyChanged, [&dirty](bool d) { dirty = d; });
  QTemporaryDir dir;
  ASSERT_TRUE(panel->save(dir.filePath("before.json")));
  ASSERT_FALSE(dirty);
  typeInto(table, 1, WaypointTable::Speed, "35");
  typeInto(table, 1, WaypointTable::Dwell, "2.5");
  EXPECT_DOUBLE_EQ(panel->program().waypoints[1].speed, 0.35);
  EXPECT_DOUBLE_EQ(panel->program().waypoints[1].dwell, 2.5);
  EXPECT_DOUBLE_EQ(panel->program().waypoints[0].speed, 0.5);  // the other one as it was
  EXPECT_DOUBLE_EQ(panel->program().waypoints[0].dwell, 0.0);
  EXPECT_TRUE(dirty);
  EXPECT_TRUE(panel->dirty());
  EXPECT_EQ(table->item(1, WaypointTable::Speed)->text(), "35");
  // Saved with the program, and read back by the core's parser.
  const QString file = dir.filePath("edited.json");
  ASSERT_TRUE(panel->save(file));
  EXPECT_FALSE(panel->dirty());
  const Program back = loadProgramFile(file.toStdString(), *m);
  ASSERT_EQ(back.waypoints.size(), 2U);
  EXPECT_DOUBLE_EQ(back.waypoints[1].speed, 0.35);
  EXPECT_DOUBLE_EQ(back.waypoints[1].dwell, 2.5);
  EXPECT_DOUBLE_EQ(back.waypoints[0].speed, 0.5);
  // And a go-to moves at the edited speed.
  panel->setCurrentRow(1);
  fake.sent.clear();
  QTest::mousePress(push("wpGoTo"), Qt::LeftButton);
  QTest::mouseRelease(push("wpGoTo"), Qt::LeftButton);
  ASSERT_EQ(fake.sequence(), "MoveTo StopMotion");
  EXPECT_DOUBLE_EQ(fake.sent.front().target.speed, 0.35);
}

TEST_F(WaypointsView, ABadSpeedOrDwellIsRefusedWithTheReasonAndChangesNothing) {
  teachAt(0, 0.0);
  auto* table = panel->findChild<QTableWidget*>("waypointTable");
  ASSERT_TRUE(table);
  auto* status = panel->findChild<QLabel*>("wpStatus");
  ASSERT_TRUE(status);
  const struct {
    int column;
    const char* text;
  } bad[] = {{WaypointTable::Speed, "0"},    {WaypointTable::Speed, "101"},
             {WaypointTable::Speed, "fast"}, {WaypointTable::Speed, "nan"},
             {WaypointTable::Dwell, "-1"},   {WaypointTable::Dwell, "3601"},
             {WaypointTable::Dwell, "inf"},  {WaypointTable::Speed, "0.05"}};
  for (const auto& b : bad) {
    status->clear();
    typeInto(table, 0, b.column, b.text);
    EXPECT_DOUBLE_EQ(panel->program().waypoints[0].speed, 0.5) << b.text;
    EXPECT_DOUBLE_EQ(panel->program().waypoints[0].dwell, 0.0) << b.text;
    EXPECT_EQ(table->item(0, WaypointTable::Speed)->text(), "50") << b.text;
    EXPECT_EQ(table->item(0, WaypointTable::Dwell)->text(), "0") << b.text;
    EXPECT_NE(status->text().indexOf("refused"), -1)
        << b.text << ": " << status->text().toStdString();
    EXPECT_NE(status->text().indexOf(b.text), -1) << status->text().toStdString();
  }
  // The smallest speed the program format takes is taken.
  typeInto(table, 0, WaypointTable::Speed, "0.1");
  EXPECT_DOUBLE_EQ(panel->program().waypoints[0].speed, kMinWaypointSpeed);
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
  // min, max, the joints, the clearance and the minimum clearance
  ASSERT_EQ(series.size(), static_cast<qsizetype>(2 + shown.size() + 2));
  for (std::size_t k = 0; k < shown.size(); ++k) {
    auto* line = static_cast<QLineSeries*>(series[static_cast<qsizetype>(2 + k)]);
    EXPECT_EQ(line->name().toStdString(), m->realNames()[static_cast<std::size_t>(shown[k])]);
    ASSERT_EQ(line->count(), 2);
    EXPECT_NEAR(line->at(1).y(), fraction[k], 1e-12);
    // The time axis ends at now: the latest sample at 0 s, the one before 0.5 s earlier.
    EXPECT_DOUBLE_EQ(line->at(1).x(), 0.0);
    EXPECT_DOUBLE_EQ(line->at(0).x(), -0.5);
  }
  auto* axis = static_cast<QValueAxis*>(view->chart()->axes(Qt::Horizontal).front());
  EXPECT_DOUBLE_EQ(axis->max(), 0.0);
  EXPECT_DOUBLE_EQ(axis->min(), -30.0);  // the default window
  // Every line has a colour of its own: the two limits too.
  std::set<QRgb> colours;
  for (QAbstractSeries* a : series) {
    auto* line = static_cast<QLineSeries*>(a);
    if (line->name() != "min clearance") colours.insert(line->pen().color().rgb());
  }
  EXPECT_EQ(colours.size(), static_cast<std::size_t>(series.size() - 1)) << "colours repeat";
  EXPECT_NE(static_cast<QLineSeries*>(series[0])->pen().color(),
            static_cast<QLineSeries*>(series[1])->pen().color());
}

TEST_F(ChartsView, TheClearanceChannelPlotsTheNearestDistanceAgainstTheMinimum) {
  ChartsPanel charts(m);
  QObject::connect(hub.get(), &ConsoleHub::stateChanged, &charts, &ChartsPanel::setState);
  auto* view = charts.findChild<QChartView*>("chartView");
  ASSERT_TRUE(view);
  QLineSeries* clearance = nullptr;
  QLineSeries* minimum = nullptr;
  for (QAbstractSeries* a : view->chart()->series()) {
    if (a->name() == "clearance") clearance = static_cast<QLineSeries*>(a);
    if (a->name() == "min clearance") minimum = static_cast<QLineSeries*>(a);
  }
  ASSERT_TRUE(clearance);
  ASSERT_TRUE(minimum);
  ConsoleState s = fake.state;
  serve(s);  // no cell: nothing to plot
  EXPECT_EQ(clearance->count(), 0);
  s.cell.obstacles.push_back(SphereObstacle{Eigen::Vector3d(150, 40, 0), 10.0});
  s.clearance = 3.0;
  s.nearest.member = 4;
  s.nearest.obstacle = 0;
  for (double d : {9.0, 6.5, 2.5}) {
    s.nearest.distance = d;
    serve(s);
  }
  ASSERT_EQ(clearance->count(), 3);
  EXPECT_DOUBLE_EQ(clearance->at(0).y(), 9.0);
  EXPECT_DOUBLE_EQ(clearance->at(2).y(), 2.5);
  EXPECT_DOUBLE_EQ(clearance->at(2).x(), 0.0);
  EXPECT_DOUBLE_EQ(clearance->at(0).x(), -1.0);
  ASSERT_EQ(minimum->count(), 2);
  EXPECT_DOUBLE_EQ(minimum->at(0).y(), 3.0);
  EXPECT_DOUBLE_EQ(minimum->at(1).y(), 3.0);
  // Its own axis in inches, with the largest distance and the minimum on it.
  auto* axis = static_cast<QValueAxis*>(clearance->attachedAxes().back());
  EXPECT_LE(axis->min(), 0.0);
  EXPECT_GE(axis->max(), 9.0);
  // Unchecked, it leaves the chart.
  auto* list = charts.findChild<QListWidget*>("chartJoints");
  list->item(charts.clearanceRow())->setCheckState(Qt::Unchecked);
  for (QAbstractSeries* a : view->chart()->series()) EXPECT_NE(a->name(), "clearance");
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
