#pragma once
// The fixture of the tests of one view alone: the view under test, a ConsoleHub over a
// FakeConsole (a scripted state in, the recorded commands out), and the SERS at rest at its
// start lengths. No runtime, no controller, no other view.
#include "fake_console.hpp"
#include "gui_test_support.hpp"

#include "vgt/widgets/console_hub.hpp"

#include <gtest/gtest.h>

#include <QTest>
#include <QWidget>

#include <memory>

namespace vgt::gui::test {

class ViewTest : public ::testing::Test {
 protected:
  void SetUp() override {
    m = sers();
    ASSERT_TRUE(m && m->startReal);
    JointVector phi;
    ASSERT_EQ(m->realToVirtual(*m->startReal, phi), KinematicsStatus::Ok);
    fake.state = restingState(*m, phi, *m->startReal);
    fake.state.mode = Mode::Enabled;
    hub = std::make_unique<ConsoleHub>(&fake);
  }
  // Show `w` as the active window: hold guards want the operator's input in that window.
  static void showActive(QWidget& w) {
    w.resize(700, 600);
    w.show();
    w.activateWindow();
    ASSERT_TRUE(QTest::qWaitForWindowActive(&w));
  }
  // Hand `s` to every view through the hub, as one display frame; later than the one before
  // (the views that refresh at 10 or 20 Hz see each call).
  void serve(ConsoleState s) {
    s.time = fake.state.time + 0.5;
    s.sequence = fake.state.sequence + 1;
    fake.state = std::move(s);
    ASSERT_TRUE(hub->pump());
  }
  void serve() { serve(fake.state); }

  std::shared_ptr<const Manipulator> m;
  FakeConsole fake;
  std::unique_ptr<ConsoleHub> hub;
};

}  // namespace vgt::gui::test
