// Widget tests: the real MainWindow and its docks, on the `offscreen` platform, driving the
// kinematic sim backend in virtual time (nothing moves unless the test advances the clock).
#include "console_app.hpp"
#include "gui_test_support.hpp"

#include "vgt/widgets/panels.hpp"
#include "vgt/widgets/sim_console.hpp"
#include "vgt/widgets/truss_view.hpp"

#include <gtest/gtest.h>

#include <QAction>
#include <QApplication>
#include <QListWidget>
#include <QPushButton>
#include <QSettings>
#include <QSpinBox>
#include <QTemporaryDir>
#include <QTest>
#include <QToolButton>

#include <fstream>

using namespace vgt;
using namespace vgt::gui;

namespace {

class Console : public ::testing::Test {
 protected:
  void SetUp() override {
    QSettings().clear();  // the default layout, not one a previous run saved
    session.manipulator = test::sers();
    auto sim = std::make_unique<SimConsole>(session.manipulator);
    session.sim = sim.get();
    session.backend = std::move(sim);
    window = std::make_unique<MainWindow>(session, static_cast<int>(TrussView::Renderer::Painter));
    window->resize(1280, 800);
    window->show();
    window->waypoints()->confirm = [this] { return choice; };
    run(0.05);
  }
  void TearDown() override {
    window->waypoints()->confirm = [] { return WaypointsPanel::Choice::Discard; };
    window.reset();
  }

  // Advance virtual time, re-arming held controls the way their 50 ms timers do.
  void run(double seconds, bool refresh = true) {
    for (double t = 0; t < seconds - 1e-9; t += 0.02) {
      if (refresh) {
        window->jogPanel()->tick();
        window->waypoints()->tick();
      }
      session.sim->advance(0.02);
      window->hub()->pump();
      if (refresh) QCoreApplication::processEvents();
    }
  }
  const ConsoleState& state() const { return window->hub()->state(); }
  Eigen::Vector3d p() const { return state().toolInBase.translation(); }
  QToolButton* button(const char* name) const { return window->findChild<QToolButton*>(name); }
  QPushButton* push(const char* name) const { return window->findChild<QPushButton*>(name); }
  void enableAt100() {
    window->findChild<QSpinBox*>("override")->setValue(100);
    window->consoleToolBar()->enableAction()->trigger();
    run(0.05);
    ASSERT_EQ(state().mode, ConsoleMode::Enabled);
  }

  Session session;
  std::unique_ptr<MainWindow> window;
  WaypointsPanel::Choice choice = WaypointsPanel::Choice::Cancel;
};

}  // namespace

TEST_F(Console, PressingPlusZMovesToolUpAndReleaseStops) {
  enableAt100();
  const Eigen::Vector3d p0 = p();
  QToolButton* plusZ = button("jog+z");
  ASSERT_NE(plusZ, nullptr);
  QTest::mousePress(plusZ, Qt::LeftButton);
  run(1.0);
  EXPECT_EQ(state().mode, ConsoleMode::Jogging);
  const Eigen::Vector3d p1 = p();
  EXPECT_GT(p1.z() - p0.z(), 5.0);  // 6.5 in/s at 100 %
  EXPECT_LT(p1.z() - p0.z(), 7.0);
  EXPECT_NEAR(p1.x(), p0.x(), 0.05);  // the other axes are held
  EXPECT_NEAR(p1.y(), p0.y(), 0.05);
  QTest::mouseRelease(plusZ, Qt::LeftButton);
  run(0.1);
  const Eigen::Vector3d p2 = p();
  run(1.0);
  EXPECT_EQ(state().mode, ConsoleMode::Enabled);
  EXPECT_LT((p() - p2).norm(), 1e-9);
}

TEST_F(Console, DeadmanExpiryStopsAHeldJog) {
  enableAt100();
  QTest::mousePress(button("jog+z"), Qt::LeftButton);
  run(0.3);
  ASSERT_EQ(state().mode, ConsoleMode::Jogging);
  // The UI stops refreshing (frozen, or a lost release): the backend stops on its own.
  run(0.3, /*refresh=*/false);
  EXPECT_EQ(state().mode, ConsoleMode::Enabled);
  EXPECT_EQ(state().stopReason, "deadman released");
  const Eigen::Vector3d held = p();
  run(0.5, false);
  EXPECT_LT((p() - held).norm(), 1e-9);
  QTest::mouseRelease(button("jog+z"), Qt::LeftButton);
}

