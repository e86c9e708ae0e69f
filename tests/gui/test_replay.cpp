// The replay in the console: ReplayConsole shows what the live console showed at each
// recorded cycle; nothing can be commanded; the timeline marks the events where they happened
// and a click on an event goes there; the window is marked REPLAY (and its screenshot, with a
// golden, shows the banner and the fault's red mark).
#include "console_app.hpp"
#include "replay_fixture.hpp"

#include "vgt/widgets/charts_panel.hpp"
#include "vgt/widgets/event_log_panel.hpp"
#include "vgt/widgets/panels.hpp"
#include "vgt/widgets/recorded_session.hpp"
#include "vgt/widgets/replay_console.hpp"
#include "vgt/widgets/timeline_panel.hpp"
#include "vgt/widgets/truss_view.hpp"

#include <gtest/gtest.h>

#include <QAction>
#include <QApplication>
#include <QChartView>
#include <QComboBox>
#include <QDockWidget>
#include <QFile>
#include <QLabel>
#include <QLineSeries>
#include <QSettings>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QTest>
#include <QToolButton>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

namespace vgt::gui::test {
namespace {

// One recorded run for the whole suite (a second of virtual time on the real runtime).
const RecordedRun& run() {
  static const RecordedRun r = recordRun();
  return r;
}

// The same run recorded by the runtime's session recorder into an MCAP file, for the window.
struct RecordedFile {
  QTemporaryDir dir;
  QString path = dir.filePath("vgt-replay-test.mcap");
  RecordedRun run = recordRun(0.6, 0.3, path.toStdString());
};
const RecordedFile& recordedFile() {
  static const RecordedFile f;
  return f;
}

std::unique_ptr<ReplayConsole> replayOf(const RecordedRun& r) {
  return std::make_unique<ReplayConsole>(std::make_unique<KeptRecording>(r.recording), sers());
}

int countCommandNotes(const ConsoleState& s) {
  int n = 0;
  for (const ConsoleEvent& e : s.events) n += e.text == kReplayRefusal ? 1 : 0;
  return n;
}

TEST(ReplayConsole, ShowsWhatTheLiveConsoleShowedAtEachCycle) {
  const RecordedRun& r = run();
  ASSERT_GT(r.recording.cycles.size(), 200u);
  ASSERT_GT(r.faultTime, 0.0) << "the run has its drive fault";
  auto replay = replayOf(r);
  const Manipulator& m = replay->manipulator();
  ConsoleState s;
  bool sawFault = false, sawJog = false;
  for (std::size_t k = 0; k < r.recording.cycles.size(); k += 7) {
    const RuntimeSnapshot& cycle = r.recording.cycles[k];
    const ConsoleState& live = r.live[k];
    // Anywhere within the cycle's period: that cycle.
    replay->clock().seek(cycle.time + 0.4 * r.recording.controlPeriod);
    ASSERT_TRUE(replay->snapshot(s));
    EXPECT_EQ(replay->cycle(), cycle.cycle);
    // The runtime's own values of that cycle, as the loop published them.
    EXPECT_EQ(s.time, cycle.time);
    EXPECT_EQ(s.mode, cycle.mode);
    EXPECT_EQ(s.phi, cycle.phi);
    EXPECT_EQ(s.realCommanded, cycle.realCommanded);
    EXPECT_EQ(s.realMeasured, cycle.realMeasured);
    EXPECT_TRUE(s.toolInBase.isApprox(cycle.pose, 1e-12));
    EXPECT_EQ(s.sigmaMin, cycle.sigmaMin);
    EXPECT_EQ(s.unfollowed, cycle.unfollowable);
    // And what the live console showed after it.
    EXPECT_EQ(s.mode, live.mode) << k;
    EXPECT_EQ(s.faultReason, live.faultReason) << k;
    EXPECT_EQ(s.estopLatched, live.estopLatched);
    EXPECT_EQ(s.phi, live.phi) << k;
    EXPECT_EQ(s.realCommanded, live.realCommanded) << k;
    EXPECT_EQ(s.realMeasured, live.realMeasured) << k;
    EXPECT_TRUE(s.toolInBase.isApprox(live.toolInBase, 1e-12)) << k;
    EXPECT_EQ(s.sigmaMin, live.sigmaMin);
    EXPECT_NEAR(s.paperDiscrepancy, live.paperDiscrepancy, 1e-12);
    EXPECT_EQ(s.speedOverride, live.speedOverride);
    EXPECT_EQ(s.connected, live.connected);
    // {P} as the exact chain puts it at the recorded Phi: the pose is the recorded one.
    EXPECT_LT(
        (m.chain(VirtualModel::Exact).forward(s.phi).translation() - s.toolInBase.translation())
            .norm(),
        1e-6);
    for (int i = 0; i < m.virtualDof(); ++i) {
      EXPECT_LE(s.phiMin[i], s.phi[i] + 1e-9);
      EXPECT_GE(s.phiMax[i], s.phi[i] - 1e-9);
    }
    // The events up to the position, in order, as the live console had them.
    ASSERT_EQ(s.events.size(), live.events.size()) << "cycle " << k;
    for (std::size_t i = 0; i < s.events.size(); ++i) {
      EXPECT_EQ(s.events[i].text, live.events[i].text);
      EXPECT_EQ(s.events[i].severity, live.events[i].severity);
      EXPECT_EQ(s.events[i].time, live.events[i].time);
    }
    sawFault |= s.mode == Mode::Fault;
    sawJog |= s.mode == Mode::Jogging;
  }
  EXPECT_TRUE(sawFault);
  EXPECT_TRUE(sawJog);
  // Before the start: the first cycle.
  replay->clock().seek(-1.0);
  replay->snapshot(s);
  EXPECT_EQ(s.phi, r.live.front().phi);
}

TEST(ReplayConsole, ReadsTheRecordingOnlyWhenThePositionMoves) {
  const RecordedRun& r = run();
  auto src = std::make_unique<KeptRecording>(r.recording);
  const KeptRecording* kept = src.get();
  ReplayConsole replay(std::move(src), sers());
  ConsoleState a, b;
  replay.snapshot(a);
  const int reads = kept->reads;
  replay.snapshot(b);
  EXPECT_EQ(kept->reads, reads);
  EXPECT_EQ(a.sequence, b.sequence);
  replay.clock().stepForward();
  replay.snapshot(b);
  EXPECT_EQ(kept->reads, reads + 1);
  EXPECT_GT(b.sequence, a.sequence);
}

TEST(ReplayConsole, EveryCommandIsRefusedWithOneNoteAndNoEffect) {
  const RecordedRun& r = run();
  auto replay = replayOf(r);
  replay->clock().seek(0.5 * (replay->clock().start() + replay->clock().end()));
  ConsoleState before, after;
  replay->snapshot(before);
  const double at = replay->clock().position();
  ASSERT_EQ(countCommandNotes(before), 0);
  ConsoleCommands& c = *replay;
  c.enable(true);
  c.estop();
  c.acknowledge(0);
  c.reset();
  c.permitRecovery(0);
  c.setSpeedOverride(0.1);
  c.setJogFrame(ControlFrame{ControlFrame::Kind::Tool, Pose::Identity()}, "tool");
  c.setLimitMode(LimitMode::Sns);
  c.setNullSpace(NullSpaceObjective::Ones, 1.0);
  c.setCell(ObstacleSet{{Obstacle{}}, {"x"}}, "cell.json");
  c.setClearance(5.0);
  c.jogCartesian((Twist() << 1, 0, 0, 0, 0, 0).finished());
  c.jogVirtual(0, 1.0);
  c.jogReal(0, 1.0);
  c.stepCartesian(2, 1.0);
  c.stepVirtual(0, 0.1);
  c.stepReal(0, 0.1);
  MoveTarget t;
  t.kind = MoveTarget::Kind::Virtual;
  t.joints = before.phi;
  c.moveTo(t);
  c.playProgram(std::make_shared<Program>(), 0, false);
  c.refreshHold();
  c.stopMotion();
  c.holdLost("focus lost");
  c.noteWarning("a view's warning");
  replay->snapshot(after);
  EXPECT_EQ(countCommandNotes(after), 1);
  EXPECT_EQ(after.events.size(), before.events.size() + 1);
  EXPECT_EQ(replay->clock().position(), at);
  EXPECT_EQ(after.phi, before.phi);
  EXPECT_EQ(after.mode, before.mode);
  EXPECT_EQ(after.speedOverride, before.speedOverride);
  EXPECT_EQ(after.frameName, "base");
  EXPECT_EQ(after.limitMode, before.limitMode);
  EXPECT_EQ(after.nullSpace, before.nullSpace);
  EXPECT_TRUE(after.cell.obstacles.empty());
  EXPECT_EQ(after.clearance, before.clearance);
  // Still one note wherever the replay goes.
  c.enable(true);
  replay->clock().seek(replay->clock().start());
  replay->snapshot(after);
  EXPECT_EQ(countCommandNotes(after), 1);
}

TEST(RecordedSession, ABadAttachmentNamesTheRecordingTheFieldAndTheReason) {
  const RecordedRun& r = run();
  auto open = [&](const std::string& desc, const std::string& cell, const std::string& settings) {
    return replayRecordedSession(std::make_unique<KeptRecording>(r.recording), desc, cell,
                                 settings);
  };
  auto none = open("", "", "");
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().find("/tmp/vgt-replay-test.mcap"), std::string::npos) << none.error();
  EXPECT_NE(none.error().find("no manipulator description"), std::string::npos);
  auto bad = open(R"({"name": "x", "chain": 3})", "", "");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().find("/tmp/vgt-replay-test.mcap"), std::string::npos) << bad.error();
  EXPECT_NE(bad.error().find("manipulator description"), std::string::npos) << bad.error();
  // A good description with a bad cell and bad settings.
  QFile f(QString(VGT_SOURCE_DIR) + "/resources/configs/sers-8dof.json");
  ASSERT_TRUE(f.open(QIODevice::ReadOnly));
  const std::string desc = f.readAll().toStdString();
  auto badCell = open(
      desc, R"({"format": "vgt-obstacles", "version": 1, "obstacles": [{"type": "cone"}]})", "");
  ASSERT_FALSE(badCell);
  EXPECT_NE(badCell.error().find("cell attachment"), std::string::npos) << badCell.error();
  EXPECT_NE(badCell.error().find("/obstacles/0"), std::string::npos) << badCell.error();
  auto badSettings = open(desc, "", R"({"clearance": "far"})");
  ASSERT_FALSE(badSettings);
  EXPECT_NE(badSettings.error().find("/clearance"), std::string::npos) << badSettings.error();
  auto good = open(desc, "", R"({"clearance": 3.5})");
  ASSERT_TRUE(good) << good.error();
  EXPECT_EQ(good->manipulator->name(), sers()->name());
  ConsoleState s;
  good->console->snapshot(s);
  EXPECT_EQ(s.clearance, 3.5);
}

