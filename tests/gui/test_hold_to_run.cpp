// Hold-to-run controls stop when their input stops being live. Each test holds a jog (a
// button, or Space and a jog key) or a go-to, makes the input stop being live the way it
// happens on a desk (another window takes the keyboard, the application loses it, the control
// is hidden or disabled, a release never comes), and checks the runtime itself: its mode and
// jogActive in its own snapshot, and the commanded pose and lengths no longer changing while
// the console's 50 ms refresh goes on ticking.
#include "console_fixture.hpp"

#include "vgt/widgets/runtime_console.hpp"

#include <QDockWidget>
#include <QKeyEvent>
#include <QTabWidget>

using namespace vgt;
using namespace vgt::gui;

namespace {

class HoldToRun : public test::Console {
 protected:
  RuntimeSnapshot rs() { return rc->runtime().snapshot(); }
  double deadman() const { return rc->runtime().config().deadmanTimeout; }
  void enableAt(int percent) {
    window->findChild<QSpinBox*>("override")->setValue(percent);
    window->consoleToolBar()->enableAction()->trigger();
    run(0.05);
    ASSERT_EQ(state().mode, Mode::Enabled);
  }
  bool moving() { return rs().mode != Mode::Enabled || rs().jogActive; }

  // Virtual seconds until the runtime no longer moves, ticking the held controls as their
  // timers do; -1 if it still moves after `limit`.
  double secondsUntilStopped(double limit) {
    for (double t = 0; t <= limit + 1e-9; t += 0.02) {
      if (!moving()) return t;
      run(0.02);
    }
    return -1.0;
  }
  // Stopped, said why, and stays still for `seconds` of refresh ticks.
  void expectStoppedAndStill(const std::string& why, double seconds = 1.0) {
    EXPECT_EQ(rs().mode, Mode::Enabled);
    EXPECT_FALSE(rs().jogActive);
    EXPECT_TRUE(logged(why)) << "no event \"" << why << "\"";
    EXPECT_EQ(state().stopReason, why);
    const Pose pose = rs().pose;
    const JointVector commanded = rs().realCommanded;
    run(seconds);
    EXPECT_EQ(rs().mode, Mode::Enabled);
    EXPECT_LT((rs().pose.translation() - pose.translation()).norm(), 1e-12);
    EXPECT_LT((rs().realCommanded - commanded).cwiseAbs().maxCoeff(), 1e-12);
  }
  void expectJogging() {
    EXPECT_EQ(rs().mode, Mode::Jogging);
    EXPECT_TRUE(rs().jogActive);
  }

  void key(QEvent::Type type, int k, bool autoRepeat = false, QWidget* to = nullptr) {
    const QString text = k == Qt::Key_Space ? QString(" ") : QKeySequence(k).toString().toLower();
    QKeyEvent e(type, k, Qt::NoModifier, text, autoRepeat);
    QApplication::sendEvent(to ? to : window->trussView(), &e);
  }
  // X11's auto-repeat of a held key: a release and a press, both marked as repeats.
  void repeat(int k) {
    key(QEvent::KeyRelease, k, true);
    key(QEvent::KeyPress, k, true);
  }
  void holdSpaceAndE() {
    key(QEvent::KeyPress, Qt::Key_Space);
    key(QEvent::KeyPress, Qt::Key_E);
  }

  // Another top-level window that takes the keyboard, as the operator's click elsewhere.
  void focusAnotherWindow() {
    other = std::make_unique<QWidget>();
    other->setWindowTitle("another window");
    other->resize(200, 100);
    other->show();
    other->activateWindow();
    ASSERT_TRUE(QTest::qWaitForWindowActive(other.get()));
    ASSERT_FALSE(window->isActiveWindow());
  }
  void focusConsole() {
    window->activateWindow();
    ASSERT_TRUE(QTest::qWaitForWindowActive(window.get()));
  }
  void TearDown() override {
    other.reset();
    test::Console::TearDown();
  }

  std::unique_ptr<QWidget> other;
};

}  // namespace