TEST_F(Console, KeyboardJogNeedsTheDeadmanKey) {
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
  EXPECT_GT(p().z() - p0.z(), 2.0);
  QTest::keyRelease(target, Qt::Key_Space);  // releasing the deadman stops at once
  run(0.06);
  const Eigen::Vector3d p1 = p();
  run(0.5);
  QTest::keyRelease(target, Qt::Key_E);
  EXPECT_LT((p() - p1).norm(), 1e-9);
  EXPECT_EQ(state().mode, ConsoleMode::Enabled);
}

TEST_F(Console, EStopHoldsUntilAcknowledgedAndReset) {
  enableAt100();
  QToolButton* plusZ = button("jog+z");
  QTest::mousePress(plusZ, Qt::LeftButton);
  run(0.5);
  window->consoleToolBar()->estopAction()->trigger();
  run(0.1);
  const Eigen::Vector3d held = p();
  run(1.0);  // the jog button is still held and refreshed: nothing moves
  EXPECT_EQ(state().mode, ConsoleMode::Fault);
  EXPECT_TRUE(state().estopLatched);
  EXPECT_LT((p() - held).norm(), 1e-9);
  EXPECT_NE(window->status()->text().indexOf("FAULT"), -1);
  QTest::mouseRelease(plusZ, Qt::LeftButton);
  // Enable and reset are refused while the fault is unacknowledged.
  EXPECT_FALSE(window->events()->resetEnabled());
  push("resetFaults")->click();
  window->consoleToolBar()->enableAction()->trigger();
  run(0.1);
  EXPECT_EQ(state().mode, ConsoleMode::Fault);
  push("ackFaults")->click();
  run(0.1);
  EXPECT_TRUE(window->events()->resetEnabled());
  push("resetFaults")->click();
  run(0.1);
  EXPECT_EQ(state().mode, ConsoleMode::Disabled);
  QTest::mousePress(plusZ, Qt::LeftButton);  // disabled: still nothing moves
  run(0.5);
  QTest::mouseRelease(plusZ, Qt::LeftButton);
  EXPECT_LT((p() - held).norm(), 1e-3);  // re-synced to measured: no jump
  window->consoleToolBar()->enableAction()->trigger();
  run(0.05);
  QTest::mousePress(plusZ, Qt::LeftButton);
  run(0.5);
  QTest::mouseRelease(plusZ, Qt::LeftButton);
  EXPECT_GT(p().z() - held.z(), 1.0);
}

TEST_F(Console, UncontrollableAxisIsDisabledWithAReason) {
  // SERS does not control rotation about x_P: in {P} the rx buttons are disabled.
  EXPECT_TRUE(button("jog+rx")->isEnabled());  // in {B} its followable part still moves
  session.backend->setJogFrame(JogFrame{JogFrame::Kind::Tool, "tool", Pose::Identity()});
  run(0.05);
  EXPECT_FALSE(button("jog+rx")->isEnabled());
  EXPECT_FALSE(button("jog-rx")->isEnabled());
  EXPECT_NE(button("jog+rx")->toolTip().indexOf("not controlled"), -1);
  EXPECT_TRUE(button("jog+ry")->isEnabled());
  // In {B}, a command with a part the task cannot follow shows that part.
  session.backend->setJogFrame(JogFrame{JogFrame::Kind::Base, "base", Pose::Identity()});
  enableAt100();
  QTest::mousePress(button("jog+rx"), Qt::LeftButton);
  run(0.2);
  EXPECT_GT(std::abs(state().unfollowed[3]), 1e-3);
  QTest::mouseRelease(button("jog+rx"), Qt::LeftButton);
}