// ---- the widgets ----------------------------------------------------------------------------

// A recording of 10 s with an event of each severity at known times.
KeptRecording markedRecording() {
  KeptRecording k;
  k.controlPeriod = 0.004;
  for (int i = 0; i <= 2500; ++i) {
    RuntimeSnapshot s;
    s.cycle = 100 + static_cast<std::uint64_t>(i);
    s.time = i * 0.004;
    k.cycles.push_back(s);
  }
  auto add = [&k](double t, Severity sev, const char* text) {
    Event e;
    e.time = t;
    e.severity = sev;
    std::snprintf(e.text, sizeof e.text, "%s", text);
    k.log.push_back(e);
  };
  add(2.0, Severity::Info, "enabled");
  add(5.0, Severity::Warning, "L11 min");
  add(7.5, Severity::Error, "L22: drive fault");
  return k;
}

TEST(TimelinePanel, MarksEachEventAtItsTimeInItsColour) {
  ReplayConsole replay(std::make_unique<KeptRecording>(markedRecording()), sers());
  TimelinePanel panel(&replay);
  panel.resize(900, 40);
  panel.show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&panel));
  TimelineTrack* track = panel.track();
  const QImage img = track->grab().toImage();
  const double usable = track->width() - 2 * TimelineTrack::kMargin;
  const int y = track->height() / 2;
  const struct {
    double t;
    QColor c;
  } expected[] = {
      {2.0, QColor(144, 144, 144)}, {5.0, QColor(255, 176, 0)}, {7.5, QColor(208, 16, 16)}};
  for (const auto& e : expected) {
    const int x = static_cast<int>(std::lround(TimelineTrack::kMargin + e.t / 10.0 * usable));
    const QColor got = img.pixelColor(x, y);
    EXPECT_LT(std::abs(got.red() - e.c.red()) + std::abs(got.green() - e.c.green()) +
                  std::abs(got.blue() - e.c.blue()),
              30)
        << "t " << e.t << " at x " << x << ": " << got.name().toStdString();
    // Off the mark: the track, not the marker colour.
    EXPECT_NE(img.pixelColor(x + 6, y), e.c);
    EXPECT_NE(img.pixelColor(x - 6, y), e.c);
  }
  // The position (the start) is the blue line at the left end.
  EXPECT_EQ(img.pixelColor(TimelineTrack::kMargin, y), TimelineTrack::positionColor());
}