// The failure seen at the desk: Space+E held, the focus moves to another application's
// window and the keys are released there, so their releases never reach the console.
TEST_F(HoldToRun, FocusMovingToAnotherWindowStopsAKeyboardJog) {
  enableAt100();
  holdSpaceAndE();
  run(0.5);
  expectJogging();
  focusAnotherWindow();
  const double t = secondsUntilStopped(deadman());
  EXPECT_GE(t, 0.0) << "still jogging " << deadman() << " s after the window lost focus";
  // Longer than any silence bound: nothing restarts it while the keys are up elsewhere.
  expectStoppedAndStill("jog stopped: window lost focus", 2.0);
  EXPECT_FALSE(window->jogPanel()->deadmanDown());
  // Back in the console, with Space held since before: its repeats and a jog key do nothing.
  focusConsole();
  const Eigen::Vector3d p0 = p();
  repeat(Qt::Key_Space);
  key(QEvent::KeyPress, Qt::Key_E);
  repeat(Qt::Key_E);
  run(0.5);
  EXPECT_LT((p() - p0).norm(), 1e-12);
  EXPECT_FALSE(moving());
  key(QEvent::KeyRelease, Qt::Key_E);
  key(QEvent::KeyRelease, Qt::Key_Space);
  // Pressed again here, the deadman jogs again.
  holdSpaceAndE();
  run(0.3);
  expectJogging();
  EXPECT_GT(p().z() - p0.z(), 1.0);
  key(QEvent::KeyRelease, Qt::Key_E);
  key(QEvent::KeyRelease, Qt::Key_Space);
}

TEST_F(HoldToRun, FocusMovingToAnotherWindowStopsAButtonJog) {
  enableAt100();
  QToolButton* plusZ = button("jog+z");
  QTest::mousePress(plusZ, Qt::LeftButton);
  run(0.5);
  expectJogging();
  focusAnotherWindow();
  const double t = secondsUntilStopped(deadman());
  EXPECT_GE(t, 0.0) << "still jogging " << deadman() << " s after the window lost focus";
  expectStoppedAndStill("jog stopped: window lost focus");
  // The late release changes nothing; a new press in the console jogs again.
  QTest::mouseRelease(plusZ, Qt::LeftButton);
  focusConsole();
  run(0.1);
  EXPECT_FALSE(moving());
  QTest::mousePress(plusZ, Qt::LeftButton);
  run(0.2);
  expectJogging();
  QTest::mouseRelease(plusZ, Qt::LeftButton);
}

TEST_F(HoldToRun, WindowDeactivationStopsButtonAndKeyboardJogs) {
  enableAt100();
  QTest::mousePress(button("jog+z"), Qt::LeftButton);
  run(0.3);
  expectJogging();
  QEvent deactivate(QEvent::WindowDeactivate);
  QApplication::sendEvent(window.get(), &deactivate);
  EXPECT_GE(secondsUntilStopped(deadman()), 0.0);
  expectStoppedAndStill("jog stopped: window lost focus");
  QTest::mouseRelease(button("jog+z"), Qt::LeftButton);

  holdSpaceAndE();
  run(0.3);
  expectJogging();
  QApplication::sendEvent(window.get(), &deactivate);
  EXPECT_GE(secondsUntilStopped(deadman()), 0.0);
  expectStoppedAndStill("jog stopped: window lost focus");
  // The keys were never released: their repeats must not bring the jog back.
  repeat(Qt::Key_E);
  repeat(Qt::Key_E);
  run(0.3);
  EXPECT_FALSE(moving());
}

// The platform tells the application it is no longer active (another application has the
// keyboard). Synthesized here as the signal the platform plugin causes.
TEST_F(HoldToRun, ApplicationInactiveStopsButtonAndKeyboardJogs) {
  enableAt100();
  QTest::mousePress(button("jog-z"), Qt::LeftButton);
  run(0.3);
  expectJogging();
  emit qGuiApp->applicationStateChanged(Qt::ApplicationInactive);
  EXPECT_GE(secondsUntilStopped(deadman()), 0.0);
  const std::string why =
      "jog stopped: window lost focus (the console is no longer the active application)";
  expectStoppedAndStill(why);
  QTest::mouseRelease(button("jog-z"), Qt::LeftButton);
  emit qGuiApp->applicationStateChanged(Qt::ApplicationActive);

  holdSpaceAndE();
  run(0.3);
  expectJogging();
  emit qGuiApp->applicationStateChanged(Qt::ApplicationInactive);
  EXPECT_GE(secondsUntilStopped(deadman()), 0.0);
  expectStoppedAndStill(why);
  EXPECT_FALSE(window->jogPanel()->deadmanDown());
  emit qGuiApp->applicationStateChanged(Qt::ApplicationActive);
}

