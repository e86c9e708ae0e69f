// The readouts and the event log alone against the fake console: the numbers in the
// operator's units, the limit colouring of the gauges, the pose in {F}, the events newest
// first, and the acknowledge / reset / recovery commands.
#include "view_fixture.hpp"

#include "vgt/widgets/event_log_panel.hpp"
#include "vgt/widgets/readouts_panel.hpp"
#include "vgt/widgets/truss_scene.hpp"

#include <QLabel>
#include <QProgressBar>
#include <QPushButton>
#include <QTableWidget>

#include <numbers>

using namespace vgt;
using namespace vgt::gui;
using K = vgt::gui::test::SentCommand::Kind;

namespace {

class ReadoutsView : public test::ViewTest {
 protected:
  void SetUp() override {
    ViewTest::SetUp();
    panel = std::make_unique<ReadoutsPanel>(m);
    QObject::connect(hub.get(), &ConsoleHub::stateChanged, panel.get(), &ReadoutsPanel::setState);
  }
  QTableWidget* real() const { return panel->findChild<QTableWidget*>("realTable"); }
  QString label(const char* name) const { return panel->findChild<QLabel*>(name)->text(); }
  std::unique_ptr<ReadoutsPanel> panel;
};

TEST_F(ReadoutsView, RealJointsInDegreesAndInchesWithTheLimitColours) {
  int angle = -1, linear = -1;
  for (int j = 0; j < m->realDof(); ++j) (m->realIsAngle(j) ? angle : linear) = j;
  ASSERT_GE(angle, 0);
  ASSERT_GE(linear, 0);
  ConsoleState s = fake.state;
  const auto at = [this](int j, double f) {
    return m->realMin()[j] + f * (m->realMax()[j] - m->realMin()[j]);
  };
  for (int j = 0; j < m->realDof(); ++j) s.realCommanded[j] = s.realMeasured[j] = at(j, 0.5);
  s.realMeasured[linear] = at(linear, 0.02);  // 2 % of the range from its minimum: red
  s.realCommanded[linear] = at(linear, 0.03);
  s.realMeasured[angle] = at(angle, 0.9);  // 10 %: amber
  serve(s);
  ASSERT_TRUE(real());
  EXPECT_NEAR(real()->item(angle, 2)->text().toDouble(),
              s.realMeasured[angle] * 180.0 / std::numbers::pi, 0.006);
  EXPECT_NEAR(real()->item(linear, 1)->text().toDouble(), s.realCommanded[linear], 6e-4);
  EXPECT_NEAR(real()->item(linear, 2)->text().toDouble(), s.realMeasured[linear], 6e-4);
  EXPECT_NEAR(real()->item(linear, 3)->text().toDouble(), m->realMin()[linear], 6e-4);
  auto chunk = [this](int j) {
    return static_cast<QProgressBar*>(real()->cellWidget(j, 5))->styleSheet();
  };
  const auto colour = [](const QColor& c) { return QString("background: %1;").arg(c.name()); };
  EXPECT_NE(chunk(linear).indexOf(colour(palette::actuatorRed)), -1) << chunk(linear).toStdString();
  EXPECT_NE(chunk(angle).indexOf(colour(palette::actuatorAmber)), -1) << chunk(angle).toStdString();
  for (int j = 0; j < m->realDof(); ++j)
    if (j != linear && j != angle) {
      EXPECT_NE(chunk(j).indexOf(colour(palette::actuatorGreen)), -1) << j;
    }
  EXPECT_EQ(static_cast<QProgressBar*>(real()->cellWidget(linear, 5))->value(), 20);  // of 1000
}

TEST_F(ReadoutsView, ThePoseIsShownInTheJogFrame) {
  ConsoleState s = fake.state;
  s.toolInBase = Pose::Identity();
  s.toolInBase.translation() = Eigen::Vector3d(110, 5, 3);
  s.toolInBase.linear() = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  s.frame = ControlFrame::user(Pose::Identity());
  s.frameInBase = Pose::Identity();
  s.frameInBase.translation() = Eigen::Vector3d(10, 0, 0);
  s.frameName = "user1";
  serve(s);
  const QString pose = label("poseReadout");
  EXPECT_NE(pose.indexOf("x 100.000  y 5.000  z 3.000 in"), -1) << pose.toStdString();
  EXPECT_NE(pose.indexOf(QString("yaw %1 deg").arg(0.5 * 180 / std::numbers::pi, 0, 'f', 2)), -1)
      << pose.toStdString();
  EXPECT_NE(pose.indexOf("(in user1)"), -1);
}

TEST_F(ReadoutsView, SingularityColourAndLoopStatistics) {
  ConsoleState s = fake.state;
  s.sigmaMin = 0.005;  // below red (0.01)
  s.loop.nominalPeriod = 0.004;
  s.loop.periodP50 = 0.004;
  s.loop.periodP99 = 0.0042;
  s.loop.periodMax = 0.0061;
  s.loop.overruns = 3;
  s.loop.cycles = 12000;
  serve(s);
  EXPECT_NE(label("singularity").indexOf(palette::actuatorRed.name()), -1);
  EXPECT_EQ(label("loopStats").toStdString(), "p99 4.200 of 4.00 ms · 3 overruns");
  EXPECT_EQ(panel->findChild<QLabel*>("loopStats")->toolTip().toStdString(),
            "nominal 4.00 ms · p50 4.000 · p99 4.200 · max 6.100 ms · 3 overruns · 12000 cycles");
  s.sigmaMin = 0.03;  // amber
  serve(s);
  EXPECT_NE(label("singularity").indexOf(palette::actuatorAmber.name()), -1);
  s.sigmaMin = 0.2;
  serve(s);
  EXPECT_NE(label("singularity").indexOf(palette::actuatorGreen.name()), -1);
}

TEST_F(ReadoutsView, NoSingularityNumberBeforeTheBackendIsConnected) {
  ConsoleState s = fake.state;
  s.connected = false;
  s.sigmaMin = 0.0;  // what a snapshot holds before any configuration is known
  s.conditionNumber = 0.0;
  serve(s);
  EXPECT_EQ(label("singularity").toStdString(), "—");
  s.connected = true;
  s.sigmaMin = 0.5;
  s.conditionNumber = 12.34;
  serve(s);
  EXPECT_NE(label("singularity").indexOf("sigma_min 0.5, condition 12.3"), -1)
      << label("singularity").toStdString();
  EXPECT_NE(label("singularity").indexOf(palette::actuatorGreen.name()), -1);
}

TEST_F(ReadoutsView, TheClearanceNamesTheMemberAndTheObstacleInItsBand) {
  ConsoleState s = fake.state;
  serve(s);
  EXPECT_EQ(label("clearanceReadout").toStdString(), "no cell");
  s.cell.obstacles.push_back(SphereObstacle{Eigen::Vector3d(150, 40, 0), 10.0});
  s.cell.names.push_back("pipe");
  s.clearance = 2.0;
  s.nearest.member = 7;
  s.nearest.obstacle = 0;
  s.nearestMember = "module 2 batten L22";
  s.nearestObstacle = "pipe";
  // Green from twice the clearance on, amber under it, red under the clearance itself.
  const struct {
    double distance;
    QColor colour;
    const char* shown;
  } cases[] = {{5.3, palette::actuatorGreen, "5.3"},  {4.0, palette::actuatorGreen, "4.0"},
               {3.96, palette::actuatorAmber, "4.0"}, {2.0, palette::actuatorAmber, "2.0"},
               {1.94, palette::actuatorRed, "1.9"},   {-0.5, palette::actuatorRed, "-0.5"}};
  for (const auto& c : cases) {
    s.nearest.distance = c.distance;
    serve(s);
    const QString text = label("clearanceReadout");
    EXPECT_NE(text.indexOf(QString("%1 in — module 2 batten L22 to pipe").arg(c.shown)), -1)
        << text.toStdString();
    EXPECT_NE(text.indexOf(c.colour.name()), -1) << c.distance << " " << text.toStdString();
  }
  s.nearest = Clearance{};  // a cell but no pair (not assembled)
  serve(s);
  EXPECT_EQ(label("clearanceReadout").toStdString(), "—");
}

// ---------------------------------------------------------------------------------------------

class EventLogView : public test::ViewTest {
 protected:
  void SetUp() override {
    ViewTest::SetUp();
    panel = std::make_unique<EventLogPanel>(&fake);
    QObject::connect(hub.get(), &ConsoleHub::stateChanged, panel.get(), &EventLogPanel::setState);
    table = panel->findChild<QTableWidget*>("eventTable");
    ASSERT_TRUE(table);
  }
  static ConsoleEvent event(std::uint64_t id, Severity s, EventKind k, const char* text,
                            bool acked) {
    ConsoleEvent e;
    e.id = id;
    e.time = static_cast<double>(id);
    e.severity = s;
    e.kind = k;
    e.text = text;
    e.acknowledged = acked;
    return e;
  }
  QPushButton* push(const char* name) const { return panel->findChild<QPushButton*>(name); }
  std::unique_ptr<EventLogPanel> panel;
  QTableWidget* table = nullptr;
};

TEST_F(EventLogView, NewestFirstWithSeverityAndAnUnacknowledgedFault) {
  ConsoleState s = fake.state;
  s.mode = Mode::Fault;
  s.events = {event(1, Severity::Info, EventKind::ModeChange, "enabled", true),
              event(2, Severity::Warning, EventKind::Deadman, "deadman released", true),
              event(3, Severity::Error, EventKind::Fault, "following error L21", false)};
  serve(s);
  ASSERT_EQ(panel->rowCount(), 3);
  EXPECT_EQ(table->item(0, 2)->text(), "following error L21");
  EXPECT_EQ(table->item(0, 1)->text(), "fault (unacknowledged)");
  EXPECT_EQ(table->item(0, 0)->text(), "3.00");
  EXPECT_EQ(table->item(0, 1)->background().color(), QColor(235, 60, 60));
  EXPECT_EQ(table->item(1, 1)->text(), "warning");
  EXPECT_EQ(table->item(1, 1)->background().color(), QColor(255, 235, 180));
  EXPECT_EQ(table->item(2, 1)->text(), "info");
  EXPECT_EQ(table->item(2, 2)->text(), "enabled");
  // Reset only once every fault is acknowledged.
  EXPECT_FALSE(panel->resetEnabled());
  ASSERT_TRUE(push("ackFaults")->isEnabled());
  fake.sent.clear();
  push("ackFaults")->click();
  ASSERT_EQ(fake.sequence(), "Acknowledge");
  EXPECT_EQ(fake.latest()->eventId, 0U);  // all
  s.events.back().acknowledged = true;
  serve(s);
  EXPECT_EQ(table->item(0, 1)->text(), "fault");
  EXPECT_EQ(table->item(0, 1)->background().color(), QColor(255, 210, 210));
  EXPECT_FALSE(push("ackFaults")->isEnabled());
  ASSERT_TRUE(panel->resetEnabled());
  push("resetFaults")->click();
  EXPECT_EQ(fake.sequence(), "Acknowledge Reset");
  s.mode = Mode::Disabled;  // no fault: nothing to reset
  serve(s);
  EXPECT_FALSE(panel->resetEnabled());
}

TEST_F(EventLogView, RecoveryIsOfferedForTheJointOutsideItsLimitsAndSentOnlyWhenConfirmed) {
  QPushButton* recover = push("recoverJoint");
  ASSERT_TRUE(recover);
  serve();
  EXPECT_TRUE(recover->isHidden());
  ConsoleState s = fake.state;
  s.mode = Mode::Fault;
  s.recoverableJoint = 4;
  s.recoverableName = "L31";
  serve(s);
  EXPECT_FALSE(recover->isHidden());
  EXPECT_NE(recover->text().indexOf("Recover L31"), -1);
  QString asked;
  bool answer = false;
  panel->confirmRecovery = [&](const QString& joint) {
    asked = joint;
    return answer;
  };
  fake.sent.clear();
  recover->click();
  EXPECT_EQ(asked, "L31");
  EXPECT_EQ(fake.sequence(), "");  // declined
  answer = true;
  recover->click();
  ASSERT_EQ(fake.sequence(), "PermitRecovery");
  EXPECT_EQ(fake.latest()->index, 4);
  s.recoverableJoint = -1;
  serve(s);
  EXPECT_TRUE(recover->isHidden());
}

}  // namespace