TEST(TimelinePanel, ButtonsSpeedsAndTheReadout) {
  ReplayConsole replay(std::make_unique<KeptRecording>(markedRecording()), sers());
  ConsoleHub hub(&replay);
  TimelinePanel panel(&replay);
  QObject::connect(&hub, &ConsoleHub::stateChanged, &panel, &TimelinePanel::setState);
  auto* forward = panel.findChild<QToolButton*>("timelineStepForward");
  auto* back = panel.findChild<QToolButton*>("timelineStepBack");
  auto* play = panel.findChild<QToolButton*>("timelinePlay");
  auto* reverse = panel.findChild<QToolButton*>("timelineReverse");
  auto* speed = panel.findChild<QComboBox*>("timelineSpeed");
  ASSERT_TRUE(forward && back && play && reverse && speed);
  EXPECT_EQ(speed->count(), 7);
  for (int i = 0; i < 3; ++i) forward->click();
  back->click();
  hub.pump();
  EXPECT_NEAR(replay.clock().position(), 2 * 0.004, 1e-12);
  EXPECT_EQ(panel.readout(), QString("0.008 s / 10.000 s · cycle 102"));
  speed->setCurrentIndex(speed->findData(5.0));
  play->click();
  EXPECT_TRUE(replay.clock().playing());
  panel.tick(0.2);
  EXPECT_NEAR(replay.clock().position(), 0.008 + 1.0, 1e-9);
  reverse->click();
  panel.tick(0.1);
  EXPECT_NEAR(replay.clock().position(), 0.508, 1e-9);
  play->click();
  EXPECT_FALSE(replay.clock().playing());
  hub.pump();
  EXPECT_EQ(panel.readout(), QString("0.508 s / 10.000 s · cycle 227"));
  // A press on the track at 3/4 of its span goes there.
  panel.resize(900, 40);
  panel.show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&panel));
  TimelineTrack* track = panel.track();
  const double usable = track->width() - 2 * TimelineTrack::kMargin;
  QTest::mouseClick(track, Qt::LeftButton, {},
                    QPoint(static_cast<int>(TimelineTrack::kMargin + 0.75 * usable), 10));
  EXPECT_NEAR(replay.clock().position(), 7.5, 10.0 / usable);
}

