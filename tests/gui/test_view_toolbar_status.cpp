// The toolbar and the status bar alone against the fake console: the frame, limit-mode,
// null-space and override controls send the core's values; the status bar shows the state.
#include "view_fixture.hpp"

#include "vgt/widgets/console_status.hpp"
#include "vgt/widgets/console_toolbar.hpp"

#include <QAction>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QMainWindow>
#include <QSpinBox>
#include <QStatusBar>

#include <vector>

using namespace vgt;
using namespace vgt::gui;
using K = vgt::gui::test::SentCommand::Kind;

namespace {

class ToolBarView : public test::ViewTest {
 protected:
  void SetUp() override {
    ViewTest::SetUp();
    bar = std::make_unique<ConsoleToolBar>(&fake);
    QObject::connect(hub.get(), &ConsoleHub::stateChanged, bar.get(), &ConsoleToolBar::setState);
    serve();
  }
  template <class T>
  T* child(const char* name) const {
    auto* w = bar->findChild<T*>(name);
    EXPECT_TRUE(w) << name;
    return w;
  }
  void choose(QComboBox* box, int index) {
    box->setCurrentIndex(index);
    emit box->activated(index);  // what a choice by the operator emits
  }
  std::unique_ptr<ConsoleToolBar> bar;
};

TEST_F(ToolBarView, TheStartOverrideIsSentAndTheSpinBoxSendsFractions) {
  // The toolbar was built in SetUp: its first command is the 25 % of the teaching default.
  ASSERT_GE(fake.sent.size(), 1U);
  EXPECT_EQ(fake.sent.front().kind, K::SpeedOverride);
  EXPECT_DOUBLE_EQ(fake.sent.front().value, 0.25);
  fake.sent.clear();
  child<QSpinBox>("override")->setValue(60);
  ASSERT_EQ(fake.sequence(), "SpeedOverride");
  EXPECT_DOUBLE_EQ(fake.latest()->value, 0.60);
  // The override the backend applies is shown, without being sent back.
  fake.sent.clear();
  ConsoleState s = fake.state;
  s.speedOverride = 0.4;
  serve(s);
  EXPECT_EQ(child<QSpinBox>("override")->value(), 40);
  EXPECT_EQ(fake.sequence(), "");
}

TEST_F(ToolBarView, AFrameChoiceSendsTheControlFrameAndItsName) {
  auto* frame = child<QComboBox>("jogFrame");
  fake.sent.clear();
  choose(frame, 1);
  ASSERT_EQ(fake.sequence(), "JogFrame");
  EXPECT_EQ(fake.latest()->frame.kind, ControlFrame::Kind::Tool);
  EXPECT_EQ(fake.latest()->text, "tool");
  choose(frame, 0);
  EXPECT_EQ(fake.latest()->frame.kind, ControlFrame::Kind::Base);
  EXPECT_EQ(fake.latest()->text, "base");
  // "New user frame from current pose": {F} becomes {P} as it is now, fixed in {B}.
  ConsoleState s = fake.state;
  s.toolInBase.translation() = Eigen::Vector3d(101.0, -7.0, 33.0);
  s.toolInBase.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  serve(s);
  ASSERT_EQ(frame->itemText(2).toStdString(), "New user frame from current pose…");
  choose(frame, 2);
  ASSERT_EQ(fake.latest()->kind, K::JogFrame);
  EXPECT_EQ(fake.latest()->frame.kind, ControlFrame::Kind::User);
  EXPECT_TRUE(fake.latest()->frame.pose.isApprox(s.toolInBase, 1e-12));
  EXPECT_EQ(fake.latest()->text, "user1");
  EXPECT_EQ(frame->itemText(2), "user1");
  EXPECT_EQ(frame->currentIndex(), 2);
  // Chosen again later (after the tool frame), it is the same pose, not the present one.
  choose(frame, 1);
  s.toolInBase = Pose::Identity();
  serve(s);
  choose(frame, 2);
  EXPECT_EQ(fake.latest()->frame.kind, ControlFrame::Kind::User);
  EXPECT_NEAR(fake.latest()->frame.pose.translation().x(), 101.0, 1e-12);
  EXPECT_EQ(fake.count(K::JogFrame), 5);
}

TEST_F(ToolBarView, LimitAndNullSpaceChoicesSendTheCoreValues) {
  auto* limits = child<QComboBox>("limitMode");
  auto* ns = child<QComboBox>("nullSpace");
  auto* gain = child<QDoubleSpinBox>("nullSpaceGain");
  fake.sent.clear();
  limits->setCurrentIndex(limits->findText("scale"));
  EXPECT_EQ(fake.latest()->limitMode, LimitMode::Scale);
  limits->setCurrentIndex(limits->findText("sns"));
  EXPECT_EQ(fake.latest()->limitMode, LimitMode::Sns);
  limits->setCurrentIndex(limits->findText("stop"));
  EXPECT_EQ(fake.latest()->limitMode, LimitMode::Stop);
  EXPECT_EQ(fake.count(K::LimitMode), 3);

  const struct {
    const char* text;
    NullSpaceObjective objective;
  } choices[] = {{"ones", NullSpaceObjective::Ones},
                 {"limits", NullSpaceObjective::Limits},
                 {"manip", NullSpaceObjective::Manipulability},
                 {"obstacles", NullSpaceObjective::Obstacles},
                 {"none", NullSpaceObjective::None}};
  for (const auto& c : choices) {
    ns->setCurrentIndex(ns->findText(c.text));
    ASSERT_EQ(fake.latest()->kind, K::NullSpace) << c.text;
    EXPECT_EQ(fake.latest()->nullSpace, c.objective) << c.text;
    EXPECT_DOUBLE_EQ(fake.latest()->value, 0.1) << c.text;
  }
  ns->setCurrentIndex(ns->findText("limits"));
  gain->setValue(0.35);
  EXPECT_EQ(fake.latest()->nullSpace, NullSpaceObjective::Limits);
  EXPECT_DOUBLE_EQ(fake.latest()->value, 0.35);
}

TEST_F(ToolBarView, TheChoosersShowSettingsTheStateChangesWithoutSendingThem) {
  // Settings the backend reports that this toolbar did not choose: a replay's recorded
  // commands, another console's.
  auto* frame = child<QComboBox>("jogFrame");
  auto* limits = child<QComboBox>("limitMode");
  auto* ns = child<QComboBox>("nullSpace");
  auto* gain = child<QDoubleSpinBox>("nullSpaceGain");
  fake.sent.clear();
  ConsoleState s = fake.state;
  Pose p = Pose::Identity();
  p.translation() = Eigen::Vector3d(10, 20, 30);
  s.frame = ControlFrame::user(p);
  s.frameName = "fixture";
  s.limitMode = LimitMode::Sns;
  s.nullSpace = NullSpaceObjective::Limits;
  s.nullSpaceGain = 0.35;
  serve(s);
  EXPECT_EQ(frame->currentText(), "fixture");
  EXPECT_EQ(limits->currentText(), "sns");
  EXPECT_EQ(ns->currentText(), "limits");
  EXPECT_DOUBLE_EQ(gain->value(), 0.35);
  EXPECT_EQ(fake.sequence(), "");  // shown, not sent back
  // Choosing the listed user frame again sends its pose as the state gave it.
  choose(frame, frame->findText("fixture"));
  ASSERT_EQ(fake.sequence(), "JogFrame");
  EXPECT_TRUE(fake.latest()->frame.pose.isApprox(p));
  // The operator's own choice stands while the backend has not reported it yet...
  fake.sent.clear();
  limits->setCurrentIndex(limits->findText("scale"));
  serve(s);  // still sns
  EXPECT_EQ(limits->currentText(), "scale");
  // ...and a later change of the state is shown.
  s.limitMode = LimitMode::Stop;
  s.frame = ControlFrame::tool();
  s.frameName = "tool";
  serve(s);
  EXPECT_EQ(limits->currentText(), "stop");
  EXPECT_EQ(frame->currentIndex(), 1);
  EXPECT_EQ(fake.sequence(), "LimitMode");  // only the operator's scale
}

TEST_F(ToolBarView, EnableFollowsTheModeAndEstopIsSent) {
  QAction* enable = bar->enableAction();
  EXPECT_TRUE(enable->isChecked());  // the fake is Enabled
  fake.sent.clear();
  enable->trigger();
  ASSERT_EQ(fake.sequence(), "Enable");
  EXPECT_FALSE(fake.latest()->on);
  ConsoleState s = fake.state;
  s.mode = Mode::Disabled;
  serve(s);
  EXPECT_FALSE(enable->isChecked());
  EXPECT_TRUE(enable->isEnabled());
  enable->trigger();
  EXPECT_TRUE(fake.latest()->on);
  s.mode = Mode::Fault;
  serve(s);
  EXPECT_FALSE(enable->isEnabled());
  bar->estopAction()->trigger();
  EXPECT_EQ(fake.latest()->kind, K::Estop);
  s.mode = Mode::Jogging;
  serve(s);
  EXPECT_TRUE(enable->isChecked());
  EXPECT_TRUE(enable->isEnabled());
}

TEST_F(ToolBarView, TheJogModeChoosesTheIncrement) {
  std::vector<double> got;
  QObject::connect(bar.get(), &ConsoleToolBar::incrementChanged,
                   [&got](JogIncrement inc) { got.push_back(inc.value); });
  auto* mode = child<QComboBox>("jogMode");
  const double expected[] = {0.1, 1.0, 10.0, 0.0};
  const int order[] = {1, 2, 3, 0};
  for (int k = 0; k < 4; ++k) {
    mode->setCurrentIndex(order[k]);
    ASSERT_EQ(got.size(), static_cast<std::size_t>(k + 1));
    EXPECT_DOUBLE_EQ(got.back(), expected[k]);
  }
}

TEST_F(ToolBarView, TheStatusBarShowsModeFaultFrameAndOverride) {
  QMainWindow w;
  ConsoleStatus status(w.statusBar());
  QObject::connect(hub.get(), &ConsoleHub::stateChanged, &status, &ConsoleStatus::setState);
  ConsoleState s = fake.state;
  s.backend = "sim";
  s.backendState = "connected";
  s.mode = Mode::MovingToTarget;
  s.frame = ControlFrame::user(Pose::Identity());
  s.frameName = "user2";
  s.speedOverride = 0.37;
  serve(s);
  EXPECT_EQ(status.text().toStdString(),
            "Backend: sim (connected) | Mode: Moving | No fault | {F}: user2 | Override: 37 %");
  s.mode = Mode::Fault;
  s.faultReason = "following error L21";
  s.recoveryJoint = 3;
  s.recoveryName = "L21";
  serve(s);
  EXPECT_NE(status.text().indexOf("Mode: Fault | RECOVERY L21"), -1) << status.text().toStdString();
  EXPECT_NE(status.text().indexOf("FAULT: following error L21"), -1);
  s.mode = Mode::PlayingProgram;
  s.recoveryJoint = -1;
  serve(s);
  EXPECT_NE(status.text().indexOf("Mode: Playing | No fault"), -1) << status.text().toStdString();
}

}  // namespace