TEST_F(Console, TeachThenGoToArrives) {
  enableAt100();
  WaypointsPanel* wp = window->waypoints();
  wp->teach("home");
  ASSERT_EQ(wp->program().waypoints.size(), 1u);
  const Waypoint taught = wp->program().waypoints[0];
  QTest::mousePress(button("jog+z"), Qt::LeftButton);
  run(1.5);
  QTest::mouseRelease(button("jog+z"), Qt::LeftButton);
  QTest::mousePress(button("jog+y"), Qt::LeftButton);
  run(1.5);
  QTest::mouseRelease(button("jog+y"), Qt::LeftButton);
  run(0.1);
  ASSERT_GT((p() - taught.pose.translation()).norm(), 5.0);
  wp->setCurrentRow(0);
  QPushButton* go = push("wpGoTo");
  QTest::mousePress(go, Qt::LeftButton);
  for (int i = 0; i < 600 && state().stopReason != "target reached"; ++i) run(0.1);
  QTest::mouseRelease(go, Qt::LeftButton);
  run(0.5);
  EXPECT_EQ(state().stopReason, "target reached");
  EXPECT_LT((state().phi - taught.phi).norm(), 1e-6);
  EXPECT_LT((p() - taught.pose.translation()).norm(), 1e-3);
  EXPECT_LT((state().realMeasured - taught.real).cwiseAbs().maxCoeff(), 1e-3);  // the servo has settled
}

TEST_F(Console, GoToStopsWhenReleased) {
  enableAt100();
  WaypointsPanel* wp = window->waypoints();
  wp->teach("home");
  QTest::mousePress(button("jog+z"), Qt::LeftButton);
  run(2.0);
  QTest::mouseRelease(button("jog+z"), Qt::LeftButton);
  wp->setCurrentRow(0);
  QTest::mousePress(push("wpGoTo"), Qt::LeftButton);
  run(0.3);
  QTest::mouseRelease(push("wpGoTo"), Qt::LeftButton);
  run(0.1);
  const Eigen::Vector3d stopped = p();
  run(1.0);
  EXPECT_LT((p() - stopped).norm(), 1e-9);
  EXPECT_GT((p() - wp->program().waypoints[0].pose.translation()).norm(), 1.0);
}