class ReplayWindow : public ::testing::Test {
 protected:
  void SetUp() override {
    QSettings().clear();
    QString err;
    std::optional<Session> opened = openReplaySession(recordedFile().path, &err);
    ASSERT_TRUE(opened) << err.toStdString();
    session = std::move(*opened);
    replay = session.replay.get();
    window = std::make_unique<MainWindow>(session, static_cast<int>(TrussView::Renderer::Painter));
    window->resize(1280, 800);
    window->show();
    window->activateWindow();
    ASSERT_TRUE(QTest::qWaitForWindowActive(window.get()));
    // Once shown, the window places itself on the (small) offscreen screen: the size the
    // screenshot is made at, again.
    QCoreApplication::processEvents();
    window->resize(1280, 800);
    pump();
  }
  void pump() {
    window->hub()->pump();
    QCoreApplication::processEvents();
  }
  Session session;
  ReplayConsole* replay = nullptr;
  std::unique_ptr<MainWindow> window;
};

TEST_F(ReplayWindow, IsMarkedReplayAndCommandsNothing) {
  EXPECT_TRUE(window->windowTitle().startsWith("REPLAY — vgt-replay-test.mcap"))
      << window->windowTitle().toStdString();
  ASSERT_NE(window->replayBanner(), nullptr);
  EXPECT_TRUE(window->replayBanner()->isVisible());
  EXPECT_EQ(window->replayBanner()->text().trimmed(), "REPLAY");
  ASSERT_NE(window->timeline(), nullptr);
  EXPECT_TRUE(window->timeline()->isVisible());
  EXPECT_FALSE(window->jogPanel()->isEnabled());
  EXPECT_FALSE(window->consoleToolBar()->isEnabled());
  // Building the window commanded nothing the operator would be told about.
  EXPECT_EQ(countCommandNotes(window->hub()->state()), 0);
  // The E-stop and enable actions (a key can still reach them): no crash, no effect.
  ConsoleState before;
  replay->snapshot(before);
  window->consoleToolBar()->estopAction()->trigger();
  window->consoleToolBar()->enableAction()->trigger();
  QTest::keyClick(window.get(), Qt::Key_Escape);
  pump();
  EXPECT_EQ(countCommandNotes(window->hub()->state()), 1);
  EXPECT_EQ(window->hub()->state().phi, before.phi);
  EXPECT_EQ(window->hub()->state().mode, before.mode);
}

