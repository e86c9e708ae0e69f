// The console against the controller runtime (issue 4) in virtual time, through the same
// widgets: built only with -DVGT_CONSOLE_USE_RUNTIME=ON.
#include "console_app.hpp"
#include "gui_test_support.hpp"

#include "vgt/runtime/runtime.hpp"
#include "vgt/widgets/panels.hpp"
#include "vgt/widgets/runtime_console.hpp"
#include "vgt/widgets/truss_view.hpp"

#include <gtest/gtest.h>

#include <QAction>
#include <QPushButton>
#include <QSettings>
#include <QSpinBox>
#include <QTest>
#include <QToolButton>

using namespace vgt;
using namespace vgt::gui;

namespace {
class RuntimeBacked : public ::testing::Test {
 protected:
  void SetUp() override {
    QSettings().clear();
    session.manipulator = test::sers();
    RuntimeConsole::Options o;
    o.virtualTime = true;
    auto rc = std::make_unique<RuntimeConsole>(session.manipulator, o);
    rt = rc.get();
    std::string err;
    ASSERT_TRUE(rc->connect(&err)) << err;
    session.backend = std::move(rc);
    window = std::make_unique<MainWindow>(session, static_cast<int>(TrussView::Renderer::Painter));
    window->show();
    window->waypoints()->confirm = [] { return WaypointsPanel::Choice::Discard; };
    run(0.1);
  }
  void run(double seconds, bool refresh = true) {
    for (double t = 0; t < seconds - 1e-9; t += 0.02) {
      if (refresh) {
        window->jogPanel()->tick();
        window->waypoints()->tick();
      }
      rt->advance(0.02);
      window->hub()->pump();
      if (refresh) QCoreApplication::processEvents();
    }
  }
  const ConsoleState& state() const { return window->hub()->state(); }
  Eigen::Vector3d p() const { return state().toolInBase.translation(); }
  QToolButton* button(const char* n) const { return window->findChild<QToolButton*>(n); }

  Session session;
  RuntimeConsole* rt = nullptr;
  std::unique_ptr<MainWindow> window;
};
}  // namespace

TEST_F(RuntimeBacked, PlusZMovesUpReleaseStopsEStopHolds) {
  window->findChild<QSpinBox*>("override")->setValue(100);
  window->consoleToolBar()->enableAction()->trigger();
  run(0.1);
  ASSERT_EQ(state().mode, ConsoleMode::Enabled);
  const Eigen::Vector3d p0 = p();
  QTest::mousePress(button("jog+z"), Qt::LeftButton);
  run(1.0);
  EXPECT_GT(p().z() - p0.z(), 1.0);
  QTest::mouseRelease(button("jog+z"), Qt::LeftButton);
  run(0.3);
  const Eigen::Vector3d p1 = p();
  run(0.5);
  EXPECT_LT((p() - p1).norm(), 1e-6);
  QTest::mousePress(button("jog+z"), Qt::LeftButton);
  run(0.3);
  window->consoleToolBar()->estopAction()->trigger();
  run(0.2);
  const Eigen::Vector3d held = p();
  run(0.5);
  QTest::mouseRelease(button("jog+z"), Qt::LeftButton);
  EXPECT_EQ(state().mode, ConsoleMode::Fault);
  EXPECT_LT((p() - held).norm(), 1e-6);
  EXPECT_FALSE(window->events()->resetEnabled());  // not before the fault is acknowledged
  window->findChild<QPushButton*>("ackFaults")->click();
  run(0.1);
  ASSERT_TRUE(window->events()->resetEnabled());
  window->findChild<QPushButton*>("resetFaults")->click();
  run(0.2);
  EXPECT_NE(state().mode, ConsoleMode::Fault);
}
