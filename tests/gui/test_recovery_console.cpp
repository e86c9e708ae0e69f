// The console's recovery action (docs/user-guide.md, "Recovery"): offered only while a real
// joint is measured outside its limits, given only after the operator confirms it, and then
// only that joint's jog back toward its range moves. Offscreen, virtual time, the real
// MainWindow on the runtime and a simulated backend started with L11 outside its limits.
#include "console_fixture.hpp"

#include "vgt/hardware/sim_backend.hpp"
#include "vgt/runtime/backend_registry.hpp"

#include <QTabWidget>

namespace vgt::gui::test {
namespace {

constexpr int kL11 = 2;
constexpr double kStart = 60.7;  // in; L11's limits are [39, 55.5]

TEST_F(Console, NoRecoveryActionWithoutAJointOutsideItsLimits) {
  QPushButton* recover = push("recoverJoint");
  ASSERT_NE(recover, nullptr);
  EXPECT_FALSE(recover->isVisible());
  EXPECT_EQ(state().recoverableJoint, -1);
  window->consoleToolBar()->estopAction()->trigger();
  run(0.1);
  ASSERT_EQ(state().mode, Mode::Fault);
  EXPECT_FALSE(recover->isVisible()) << "an E-stop is no joint outside its limits";
  EXPECT_EQ(window->status()->text().indexOf("RECOVERY"), -1);
}

class RecoveryConsole : public ::testing::Test {
 protected:
  void SetUp() override {
    QSettings().clear();
    registerBackend("sim-l11-outside",
                    [](const Manipulator& m, const Clock& clock, const BackendOptions&) {
                      SimBackendOptions so;
                      JointVector start = *m.startReal;
                      start[kL11] = kStart;
                      so.start = start;
                      return std::unique_ptr<Backend>(std::make_unique<SimBackend>(m, clock, so));
                    });
    session.manipulator = test::sers();
    RuntimeConsole::Options o;
    o.virtualTime = true;
    o.backend = "sim-l11-outside";
    auto made = RuntimeConsole::create(session.manipulator, o);
    ASSERT_TRUE(made) << made.error();
    session.backend = std::move(made).value();
    rc = session.backend.get();
    rc->connect();
    // The start-up opens the main window for a joint outside its limits: it does not count
    // as a failed connection, or the operator could never give the permission.
    StartOptions so;
    QString why;
    ASSERT_TRUE(waitForConnection(session, so, &why)) << why.toStdString();
    window = std::make_unique<MainWindow>(session, static_cast<int>(TrussView::Renderer::Painter));
    window->resize(1280, 800);
    window->show();
    window->activateWindow();
    ASSERT_TRUE(QTest::qWaitForWindowActive(window.get()));
    window->jogPanel()->holdGuard().setClock(
        [this] { return static_cast<qint64>(std::llround(virtualTime * 1000.0)); });
    window->events()->confirmRecovery = [this](const QString& joint) {
      asked.push_back(joint.toStdString());
      return answer;
    };
    previousL11 = kStart;
    run(0.1);
  }
  void TearDown() override { window.reset(); }

  // Like Console::run, with the invariant as it holds during a recovery on every command
  // sent: every joint inside its limits, except L11, which may be outside above its max but never
  // further out than its previous command.
  void run(double seconds) {
    for (double t = 0; t < seconds - 1e-9; t += 0.02) {
      window->jogPanel()->tick();
      rc->advance(0.02);
      virtualTime += 0.02;
      window->hub()->pump();
      QCoreApplication::processEvents();
      const ConsoleState& s = state();
      // Disabled or in Fault nothing is sent: the readout then shows the hold position.
      const bool sending = s.mode != Mode::Disabled && s.mode != Mode::Fault;
      for (int j = 0; sending && j < m().realDof(); ++j) {
        const double v = s.realCommanded[j];
        if (j == kL11 && v > m().realMax()[j]) {
          ASSERT_LE(v, previousL11 + 1e-12) << "L11 commanded outward";
        } else {
          ASSERT_GE(v, m().realMin()[j] - 1e-9) << m().realNames()[static_cast<std::size_t>(j)];
          ASSERT_LE(v, m().realMax()[j] + 1e-9) << m().realNames()[static_cast<std::size_t>(j)];
        }
      }
      previousL11 = s.realCommanded[kL11];
    }
  }
  void hold(const char* name, double seconds) {
    auto* b = window->findChild<QToolButton*>(name);
    ASSERT_NE(b, nullptr) << name;
    QTest::mousePress(b, Qt::LeftButton);
    run(seconds);
    QTest::mouseRelease(b, Qt::LeftButton);
    run(0.2);
  }
  const Manipulator& m() const { return *session.manipulator; }
  const ConsoleState& state() const { return window->hub()->state(); }
  QPushButton* push(const char* name) const { return window->findChild<QPushButton*>(name); }
  bool logged(const std::string& text) const {
    for (const auto& e : state().events)
      if (e.text.find(text) != std::string::npos) return true;
    return false;
  }
  double commandedL11() const { return state().realCommanded[kL11]; }