TEST_F(ReplayWindow, ClickingAnEventGoesToItsTime) {
  const RecordedRun& r = recordedFile().run;
  replay->clock().seek(replay->clock().end());
  pump();
  auto* table = window->events()->findChild<QTableWidget*>("eventTable");
  ASSERT_NE(table, nullptr);
  window->findChild<QDockWidget*>("dockEvents")->raise();
  QCoreApplication::processEvents();
  int row = -1;
  for (int i = 0; i < table->rowCount(); ++i)
    if (table->item(i, 2)->text().contains("drive fault")) row = i;
  ASSERT_GE(row, 0);
  const QRect cell = table->visualItemRect(table->item(row, 1));
  QTest::mouseClick(table->viewport(), Qt::LeftButton, {}, cell.center());
  EXPECT_DOUBLE_EQ(replay->clock().position(), r.faultTime);
  pump();
  EXPECT_EQ(window->hub()->state().mode, Mode::Fault);
  EXPECT_TRUE(window->timeline()->readout().startsWith(QString::number(r.faultTime, 'f', 3)))
      << window->timeline()->readout().toStdString();
}

TEST_F(ReplayWindow, TheChartsDrawTheRecordedStretchAgainAfterAJumpBack) {
  const RecordedRun& r = recordedFile().run;
  const Manipulator& m = replay->manipulator();
  auto* view = window->findChild<ChartsPanel*>()->findChild<QChartView*>("chartView");
  ASSERT_NE(view, nullptr);
  replay->clock().seek(replay->clock().end());
  pump();
  const double back = replay->clock().start() + 0.5;
  replay->clock().seek(back);
  pump();
  // The first joint line (after the min and max lines): by default the last linear actuators.
  auto* line = static_cast<QLineSeries*>(view->chart()->series()[2]);
  int joint = -1;
  for (int j = 0; j < m.realDof(); ++j)
    if (line->name().toStdString() == m.realNames()[static_cast<std::size_t>(j)]) joint = j;
  ASSERT_GE(joint, 0) << line->name().toStdString();
  // Every 50 ms from the recording's start to the position, each the recorded value then: the
  // last cycle at or before the sample's time, as a fraction of the joint's range.
  ASSERT_GE(line->count(), 10);
  EXPECT_LE(line->count(), 12);
  const double range = m.realMax()[joint] - m.realMin()[joint];
  const double now = window->hub()->state().time;  // the shown cycle's: the axis's 0 s
  EXPECT_LE(now, back);
  // A sample's time may fall on a cycle's: either side of it is the recorded value.
  const auto recordedAt = [&](double t) {
    const auto& cycles = r.recording.cycles;
    auto it = std::upper_bound(cycles.begin(), cycles.end(), t,
                               [](double v, const RuntimeSnapshot& s) { return v < s.time; });
    return it == cycles.begin() ? -1.0
                                : ((it - 1)->realMeasured[joint] - m.realMin()[joint]) / range;
  };
  for (int k = 0; k < line->count(); ++k) {
    const QPointF p = line->at(k);
    const double t = now + p.x();
    EXPECT_GE(t, replay->clock().start() - 1e-9);
    const double before = recordedAt(t - 1e-9), after = recordedAt(t + 1e-9);
    EXPECT_TRUE(std::abs(p.y() - before) < 1e-12 || std::abs(p.y() - after) < 1e-12)
        << "sample " << k << " at " << t << ": " << p.y() << " against " << before << " or "
        << after;
  }
  EXPECT_DOUBLE_EQ(line->at(line->count() - 1).x(), 0.0);
}

