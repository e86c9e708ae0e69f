#pragma once
// The fixture of the widget tests: the real MainWindow and its docks, on the `offscreen`
// platform, driving the console's only backend, RuntimeConsole (vgt::Runtime with the
// resolved-rate controller and the simulated backend) in virtual time: nothing moves unless
// the test advances the clock, so every run is the same.
#include "console_app.hpp"
#include "gui_test_support.hpp"

#include "vgt/widgets/panels.hpp"
#include "vgt/widgets/truss_view.hpp"

#include <gtest/gtest.h>

#include <QApplication>
#include <QPushButton>
#include <QSettings>
#include <QSpinBox>
#include <QTest>
#include <QToolButton>

#include <cmath>
#include <memory>
#include <string>

namespace vgt::gui::test {

class Console : public ::testing::Test {
 protected:
  void SetUp() override {
    QSettings().clear();  // the default layout, not one a previous run saved
    session.manipulator = test::sers();
    session.backend = test::virtualConsole(session.manipulator);
    ASSERT_TRUE(session.backend);
    rc = session.backend.get();
    window = std::make_unique<MainWindow>(session, static_cast<int>(TrussView::Renderer::Painter));
    window->show();
    // The operator works in this window: it has the keyboard, as on a desk.
    window->activateWindow();
    ASSERT_TRUE(QTest::qWaitForWindowActive(window.get()));
    // The window places itself on its screen once shown; then the tests' size.
    QCoreApplication::processEvents();
    window->resize(1280, 800);
    QCoreApplication::processEvents();
    window->waypoints()->confirm = [this] { return choice; };
    // The hold guards measure input silence on the test's virtual clock.
    window->jogPanel()->holdGuard().setClock(
        [this] { return static_cast<qint64>(std::llround(virtualTime * 1000.0)); });
    window->waypoints()->holdGuard().setClock(
        [this] { return static_cast<qint64>(std::llround(virtualTime * 1000.0)); });
    run(0.05);
  }
  void TearDown() override {
    if (window) window->waypoints()->confirm = [] { return WaypointsPanel::Choice::Discard; };
    window.reset();
  }

  // Advance virtual time, re-arming held controls the way their 50 ms timers do, and check
  // on every snapshot that no real joint was ever commanded outside its limits.
  void run(double seconds, bool refresh = true) {
    for (double t = 0; t < seconds - 1e-9; t += 0.02) {
      if (refresh) {
        window->jogPanel()->tick();
        window->waypoints()->tick();
      }
      rc->advance(0.02);
      virtualTime += 0.02;
      window->hub()->pump();
      if (refresh) QCoreApplication::processEvents();
      const ConsoleState& s = state();
      for (int j = 0; j < m().realDof(); ++j) {
        ASSERT_GE(s.realCommanded[j], m().realMin()[j] - 1e-9)
            << m().realNames()[static_cast<std::size_t>(j)];
        ASSERT_LE(s.realCommanded[j], m().realMax()[j] + 1e-9)
            << m().realNames()[static_cast<std::size_t>(j)];
      }
    }
  }
  const Manipulator& m() const { return *session.manipulator; }
  const ConsoleState& state() const { return window->hub()->state(); }
  Eigen::Vector3d p() const { return state().toolInBase.translation(); }
  // {P} by the core's forward kinematics of Phi, and of the measured lengths (module FK).
  Eigen::Vector3d fk(const JointVector& phi) const {
    return m().chain(VirtualModel::Exact).forward(phi).translation();
  }
  Eigen::Vector3d measuredP() const {
    JointVector phi;
    EXPECT_EQ(m().realToVirtual(state().realMeasured, phi, &state().phi), KinematicsStatus::Ok);
    return fk(phi);
  }
  JointVector ik(const JointVector& phi) const {
    JointVector real;
    EXPECT_EQ(m().virtualToReal(phi, real), KinematicsStatus::Ok);
    return real;
  }
  QToolButton* button(const char* name) const { return window->findChild<QToolButton*>(name); }
  QPushButton* push(const char* name) const { return window->findChild<QPushButton*>(name); }
  void enableAt100() {
    window->findChild<QSpinBox*>("override")->setValue(100);
    window->consoleToolBar()->enableAction()->trigger();
    run(0.05);
    ASSERT_EQ(state().mode, Mode::Enabled);
  }
  bool logged(const std::string& text) const {
    for (const auto& e : state().events)
      if (e.text.find(text) != std::string::npos) return true;
    return false;
  }
  // Hold a waypoint button (go to, play) until the console says `reason`, then let go. The
  // hand on the mouse moves a little now and then, which renews a long hold.
  void holdUntil(const char* name, const std::string& reason) {
    QPushButton* b = push(name);
    QTest::mousePress(b, Qt::LeftButton);
    for (int i = 0; i < 600 && state().stopReason != reason; ++i) {
      if (i % 50 == 49) QTest::mouseMove(b, b->rect().center() + QPoint(i % 100 == 99 ? 1 : -1, 0));
      run(0.1);
    }
    QTest::mouseRelease(b, Qt::LeftButton);
    run(0.3);
  }
  void jog(const char* name, double seconds) {
    QTest::mousePress(button(name), Qt::LeftButton);
    run(seconds);
    QTest::mouseRelease(button(name), Qt::LeftButton);
    run(0.1);
  }

  Session session;
  double virtualTime = 0.0;  // s, advanced with the runtime's virtual clock
  RuntimeConsole* rc = nullptr;
  std::unique_ptr<MainWindow> window;
  WaypointsPanel::Choice choice = WaypointsPanel::Choice::Cancel;
};

}  // namespace vgt::gui::test