TEST_F(Console, SaveLoadAndMalformedPrograms) {
  enableAt100();
  WaypointsPanel* wp = window->waypoints();
  wp->teach();
  QTest::mousePress(button("jog+z"), Qt::LeftButton);
  run(1.0);
  QTest::mouseRelease(button("jog+z"), Qt::LeftButton);
  run(0.1);
  wp->teach();
  wp->rename(1, "above");
  EXPECT_TRUE(wp->dirty());
  QTemporaryDir dir;
  const QString path = dir.filePath("prog.json");
  QString err;
  ASSERT_TRUE(wp->save(path, &err)) << err.toStdString();
  EXPECT_FALSE(wp->dirty());
  const Program saved = wp->program();

  // Load into a fresh panel: the same program.
  WaypointsPanel other(test::sers(), session.backend.get());
  ASSERT_TRUE(other.load(path, &err)) << err.toStdString();
  ASSERT_EQ(other.program().waypoints.size(), 2u);
  EXPECT_EQ(other.program().waypoints[1].name, "above");
  for (std::size_t i = 0; i < 2; ++i)
    EXPECT_LT((other.program().waypoints[i].phi - saved.waypoints[i].phi).norm(), 1e-9);

  // Malformed files are refused with the reason, and the loaded program is kept.
  auto write = [&](const char* name, const std::string& text) {
    const QString f = dir.filePath(name);
    std::ofstream(f.toStdString()) << text;
    return f;
  };
  EXPECT_FALSE(other.load(write("bad.json", "{not json"), &err));
  EXPECT_NE(err.indexOf("not JSON"), -1) << err.toStdString();
  EXPECT_FALSE(other.load(write("v9.json", R"({"format":"vgt-program","version":9,"manipulator":"sers-8dof","waypoints":[]})"), &err));
  EXPECT_NE(err.indexOf("version"), -1) << err.toStdString();
  EXPECT_FALSE(other.load(write("dof.json", R"({"format":"vgt-program","version":1,"manipulator":"sers-8dof",
      "waypoints":[{"name":"a","phi":[0,1,0],"real":[0,1,45,45,45,34.62,34.62,34.62]}]})"), &err));
  EXPECT_NE(err.indexOf("waypoints/0/phi"), -1) << err.toStdString();
  EXPECT_FALSE(other.load(write("limits.json", R"({"format":"vgt-program","version":1,"manipulator":"sers-8dof",
      "waypoints":[{"name":"a","phi":[0,1,0,0,80,0,0,20.72],"real":[0,1,45,45,45,34.62,34.62,34.62]}]})"), &err));
  EXPECT_NE(err.indexOf("waypoints/0/phi"), -1) << err.toStdString();
  EXPECT_FALSE(other.load(write("other.json", R"({"format":"vgt-program","version":1,"manipulator":"planar-12dof","waypoints":[]})"), &err));
  EXPECT_NE(err.indexOf("manipulator"), -1) << err.toStdString();
  EXPECT_EQ(other.program().waypoints.size(), 2u);

  // A failed save leaves the previous file intact (atomic).
  EXPECT_FALSE(wp->save(dir.filePath("missing-dir/prog.json"), &err));
  Program again;
  EXPECT_TRUE(loadProgram(path, *test::sers(), again, &err));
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
  QTest::mousePress(button("jog+z"), Qt::LeftButton);
  run(2.0);
  QTest::mouseRelease(button("jog+z"), Qt::LeftButton);
  run(0.3);
  window->trussView()->fit();
  QCoreApplication::processEvents();
  const QImage img = window->grab().toImage();
  EXPECT_EQ(img.size(), QSize(1280, 800)) << "the docks' minimum sizes widen the window: "
                                          << window->minimumSizeHint().width() << " px";
  // The truss is drawn in the central view (2D renderer here): actuators and {P}.
  const QImage view = window->trussView()->grab().toImage();
  EXPECT_GT(test::countHue(view, palette::actuatorGreen), 50);
  EXPECT_GT(test::countHue(view, palette::tool), 5);
  const std::string why = test::checkGolden(img, "console-window-offscreen", 0.03, 8.0);
  EXPECT_TRUE(why.empty()) << why;
}

TEST(Startup, FlagsSkipTheDialogAndBadInputIsReported) {
  StartOptions o;
  QString err;
  ASSERT_TRUE(parseStartOptions({"vgt-console", "--config", "sers-6dof", "--backend", "sim"}, o, &err));
  EXPECT_TRUE(o.skipDialog);
  EXPECT_EQ(o.config, "sers-6dof");
  StartOptions d;
  ASSERT_TRUE(parseStartOptions({"vgt-console"}, d, &err));
  EXPECT_FALSE(d.skipDialog);
  EXPECT_FALSE(parseStartOptions({"vgt-console", "--backend", "serial"}, o, &err));
  EXPECT_NE(err.indexOf("--backend"), -1);
  ASSERT_TRUE(parseStartOptions({"vgt-console", "--backend", "can", "--can-plugin", "virtualcan", "--can-interface", "can1"}, o, &err));
  EXPECT_EQ(o.canPlugin, "virtualcan");
  EXPECT_EQ(o.canInterface, "can1");

  // A bad description: a message naming the file and the field, no session, no crash.
  QTemporaryDir dir;
  const QString bad = dir.filePath("bad.json");
  std::ofstream(bad.toStdString()) << R"({"format":"vgt-manipulator","version":1,"name":"x","chain":[{"type":"revolute","name":"t","dh":{"alpha":0,"a":0,"d":0},"limits":{"min":10,"max":-10}}]})";
  StartOptions b;
  b.config = bad;
  EXPECT_FALSE(openSession(b, &err, false));
  EXPECT_NE(err.indexOf("bad.json"), -1) << err.toStdString();
  b.config = dir.filePath("does-not-exist.json");
  EXPECT_FALSE(openSession(b, &err, false));
  EXPECT_FALSE(err.isEmpty());
  StartOptions c;
  c.backend = "can";
  EXPECT_FALSE(openSession(c, &err, false));
  EXPECT_NE(err.indexOf("CAN"), -1);
  StartOptions ok;
  auto s = openSession(ok, &err, false);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->manipulator->name(), "sers-8dof");

  // The dialog shows why it came back.
  StartDialog dialog(b);
  dialog.setMessage("The manipulator description cannot be used.");
  EXPECT_EQ(dialog.options().config, b.config);
  EXPECT_EQ(dialog.options().backend, "sim");
}
