// Widget tests: the real MainWindow and its docks, on the `offscreen` platform, driving the
// console's only backend, RuntimeConsole: vgt::Runtime with the resolved-rate controller and
// the simulated backend, in virtual time (nothing moves unless the test advances the clock,
// so every run is the same). Positions are checked against the core's kinematics computed
// here, independently of what the console reports.
#include "console_app.hpp"
#include "console_fixture.hpp"
#include "gui_test_support.hpp"

#include "vgt/atomic_file.hpp"
#include "vgt/hardware/sim_backend.hpp"
#include "vgt/runtime/resolved_rate_law.hpp"
#include "vgt/widgets/panels.hpp"
#include "vgt/widgets/truss_view.hpp"

#include <gtest/gtest.h>

#include <QAction>
#include <QApplication>
#include <QComboBox>
#include <QDir>
#include <QDoubleSpinBox>
#include <QFile>
#include <QListWidget>
#include <QPushButton>
#include <QSettings>
#include <QSpinBox>
#include <QTemporaryDir>
#include <QTest>
#include <QToolButton>

#include <cerrno>
#include <fstream>

using namespace vgt;
using namespace vgt::gui;

using test::Console;

TEST_F(Console, PressingPlusZMovesToolUpAndReleaseStops) {
  enableAt100();
  const Eigen::Vector3d p0 = p();
  QToolButton* plusZ = button("jog+z");
  ASSERT_NE(plusZ, nullptr);
  QTest::mousePress(plusZ, Qt::LeftButton);
  run(1.0);
  EXPECT_EQ(state().mode, Mode::Jogging);
  const Eigen::Vector3d p1 = p();
  EXPECT_GT(p1.z() - p0.z(), 6.0);  // 6.5 in/s at 100 % for 1 s, less the first cycles
  EXPECT_LT(p1.z() - p0.z(), 6.6);
  EXPECT_NEAR(p1.x(), p0.x(), 0.02);  // the other axes are held (drift correction)
  EXPECT_NEAR(p1.y(), p0.y(), 0.02);
  // What the console shows is the kinematics of what it commands: {P} = FK(Phi) and the
  // commanded lengths = module IK(Phi), both computed here; the drives follow within their lag.
  EXPECT_LT((p1 - fk(state().phi)).norm(), 1e-9);
  EXPECT_LT((state().realCommanded - ik(state().phi)).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((measuredP() - p1).norm(), 0.3);
  QTest::mouseRelease(plusZ, Qt::LeftButton);
  run(0.1);
  const Eigen::Vector3d p2 = p();
  run(1.0);
  EXPECT_EQ(state().mode, Mode::Enabled);
  EXPECT_EQ(state().stopReason, "released");
  EXPECT_LT((p() - p2).norm(), 1e-9);
  // At rest the measured lengths settle on the command (within the encoder's resolution).
  EXPECT_LT((state().realMeasured - state().realCommanded).cwiseAbs().maxCoeff(), 1e-3);
}

TEST_F(Console, DeadmanExpiryStopsAHeldJog) {
  enableAt100();
  QTest::mousePress(button("jog+z"), Qt::LeftButton);
  run(0.3);
  ASSERT_EQ(state().mode, Mode::Jogging);
  // The UI stops refreshing (frozen, or a lost release): the runtime stops on its own once
  // the last refresh is 150 ms old, not before.
  run(0.12, /*refresh=*/false);
  EXPECT_EQ(state().mode, Mode::Jogging);
  run(0.06, false);
  EXPECT_EQ(state().mode, Mode::Enabled);
  EXPECT_EQ(state().stopReason, "deadman released");
  const Eigen::Vector3d held = p();
  run(0.5, false);
  EXPECT_LT((p() - held).norm(), 1e-9);
  QTest::mouseRelease(button("jog+z"), Qt::LeftButton);
}

TEST_F(Console, ReleasingTheDeadmanKeyStopsAKeyboardJog) {
  enableAt100();
  const Eigen::Vector3d p0 = p();
  QWidget* target = window->trussView();
  QTest::keyPress(target, Qt::Key_E);  // +z without the deadman: nothing
  run(0.5);
  QTest::keyRelease(target, Qt::Key_E);
  EXPECT_LT((p() - p0).norm(), 1e-9);
  QTest::keyPress(target, Qt::Key_Space);
  QTest::keyPress(target, Qt::Key_E);
  run(0.5);
  EXPECT_GT(p().z() - p0.z(), 2.5);
  QTest::keyRelease(target, Qt::Key_Space);  // releasing the deadman stops at once
  run(0.06);
  EXPECT_EQ(state().mode, Mode::Enabled);
  const Eigen::Vector3d p1 = p();
  run(0.5);  // E is still held: nothing
  QTest::keyRelease(target, Qt::Key_E);
  EXPECT_LT((p() - p1).norm(), 1e-9);
  EXPECT_EQ(state().mode, Mode::Enabled);
}

TEST_F(Console, EStopHoldsUntilAcknowledgedAndReset) {
  enableAt100();
  QToolButton* plusZ = button("jog+z");
  QTest::mousePress(plusZ, Qt::LeftButton);
  run(0.5);
  window->consoleToolBar()->estopAction()->trigger();
  run(0.1);
  const Eigen::Vector3d held = p();
  const JointVector cmd = state().realCommanded;
  run(1.0);  // the jog button is still held and refreshed: nothing moves, nothing is sent
  EXPECT_EQ(state().mode, Mode::Fault);
  EXPECT_TRUE(state().estopLatched);
  EXPECT_LT((p() - held).norm(), 1e-9);
  EXPECT_EQ(state().realCommanded, cmd);
  EXPECT_NE(window->status()->text().indexOf("FAULT: E-stop"), -1)
      << window->status()->text().toStdString();
  QTest::mouseRelease(plusZ, Qt::LeftButton);
  // Enable and reset are refused while the fault is unacknowledged.
  EXPECT_FALSE(window->events()->resetEnabled());
  rc->reset();  // as if the shortcut got through: refused with a reason
  window->consoleToolBar()->enableAction()->trigger();
  run(0.1);
  EXPECT_EQ(state().mode, Mode::Fault);
  EXPECT_TRUE(logged("reset refused: acknowledge every fault first"));
  push("ackFaults")->click();
  run(0.1);
  EXPECT_TRUE(window->events()->resetEnabled());
  push("resetFaults")->click();
  run(0.1);
  EXPECT_EQ(state().mode, Mode::Disabled);
  EXPECT_FALSE(state().estopLatched);
  QTest::mousePress(plusZ, Qt::LeftButton);  // disabled: still nothing moves
  run(0.5);
  QTest::mouseRelease(plusZ, Qt::LeftButton);
  EXPECT_LT((p() - held).norm(), 1e-3);
  EXPECT_TRUE(logged("jog refused"));
  // Enabled again: the first command is where the drives are (no jump), then it jogs.
  window->consoleToolBar()->enableAction()->trigger();
  run(0.02);
  EXPECT_LT((state().realCommanded - state().realMeasured).cwiseAbs().maxCoeff(), 1e-9);
  QTest::mousePress(plusZ, Qt::LeftButton);
  run(0.5);
  QTest::mouseRelease(plusZ, Qt::LeftButton);
  EXPECT_GT(p().z() - held.z(), 2.0);
}

TEST_F(Console, ADriveFaultHoldsAndSaysWhich) {
  auto* sim = dynamic_cast<SimBackend*>(&rc->backend());
  ASSERT_NE(sim, nullptr);
  enableAt100();
  QTest::mousePress(button("jog+z"), Qt::LeftButton);
  run(0.5);
  const int l22 = m().realIndex("L22");
  sim->injectDriveFault(l22);
  run(0.06);
  EXPECT_EQ(state().mode, Mode::Fault);
  const Eigen::Vector3d held = p();
  run(0.5);  // still held and refreshed
  QTest::mouseRelease(button("jog+z"), Qt::LeftButton);
  EXPECT_LT((p() - held).norm(), 1e-9);
  EXPECT_NE(state().faultReason.find("L22: drive fault"), std::string::npos) << state().faultReason;
  EXPECT_NE(window->status()->text().indexOf("L22: drive fault"), -1)
      << window->status()->text().toStdString();
  EXPECT_FALSE(window->events()->resetEnabled());  // the operator must see it first
  push("ackFaults")->click();
  run(0.05);
  push("resetFaults")->click();
  run(0.1);
  window->consoleToolBar()->enableAction()->trigger();
  run(0.05);
  EXPECT_EQ(state().mode, Mode::Enabled);
  jog("jog+z", 0.5);
  EXPECT_GT(p().z() - held.z(), 2.0);
}

TEST_F(Console, UncontrollableAxisIsDisabledWithAReason) {
  // SERS does not control rotation about x_P: in {P} the rx buttons are disabled.
  EXPECT_TRUE(button("jog+rx")->isEnabled());  // in {B} its followable part still moves
  rc->setJogFrame(ControlFrame::tool(), "tool");
  run(0.05);
  EXPECT_FALSE(button("jog+rx")->isEnabled());
  EXPECT_FALSE(button("jog-rx")->isEnabled());
  EXPECT_NE(button("jog+rx")->toolTip().indexOf("not controlled"), -1);
  EXPECT_TRUE(button("jog+ry")->isEnabled());
  // In {B}, a command with a part the task cannot follow shows that part.
  rc->setJogFrame(ControlFrame::base(), "base");
  enableAt100();
  QTest::mousePress(button("jog+rx"), Qt::LeftButton);
  run(0.2);
  EXPECT_GT(state().unfollowed.norm(), 1e-3);
  QTest::mouseRelease(button("jog+rx"), Qt::LeftButton);
}

TEST_F(Console, JogToALimitStopsAndSaysWhich) {
  enableAt100();
  QTest::mousePress(button("jog+z"), Qt::LeftButton);
  for (int i = 0; i < 200 && state().stopReason.empty(); ++i) run(0.1);
  const Eigen::Vector3d atLimit = p();
  run(0.5);  // still held: it stays at the limit
  EXPECT_LT((p() - atLimit).norm(), 1e-6);
  QTest::mouseRelease(button("jog+z"), Qt::LeftButton);
  run(0.1);
  // "L32 min" (the release does not overwrite why it stopped): that joint's command sits on
  // that limit, checked against the description.
  const std::string why = state().stopReason;
  const auto space = why.rfind(' ');
  ASSERT_NE(space, std::string::npos) << why;
  const int j = m().realIndex(why.substr(0, space));
  ASSERT_GE(j, 0) << why;
  const bool atMax = why.substr(space + 1) == "max";
  EXPECT_NEAR(state().realCommanded[j], atMax ? m().realMax()[j] : m().realMin()[j], 0.05) << why;
  EXPECT_TRUE(logged("limit reached: " + why)) << why;
}

TEST_F(Console, LimitModeNullSpaceAndObstaclesReachTheController) {
  auto* limits = window->findChild<QComboBox*>("limitMode");
  auto* ns = window->findChild<QComboBox*>("nullSpace");
  auto* gain = window->findChild<QDoubleSpinBox*>("nullSpaceGain");
  ASSERT_TRUE(limits && ns && gain);
  const ControllerSettings& cs = rc->law().controller().settings();
  EXPECT_EQ(cs.limits.mode, vgt::LimitMode::Stop);  // what the toolbar shows at start
  limits->setCurrentIndex(limits->findText("sns"));
  ns->setCurrentIndex(ns->findText("limits"));
  gain->setValue(0.35);
  rc->setCell({{SphereObstacle{Eigen::Vector3d(150, 60, 0), 12.0}}, {"tank"}}, "");
  enableAt100();  // chosen while disabled, taken over by the controller at the enable
  EXPECT_EQ(cs.limits.mode, vgt::LimitMode::Sns);
  EXPECT_DOUBLE_EQ(cs.nullspace.limits, 0.35);
  EXPECT_DOUBLE_EQ(cs.nullspace.ones, 0.0);
  ASSERT_EQ(cs.obstacles.size(), 1U);
  EXPECT_DOUBLE_EQ(distanceToObstacle(cs.obstacles[0], Eigen::Vector3d(150, 60, 20)), 8.0);
}

TEST_F(Console, TeachThenGoToArrives) {
  enableAt100();
  WaypointsPanel* wp = window->waypoints();
  wp->teach("home");
  ASSERT_EQ(wp->program().waypoints.size(), 1u);
  const Waypoint taught = wp->program().waypoints[0];
  ASSERT_TRUE(taught.virtualJoints && taught.realJoints && taught.pose);
  // What was taught is the present state, by the core's own kinematics.
  EXPECT_LT((fk(*taught.virtualJoints) - p()).norm(), 1e-9);
  jog("jog+z", 1.5);
  jog("jog+y", 1.5);
  ASSERT_GT((p() - taught.pose->translation()).norm(), 5.0);
  wp->setCurrentRow(0);
  holdUntil("wpGoTo", "target reached");
  run(0.2);  // the drives settle
  EXPECT_EQ(state().stopReason, "target reached");
  EXPECT_LT((state().phi - *taught.virtualJoints).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((p() - fk(*taught.virtualJoints)).norm(), 1e-3);
  EXPECT_LT((p() - taught.pose->translation()).norm(), 1e-3);
  // The drives have settled there: measured lengths = module IK of the taught Phi.
  EXPECT_LT((state().realMeasured - ik(*taught.virtualJoints)).cwiseAbs().maxCoeff(), 2e-3);
}

TEST_F(Console, GoToStopsWhenReleased) {
  enableAt100();
  WaypointsPanel* wp = window->waypoints();
  wp->teach("home");
  jog("jog+z", 2.0);
  wp->setCurrentRow(0);
  window->findChild<QSpinBox*>("override")->setValue(20);  // the way back takes a few seconds
  QTest::mousePress(push("wpGoTo"), Qt::LeftButton);
  run(0.5);
  ASSERT_EQ(state().mode, Mode::MovingToTarget);
  QTest::mouseRelease(push("wpGoTo"), Qt::LeftButton);
  run(0.1);
  const Eigen::Vector3d stopped = p();
  run(1.0);
  EXPECT_LT((p() - stopped).norm(), 1e-9);
  EXPECT_GT((p() - wp->program().waypoints[0].pose->translation()).norm(), 1.0);
}

TEST_F(Console, PlayGoesThroughTheWaypointsInOrder) {
  enableAt100();
  WaypointsPanel* wp = window->waypoints();
  wp->teach("A");
  jog("jog+z", 1.0);
  wp->teach("B");
  jog("jog-y", 1.0);
  ASSERT_EQ(wp->program().waypoints.size(), 2u);
  wp->setCurrentRow(0);
  holdUntil("wpPlay", "program finished");
  EXPECT_EQ(state().stopReason, "program finished");
  EXPECT_TRUE(logged("waypoint 1/2 \"A\""));
  EXPECT_TRUE(logged("waypoint 2/2 \"B\""));
  EXPECT_LT((p() - fk(*wp->program().waypoints[1].virtualJoints)).norm(), 1e-3);
}

TEST_F(Console, SaveLoadAndMalformedPrograms) {
  enableAt100();
  WaypointsPanel* wp = window->waypoints();
  wp->teach();
  jog("jog+z", 1.0);
  wp->teach();
  wp->rename(1, "above");
  EXPECT_TRUE(wp->dirty());
  QTemporaryDir dir;
  const QString path = dir.filePath("prog.json");
  QString err;
  ASSERT_TRUE(wp->save(path, &err)) << err.toStdString();
  EXPECT_FALSE(wp->dirty());
  const Program saved = wp->program();
  auto bytes = [](const QString& f) {
    QFile in(f);
    return in.open(QIODevice::ReadOnly) ? in.readAll() : QByteArray();
  };
  const QByteArray onDisk = bytes(path);
  ASSERT_FALSE(onDisk.isEmpty());

  // Load into a fresh panel: the same program (round trip through the file).
  WaypointsPanel other(test::sers(), session.backend.get());
  ASSERT_TRUE(other.load(path, &err)) << err.toStdString();
  ASSERT_EQ(other.program().waypoints.size(), 2u);
  EXPECT_EQ(other.program().waypoints[1].name, "above");
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_LT((*other.program().waypoints[i].virtualJoints - *saved.waypoints[i].virtualJoints)
                  .cwiseAbs()
                  .maxCoeff(),
              1e-9);
    EXPECT_LT((*other.program().waypoints[i].realJoints - *saved.waypoints[i].realJoints)
                  .cwiseAbs()
                  .maxCoeff(),
              1e-9);
    EXPECT_DOUBLE_EQ(other.program().waypoints[i].speed, saved.waypoints[i].speed);
  }

  // Malformed files are refused with the file, the field and the reason, and the program in
  // the panel is kept as it was.
  auto write = [&](const char* name, const std::string& text) {
    const QString f = dir.filePath(name);
    std::ofstream(f.toStdString()) << text;
    return f;
  };
  auto refused = [&](const char* name, const std::string& text, const char* field,
                     const char* reason) {
    EXPECT_FALSE(other.load(write(name, text), &err)) << name;
    EXPECT_NE(err.indexOf(name), -1) << err.toStdString();
    EXPECT_NE(err.indexOf(field), -1) << err.toStdString();
    EXPECT_NE(err.indexOf(reason), -1) << err.toStdString();
  };
  const std::string head =
      R"({"format":"vgt-program","version":1,"manipulator":"sers-8dof","waypoints":)";
  refused("bad.json", "{not json", ": /:", "not valid JSON");
  refused("v9.json",
          R"({"format":"vgt-program","version":9,"manipulator":"sers-8dof","waypoints":[]})",
          "/version", "unsupported version 9");
  refused("dof.json", head + R"([{"name":"a","virtual":[0,1,0]}]})", "/waypoints/0/virtual",
          "expected 8 virtual joints");
  refused("limits.json", head + R"([{"name":"a","virtual":[0,1,0,0,30,0,0,20.72]}]})",
          "/waypoints/0/virtual", "outside its limits");
  refused("speed.json", head + R"([{"name":"a","virtual":[0,1,0,0,26.64,0,0,20.72],"speed":2}]})",
          "/waypoints/0/speed", "(0, 1]");
  refused("other.json",
          R"({"format":"vgt-program","version":1,"manipulator":"planar-12dof","waypoints":[]})",
          "/manipulator", "planar-12dof");
  ASSERT_EQ(other.program().waypoints.size(), 2u);
  EXPECT_EQ(other.program().waypoints[1].name, "above");
  EXPECT_FALSE(other.dirty());

  // A save that fails leaves the saved file as it was (atomic: the old file is replaced only
  // by a complete new one). Here the disk fills up while the new content is written.
  wp->rename(0, "start");
  ASSERT_TRUE(wp->dirty());
  vgt::detail::setSaveFaultHook(
      [](vgt::detail::SaveStep step) { return step == vgt::detail::SaveStep::Write ? ENOSPC : 0; });
  const bool savedNow = wp->save(path, &err);
  vgt::detail::setSaveFaultHook(nullptr);
  EXPECT_FALSE(savedNow);
  EXPECT_NE(err.indexOf("No space left"), -1) << err.toStdString();
  EXPECT_NE(err.indexOf("prog.json"), -1) << err.toStdString();
  EXPECT_TRUE(wp->dirty());  // still unsaved: nothing pretends otherwise
  EXPECT_EQ(bytes(path), onDisk);
  EXPECT_FALSE(wp->save(dir.filePath("missing-dir/prog.json"), &err));
  EXPECT_NE(err.indexOf("missing-dir"), -1) << err.toStdString();
}

TEST_F(Console, UnsavedChangesAreNeverLostSilently) {
  window->waypoints()->teach();
  ASSERT_TRUE(window->waypoints()->dirty());
  choice = WaypointsPanel::Choice::Cancel;
  EXPECT_FALSE(window->close());  // the operator cancelled: the window stays
  EXPECT_TRUE(window->isVisible());
  choice = WaypointsPanel::Choice::Discard;
  EXPECT_TRUE(window->close());
}

TEST_F(Console, WholeWindowScreenshot) {
  enableAt100();
  window->waypoints()->teach("start");
  jog("jog+z", 2.0);
  run(0.2);
  window->trussView()->fit();
  QCoreApplication::processEvents();
  const QImage img = window->grab().toImage();
  EXPECT_EQ(img.size(), QSize(1280, 800))
      << "the docks' minimum sizes widen the window: " << window->minimumSizeHint().width()
      << " px";
  // The truss is drawn in the central view (2D renderer here): actuators and {P}.
  const QImage view = window->trussView()->grab().toImage();
  EXPECT_GT(test::countHue(view, palette::actuatorGreen), 50);
  EXPECT_GT(test::countHue(view, palette::tool), 5);
  const std::string why = test::checkGolden(img, "console-window-offscreen", 0.03, 8.0);
  EXPECT_TRUE(why.empty()) << why;
}