// Focus moving inside the window during a keyboard jog: the keys' release may now go to a
// control that keeps it.
TEST_F(HoldToRun, KeyboardFocusMovingStopsAKeyboardJog) {
  enableAt100();
  holdSpaceAndE();
  run(0.3);
  expectJogging();
  window->findChild<QSpinBox*>("override")->setFocus(Qt::TabFocusReason);
  EXPECT_GE(secondsUntilStopped(deadman()), 0.0);
  expectStoppedAndStill("jog stopped: keyboard focus moved");
}

TEST_F(HoldToRun, HidingOrDisablingTheHeldButtonStops) {
  enableAt100();
  auto* tabs = window->jogPanel()->findChild<QTabWidget*>();
  ASSERT_NE(tabs, nullptr);
  QTest::mousePress(button("jog+z"), Qt::LeftButton);
  run(0.3);
  expectJogging();
  tabs->setCurrentIndex(1);  // the Cartesian buttons are hidden under the joint tab
  EXPECT_GE(secondsUntilStopped(deadman()), 0.0);
  expectStoppedAndStill("jog stopped: control hidden");
  QTest::mouseRelease(button("jog+z"), Qt::LeftButton);

  QToolButton* joint = button("jogVirtual+1");
  ASSERT_NE(joint, nullptr);
  ASSERT_TRUE(joint->isVisible());
  QTest::mousePress(joint, Qt::LeftButton);
  run(0.3);
  expectJogging();
  window->jogPanel()->setEnabled(false);
  EXPECT_GE(secondsUntilStopped(deadman()), 0.0);
  expectStoppedAndStill("jog stopped: control disabled");
  window->jogPanel()->setEnabled(true);
  QTest::mouseRelease(joint, Qt::LeftButton);
}

// The button's own state says it is up, though no release signal came (set by code, or a
// press Qt abandoned): the next refresh finds it and stops.
TEST_F(HoldToRun, AButtonNoLongerDownStopsAtTheNextRefresh) {
  enableAt100();
  QToolButton* plusZ = button("jog+z");
  QTest::mousePress(plusZ, Qt::LeftButton);
  run(0.3);
  expectJogging();
  plusZ->setDown(false);  // emits nothing
  EXPECT_GE(secondsUntilStopped(deadman()), 0.0);
  expectStoppedAndStill("jog stopped: button no longer held");
  QTest::mouseRelease(plusZ, Qt::LeftButton);
}

TEST_F(HoldToRun, FocusLossStopsAGoToHold) {
  enableAt100();
  window->waypoints()->teach("start");
  const Eigen::Vector3d start = p();
  jog("jog+z", 1.0);
  window->findChild<QSpinBox*>("override")->setValue(10);  // the way back takes seconds
  window->waypoints()->setCurrentRow(0);
  // The Waypoints dock shares its place with the Jog dock: show it.
  window->findChild<QDockWidget*>("dockWaypoints")->raise();
  QCoreApplication::processEvents();
  QPushButton* go = push("wpGoTo");
  ASSERT_TRUE(go->isVisible());
  QTest::mousePress(go, Qt::LeftButton);
  run(0.2);
  ASSERT_EQ(rs().mode, Mode::MovingToTarget);
  focusAnotherWindow();
  EXPECT_GE(secondsUntilStopped(deadman()), 0.0);
  expectStoppedAndStill("go to stopped: window lost focus");
  QTest::mouseRelease(go, Qt::LeftButton);
  // The same when only the deactivation is seen (the button kept no keyboard focus to lose).
  focusConsole();
  QTest::mousePress(go, Qt::LeftButton);
  run(0.2);
  ASSERT_EQ(rs().mode, Mode::MovingToTarget);
  QEvent deactivate(QEvent::WindowDeactivate);
  QApplication::sendEvent(window.get(), &deactivate);
  EXPECT_GE(secondsUntilStopped(deadman()), 0.0);
  expectStoppedAndStill("go to stopped: window lost focus");
  QTest::mouseRelease(go, Qt::LeftButton);
  EXPECT_GT((p() - start).norm(), 1.0) << "arrived: nothing was tested";
}