TEST_F(ReplayWindow, Screenshot) {
  const RecordedRun& r = recordedFile().run;
  replay->clock().seek(r.faultTime + 0.15);
  pump();
  window->trussView()->fit();
  pump();
  const QImage img = window->grab().toImage();
  EXPECT_EQ(img.size(), QSize(1280, 800));
  // The banner, in its colour, where the window shows it.
  QLabel* banner = window->replayBanner();
  const QRect bannerRect(banner->mapTo(window.get(), QPoint(0, 0)), banner->size());
  EXPECT_GT(countColor(img.copy(bannerRect), replayBannerColor(), 10),
            bannerRect.width() * bannerRect.height() / 3);
  // The fault's mark is red on the window's timeline where the fault's time lies.
  TimelineTrack* track = window->timeline()->track();
  const double usable = track->width() - 2 * TimelineTrack::kMargin;
  const double f =
      (r.faultTime - replay->clock().start()) / (replay->clock().end() - replay->clock().start());
  const QPoint at = track->mapTo(
      window.get(), QPoint(static_cast<int>(std::lround(TimelineTrack::kMargin + f * usable)),
                           track->height() / 2));
  const QColor red = img.pixelColor(at);
  EXPECT_GT(red.red(), 180) << red.name().toStdString();
  EXPECT_LT(red.green(), 60) << red.name().toStdString();
  // The truss is drawn.
  EXPECT_GT(countHue(window->trussView()->grab().toImage(), palette::actuatorGreen), 50);
  img.save(artifactPath("console-replay"));
  const std::string why = checkGolden(img, "console-replay-offscreen", 0.03, 8.0);
  EXPECT_TRUE(why.empty()) << why;
}

}  // namespace
}  // namespace vgt::gui::test
