#pragma once
// The fixture of the teleoperation tests: a window that has the focus (the console's, as far
// as the jog is concerned), a TeleopJog on a device, and the console behind it either a
// FakeConsole (what was sent) or the real runtime in virtual time (what moved).
#include "fake_console.hpp"
#include "gui_test_support.hpp"

#include "vgt/widgets/runtime_console.hpp"
#include "vgt/widgets/teleop/teleop_jog.hpp"

#include <gtest/gtest.h>

#include <QApplication>
#include <QTest>
#include <QWidget>

#include <memory>

namespace vgt::gui::test {

class TeleopFixture : public ::testing::Test {
 protected:
  void showWindow() {
    window = std::make_unique<QWidget>();
    window->resize(320, 240);
    window->show();
    window->activateWindow();
    ASSERT_TRUE(QTest::qWaitForWindowActive(window.get()));
  }
  // Deadband 0.1, linear, no locks: the settings the expected rates below are worked out for.
  static TeleopSettings settings(int enablingButton) {
    TeleopSettings s;
    s.shaping.deadband = 0.1;
    s.enablingButton = enablingButton;
    return s;
  }
  void makeJog(InputDevice* device, ConsoleCommands* commands, int enablingButton) {
    jog = std::make_unique<TeleopJog>(device, commands, window.get());
    jog->setSettings(settings(enablingButton));
  }
  // The real runtime, enabled, in virtual time; the jog ticks every 20 ms as its timer would.
  void useRuntime() {
    rc = virtualConsole();
    ASSERT_TRUE(rc);
    rc->enable(true);
    for (int i = 0; i < 10 && state().mode != Mode::Enabled; ++i) advance(0.02, false);
    ASSERT_EQ(state().mode, Mode::Enabled);
  }
  void advance(double seconds, bool tick = true) {
    for (double t = 0; t < seconds - 1e-9; t += 0.02) {
      if (tick && jog) jog->tick();
      rc->advance(0.02);
      ConsoleState s;
      if (rc->snapshot(s)) {
        last = s;
        if (jog) jog->setState(s);
      }
    }
  }
  const ConsoleState& state() const { return last; }
  bool moving() {
    const RuntimeSnapshot r = rc->runtime().snapshot();
    return r.mode == Mode::Jogging || r.jogActive;
  }
  // Virtual seconds until the runtime stops moving, ticking the jog; -1 after `limit`.
  double secondsUntilStopped(double limit) {
    for (double t = 0; t <= limit + 1e-9; t += 0.02) {
      if (!moving()) return t;
      advance(0.02);
    }
    return -1.0;
  }
  Eigen::Vector3d p() const { return last.toolInBase.translation(); }
  double deadman() const { return rc->runtime().config().deadmanTimeout; }

  std::unique_ptr<QWidget> window;
  FakeConsole fake;
  std::unique_ptr<RuntimeConsole> rc;
  ConsoleState last;
  std::unique_ptr<TeleopJog> jog;
};

}  // namespace vgt::gui::test