// A key whose release never arrives (and that the window system does not repeat) stops
// within HoldGuard::kKeyQuietMs; a held key's auto-repeat keeps the jog going.
TEST_F(HoldToRun, AMissingKeyReleaseStopsWithinABound) {
  enableAt(25);  // four seconds of jogging stay clear of the joint limits
  const double quiet = HoldGuard::kKeyQuietMs / 1000.0;
  holdSpaceAndE();
  run(quiet - 0.1);
  expectJogging();
  const double t = secondsUntilStopped(0.1 + deadman() + 0.06);
  EXPECT_GE(t, 0.0) << "a key held without a single event kept jogging";
  expectStoppedAndStill(
      "jog stopped: no key event for 1 s (its release may have gone to another window)");
  key(QEvent::KeyRelease, Qt::Key_E);
  key(QEvent::KeyRelease, Qt::Key_Space);

  // Repeated every 40 ms (X11's 25 per second), the same hold lasts as long as the keys.
  holdSpaceAndE();
  for (int i = 0; i < 75; ++i) {
    run(0.04);
    repeat(Qt::Key_E);
  }
  expectJogging();
  key(QEvent::KeyRelease, Qt::Key_E);
  key(QEvent::KeyRelease, Qt::Key_Space);
  run(0.06);
  EXPECT_FALSE(moving());
}

// A button whose release Qt never sees stops within HoldGuard::kPointerQuietMs; moving the
// pointer within the held button renews the hold. Slow (1 % override) so that no joint limit
// ends the jog first. The loop is lighter than run(): the view is pumped once a second.
TEST_F(HoldToRun, AMissingButtonReleaseStopsWithinABound) {
  enableAt(1);
  const double quiet = HoldGuard::kPointerQuietMs / 1000.0;
  auto hold = [this](double seconds) {
    for (double t = 0; t < seconds - 1e-9; t += 0.05) {
      window->jogPanel()->tick();
      rc->advance(0.05);
      virtualTime += 0.05;
      if (std::fmod(t, 1.0) < 0.05) window->hub()->pump();
    }
    window->hub()->pump();
  };
  QToolButton* plusZ = button("jog+z");
  QTest::mousePress(plusZ, Qt::LeftButton);
  hold(quiet * 0.5);
  expectJogging();
  QTest::mouseMove(plusZ, plusZ->rect().center() + QPoint(2, 1));  // the hand moves a little
  hold(quiet * 0.9);  // 1.4 quiet since the press, 0.9 since the move
  expectJogging();
  hold(quiet * 0.1 + 0.2);
  EXPECT_FALSE(moving()) << "a button held without a release kept jogging";
  expectStoppedAndStill("jog stopped: button held 30 s without pointer movement");
  QTest::mouseRelease(plusZ, Qt::LeftButton);
}

// Auto-repeat is evidence that a key is still down, never a press: Space must be pressed, in
// this window, for a jog key to jog.
TEST_F(HoldToRun, AutoRepeatWithoutTheDeadmanDoesNotJog) {
  enableAt100();
  const Eigen::Vector3d p0 = p();
  // A Space held since before the console had the keyboard arrives as repeats only.
  for (int i = 0; i < 10; ++i) repeat(Qt::Key_Space);
  key(QEvent::KeyPress, Qt::Key_E);
  for (int i = 0; i < 10; ++i) {
    run(0.04);
    repeat(Qt::Key_E);
    repeat(Qt::Key_Space);
  }
  EXPECT_FALSE(moving());
  EXPECT_LT((p() - p0).norm(), 1e-12);
  key(QEvent::KeyRelease, Qt::Key_E);
  // Space pressed here, then the window loses the keyboard and gets it back: Space may have
  // been released meanwhile, so it no longer counts.
  key(QEvent::KeyPress, Qt::Key_Space);
  EXPECT_TRUE(window->jogPanel()->deadmanDown());
  focusAnotherWindow();
  focusConsole();
  EXPECT_FALSE(window->jogPanel()->deadmanDown());
  key(QEvent::KeyPress, Qt::Key_E);
  run(0.5);
  EXPECT_FALSE(moving());
  EXPECT_LT((p() - p0).norm(), 1e-12);
  key(QEvent::KeyRelease, Qt::Key_E);
  key(QEvent::KeyRelease, Qt::Key_Space);
}
