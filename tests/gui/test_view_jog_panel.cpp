// The jog dock alone against the fake console: which command each held button sends, with
// which component, joint and sign, that a release stops it, and what the dock shows.
#include "view_fixture.hpp"

#include "vgt/widgets/jog_panel.hpp"

#include <QLabel>
#include <QToolButton>

#include <cmath>
#include <numbers>

using namespace vgt;
using namespace vgt::gui;
using K = vgt::gui::test::SentCommand::Kind;

namespace {

class JogPanelView : public test::ViewTest {
 protected:
  void SetUp() override {
    ViewTest::SetUp();
    panel = std::make_unique<JogPanel>(m, &fake);
    QObject::connect(hub.get(), &ConsoleHub::stateChanged, panel.get(), &JogPanel::setState);
    showActive(*panel);
    serve();
    fake.sent.clear();
  }
  QToolButton* button(const QString& name) const {
    auto* b = panel->findChild<QToolButton*>(name);
    EXPECT_TRUE(b) << name.toStdString();
    return b;
  }
  std::unique_ptr<JogPanel> panel;
};

const char* kNames[6] = {"x", "y", "z", "rx", "ry", "rz"};

TEST_F(JogPanelView, AHeldCartesianButtonSendsItsComponentAndSignUntilReleased) {
  for (int c = 0; c < 6; ++c)
    for (int sign : {-1, 1}) {
      fake.sent.clear();
      QToolButton* b = button(QString("jog%1%2").arg(sign > 0 ? "+" : "-", kNames[c]));
      ASSERT_TRUE(b);
      QTest::mousePress(b, Qt::LeftButton);
      panel->tick();
      panel->tick();
      ASSERT_EQ(fake.count(K::JogCartesian), 3) << kNames[c] << sign;  // the press, two refreshes
      Twist expected = Twist::Zero();
      expected[c] = sign;
      for (const auto& s : fake.sent) EXPECT_EQ(s.twist, expected) << kNames[c] << " " << sign;
      QTest::mouseRelease(b, Qt::LeftButton);
      EXPECT_EQ(fake.sequence(), "JogCartesian JogCartesian JogCartesian StopMotion");
      panel->tick();  // released: nothing more is sent
      EXPECT_EQ(fake.sent.size(), 4U);
    }
}

TEST_F(JogPanelView, IncrementsAreSentAsStepsInInchesAndRadians) {
  panel->setIncrement(JogIncrement{10.0});
  QTest::mousePress(button("jog+z"), Qt::LeftButton);
  QTest::mouseRelease(button("jog+z"), Qt::LeftButton);
  QTest::mousePress(button("jog-ry"), Qt::LeftButton);
  QTest::mouseRelease(button("jog-ry"), Qt::LeftButton);
  ASSERT_EQ(fake.sequence(), "StepCartesian StopMotion StepCartesian StopMotion");
  EXPECT_EQ(fake.sent[0].index, 2);
  EXPECT_DOUBLE_EQ(fake.sent[0].value, 10.0);
  EXPECT_EQ(fake.sent[2].index, 4);
  EXPECT_NEAR(fake.sent[2].value, -10.0 * std::numbers::pi / 180.0, 1e-15);
}

TEST_F(JogPanelView, JointButtonsSendTheirJointAndSign) {
  int angle = -1, linear = -1;
  for (int j = 0; j < m->realDof(); ++j) (m->realIsAngle(j) ? angle : linear) = j;
  ASSERT_GE(angle, 0);
  ASSERT_GE(linear, 0);
  const int v = m->virtualDof() - 1;
  QTest::mousePress(button(QString("jogVirtual+%1").arg(v)), Qt::LeftButton);
  QTest::mouseRelease(button(QString("jogVirtual+%1").arg(v)), Qt::LeftButton);
  QTest::mousePress(button(QString("jogReal-%1").arg(linear)), Qt::LeftButton);
  QTest::mouseRelease(button(QString("jogReal-%1").arg(linear)), Qt::LeftButton);
  ASSERT_EQ(fake.sequence(), "JogVirtual StopMotion JogReal StopMotion");
  EXPECT_EQ(fake.sent[0].index, v);
  EXPECT_EQ(fake.sent[0].value, 1.0);
  EXPECT_EQ(fake.sent[2].index, linear);
  EXPECT_EQ(fake.sent[2].value, -1.0);

  fake.sent.clear();
  panel->setIncrement(JogIncrement{1.0});
  QTest::mousePress(button(QString("jogReal+%1").arg(angle)), Qt::LeftButton);
  QTest::mouseRelease(button(QString("jogReal+%1").arg(angle)), Qt::LeftButton);
  QTest::mousePress(button(QString("jogReal-%1").arg(linear)), Qt::LeftButton);
  QTest::mouseRelease(button(QString("jogReal-%1").arg(linear)), Qt::LeftButton);
  ASSERT_EQ(fake.sequence(), "StepReal StopMotion StepReal StopMotion");
  EXPECT_EQ(fake.sent[0].index, angle);
  EXPECT_NEAR(fake.sent[0].value, std::numbers::pi / 180.0, 1e-15);  // 1 degree
  EXPECT_EQ(fake.sent[2].index, linear);
  EXPECT_DOUBLE_EQ(fake.sent[2].value, -1.0);  // 1 inch
}

TEST_F(JogPanelView, AComponentTheTaskDoesNotControlIsDisabledInTheToolFrameOnly) {
  ConsoleState s = fake.state;
  s.taskMask = 0x3F & ~(1U << 3);  // rx not controlled
  serve(s);
  EXPECT_TRUE(button("jog+rx")->isEnabled());  // in {B} its followable part moves
  s.frame = ControlFrame::tool();
  s.frameName = "tool";
  serve(s);
  EXPECT_FALSE(button("jog+rx")->isEnabled());
  EXPECT_FALSE(button("jog-rx")->isEnabled());
  EXPECT_NE(button("jog+rx")->toolTip().indexOf("not controlled"), -1);
  for (const char* other : {"jog+x", "jog-y", "jog+ry", "jog-rz"})
    EXPECT_TRUE(button(other)->isEnabled()) << other;
  QTest::mousePress(button("jog+rx"), Qt::LeftButton);  // a disabled button sends nothing
  QTest::mouseRelease(button("jog+rx"), Qt::LeftButton);
  EXPECT_EQ(fake.sequence(), "");
}

TEST_F(JogPanelView, ThePartTheTaskCannotFollowIsShownInItsUnits) {
  auto* label = panel->findChild<QLabel*>("jogUnfollowed");
  ASSERT_TRUE(label);
  EXPECT_TRUE(label->text().isEmpty());
  ConsoleState s = fake.state;
  s.unfollowed[3] = 2.5 * std::numbers::pi / 180.0;
  serve(s);
  EXPECT_NE(label->text().indexOf("wx_P = 2.500 deg/s"), -1) << label->text().toStdString();
  s.unfollowed = Twist::Zero();
  serve(s);
  EXPECT_TRUE(label->text().isEmpty());
}

TEST_F(JogPanelView, AButtonHiddenWhileHeldStopsTheJogWithTheReason) {
  QToolButton* b = button("jog+x");
  QTest::mousePress(b, Qt::LeftButton);
  b->hide();
  panel->tick();
  panel->tick();
  ASSERT_EQ(fake.count(K::HoldLost), 1) << fake.sequence();
  EXPECT_EQ(fake.count(K::JogCartesian), 1);  // no refresh after the loss
  EXPECT_EQ(fake.latest()->kind, K::HoldLost);
  EXPECT_EQ(fake.latest()->text.rfind("jog stopped: ", 0), 0U) << fake.latest()->text;
}

TEST(HoldGuardRefresh, ThreeRefreshesWithinTheDeadmanAtMost50MsApart) {
  EXPECT_EQ(HoldGuard::refreshIntervalMs(0.150), 50);
  EXPECT_EQ(HoldGuard::refreshIntervalMs(0.600), 50);
  EXPECT_EQ(HoldGuard::refreshIntervalMs(0.090), 30);
  EXPECT_EQ(HoldGuard::refreshIntervalMs(0.015), 10);
  for (double t : {0.03, 0.06, 0.12, 0.15})
    EXPECT_LE(3 * HoldGuard::refreshIntervalMs(t), static_cast<int>(std::lround(t * 1000))) << t;
}

}  // namespace