  Session session;
  RuntimeConsole* rc = nullptr;
  std::unique_ptr<MainWindow> window;
  double virtualTime = 0.0, previousL11 = 0.0;
  bool answer = false;
  std::vector<std::string> asked;
};

TEST_F(RecoveryConsole,
       TheActionAppearsForTheJointOutsideItsLimitsAndGivesThePermissionOnceConfirmed) {
  ASSERT_EQ(state().mode, Mode::Fault);
  EXPECT_NE(state().faultReason.find("L11 measured 60.700 in, outside [39.000, 55.500]"),
            std::string::npos)
      << state().faultReason;
  QPushButton* recover = push("recoverJoint");
  ASSERT_NE(recover, nullptr);
  EXPECT_TRUE(recover->isVisible());
  EXPECT_EQ(recover->text().toStdString(), "Recover L11 toward its range…");

  // Declined: nothing is given.
  answer = false;
  QTest::mouseClick(recover, Qt::LeftButton);
  run(0.1);
  ASSERT_EQ(asked, std::vector<std::string>{"L11"});
  EXPECT_EQ(state().recoveryJoint, -1);
  EXPECT_FALSE(logged("recovery permitted"));

  // Confirmed: the runtime holds the permission, the status says so, the action is gone.
  answer = true;
  QTest::mouseClick(recover, Qt::LeftButton);
  run(0.1);
  EXPECT_EQ(asked.size(), 2U);
  EXPECT_EQ(state().recoveryJoint, kL11);
  EXPECT_TRUE(logged("recovery permitted: L11"));
  EXPECT_NE(window->status()->text().indexOf("RECOVERY L11"), -1)
      << window->status()->text().toStdString();
  EXPECT_FALSE(recover->isVisible());

  // Acknowledge, reset, enable: then only L11's jog toward its range moves.
  QTest::mouseClick(push("ackFaults"), Qt::LeftButton);
  run(0.05);
  QTest::mouseClick(push("resetFaults"), Qt::LeftButton);
  run(0.1);
  ASSERT_EQ(state().mode, Mode::Disabled);
  window->findChild<QSpinBox*>("override")->setValue(100);
  window->consoleToolBar()->enableAction()->trigger();
  run(0.1);
  ASSERT_EQ(state().mode, Mode::Enabled) << state().faultReason;
  EXPECT_NEAR(commandedL11(), kStart, 1e-6);
  window->jogPanel()->findChild<QTabWidget*>()->setCurrentIndex(2);  // real actuators
  run(0.05);

  hold("jogReal-2", 1.0);
  const double in = commandedL11();
  EXPECT_LT(in, kStart - 0.3);
  hold("jogReal+2", 0.5);
  EXPECT_LE(commandedL11(), in);
  EXPECT_TRUE(logged("recovery: only L11 toward its range"));
  window->jogPanel()->findChild<QTabWidget*>()->setCurrentIndex(0);
  run(0.05);
  const Eigen::Vector3d p0 = state().toolInBase.translation();
  hold("jog+z", 0.5);
  EXPECT_LT((state().toolInBase.translation() - p0).norm(), 1e-9);

  // Back inside: the recovery ends, the status returns to normal, a Cartesian jog moves.
  window->jogPanel()->findChild<QTabWidget*>()->setCurrentIndex(2);
  run(0.05);
  auto* minus = window->findChild<QToolButton*>("jogReal-2");
  QTest::mousePress(minus, Qt::LeftButton);
  for (int i = 0; i < 150 && state().recoveryJoint >= 0; ++i) run(0.1);
  QTest::mouseRelease(minus, Qt::LeftButton);
  run(0.3);
  ASSERT_EQ(state().recoveryJoint, -1);
  EXPECT_TRUE(logged("L11 back inside its limits: recovery ended"));
  EXPECT_EQ(window->status()->text().indexOf("RECOVERY"), -1);
  window->jogPanel()->findChild<QTabWidget*>()->setCurrentIndex(0);
  run(0.05);
  const Eigen::Vector3d p1 = state().toolInBase.translation();
  hold("jog+z", 0.5);
  EXPECT_GT((state().toolInBase.translation() - p1).norm(), 0.2);
  EXPECT_NE(state().mode, Mode::Fault) << state().faultReason;
}

}  // namespace
}  // namespace vgt::gui::test
