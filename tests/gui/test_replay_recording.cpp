// The replay of a real recording: a session of the runtime in virtual time, recorded by its
// session recorder into an MCAP file, opened as vgt-console --replay opens it, shows at every
// cycle what the live console showed then. And a file that is no recording is refused with
// its name and the reason.
#include "console_app.hpp"
#include "console_fixture.hpp"
#include "replay_fixture.hpp"

#include "vgt/widgets/jog_panel.hpp"
#include "vgt/widgets/timeline_panel.hpp"
#include "vgt/widgets/truss_view.hpp"

#include <gtest/gtest.h>

#include <QFile>
#include <QLabel>
#include <QTemporaryDir>

#include <cmath>
#include <string>
#include <variant>

namespace vgt::gui::test {
namespace {

// The same kind of shape at the same place, to a micro-inch (the recording keeps the cell as a
// vgt-obstacles file, in its decimal precision).
bool sameShape(const Obstacle& a, const Obstacle& b) {
  constexpr double tol = 1e-6;
  if (a.index() != b.index()) return false;
  if (const auto* s = std::get_if<SphereObstacle>(&a)) {
    const auto& t = std::get<SphereObstacle>(b);
    return (s->centre - t.centre).norm() < tol && std::abs(s->radius - t.radius) < tol;
  }
  if (const auto* x = std::get_if<BoxObstacle>(&a)) {
    const auto& y = std::get<BoxObstacle>(b);
    return (x->pose.matrix() - y.pose.matrix()).norm() < tol &&
           (x->halfExtents - y.halfExtents).norm() < tol;
  }
  const auto& c = std::get<CapsuleObstacle>(a);
  const auto& d = std::get<CapsuleObstacle>(b);
  return (c.a - d.a).norm() < tol && (c.b - d.b).norm() < tol &&
         std::abs(c.radius - d.radius) < tol;
}

TEST(ReplayOfARecording, ShowsAtEachCycleWhatTheLiveConsoleShowed) {
  QTemporaryDir dir;
  ASSERT_TRUE(dir.isValid());
  const QString path = dir.filePath("session.mcap");
  const RecordedRun run = recordRun(0.6, 0.3, path.toStdString());
  ASSERT_GT(run.faultTime, 0.0);
  QString err;
  std::optional<Session> session = openReplaySession(path, &err);
  ASSERT_TRUE(session) << err.toStdString();
  ASSERT_TRUE(session->replay);
  EXPECT_FALSE(session->backend);
  EXPECT_EQ(session->manipulator->name(), sers()->name());
  ReplayConsole& replay = *session->replay;
  // The recording's own period and span hold the recorded cycles.
  EXPECT_DOUBLE_EQ(replay.clock().period(), run.recording.controlPeriod);
  EXPECT_LE(replay.clock().start(), run.recording.cycles.front().time + 1e-9);
  EXPECT_GE(replay.clock().end(), run.recording.cycles.back().time - 1e-9);
  ConsoleState s;
  int compared = 0;
  for (std::size_t k = 0; k < run.recording.cycles.size(); k += 5) {
    const RuntimeSnapshot& cycle = run.recording.cycles[k];
    const ConsoleState& live = run.live[k];
    replay.clock().seek(cycle.time);
    ASSERT_TRUE(replay.snapshot(s));
    ASSERT_TRUE(replay.readError().empty()) << replay.readError();
    EXPECT_EQ(replay.cycle(), cycle.cycle);
    EXPECT_EQ(s.mode, live.mode) << k;
    EXPECT_EQ(s.faultReason, live.faultReason) << k;
    for (int j = 0; j < live.phi.size(); ++j) EXPECT_NEAR(s.phi[j], live.phi[j], 1e-12) << k;
    for (int j = 0; j < live.realCommanded.size(); ++j) {
      EXPECT_NEAR(s.realCommanded[j], live.realCommanded[j], 1e-12) << k;
      EXPECT_NEAR(s.realMeasured[j], live.realMeasured[j], 1e-12) << k;
    }
    EXPECT_LT((s.toolInBase.translation() - live.toolInBase.translation()).norm(), 1e-9) << k;
    EXPECT_NEAR(s.sigmaMin, live.sigmaMin, 1e-12);
    EXPECT_NEAR(s.speedOverride, live.speedOverride, 1e-12);
    // The console's settings, from the recorded commands.
    EXPECT_EQ(s.frameName, live.frameName) << k;
    EXPECT_EQ(s.frame.kind, live.frame.kind) << k;
    EXPECT_TRUE(s.frame.pose.isApprox(live.frame.pose, 1e-12)) << k;
    EXPECT_EQ(s.limitMode, live.limitMode) << k;
    EXPECT_EQ(s.nullSpace, live.nullSpace) << k;
    EXPECT_EQ(s.nullSpaceGain, live.nullSpaceGain) << k;
    EXPECT_EQ(s.clearance, live.clearance) << k;
    // The cell, as loaded before or during the session.
    ASSERT_EQ(s.cell.obstacles.size(), live.cell.obstacles.size()) << k;
    EXPECT_EQ(s.cell.names, live.cell.names) << k;
    EXPECT_EQ(s.cellSource, live.cellSource) << k;
    for (std::size_t o = 0; o < live.cell.obstacles.size(); ++o)
      EXPECT_TRUE(sameShape(s.cell.obstacles[o], live.cell.obstacles[o])) << k << " " << o;
    EXPECT_EQ(s.nearestObstacle, live.nearestObstacle) << k;
    // The runtime's events up to this cycle, in order, as the live console had them (since
    // the recording started: the connection came before).
    std::vector<std::string> replayed, shown;
    for (const ConsoleEvent& e : s.events)
      if (e.kind != EventKind::Recording) replayed.push_back(e.text);
    for (std::size_t i = run.eventsBefore; i < live.events.size(); ++i)
      shown.push_back(live.events[i].text);
    EXPECT_EQ(replayed, shown) << "cycle " << k;
    ++compared;
  }
  EXPECT_GT(compared, 40);
  // The settings were changed during the run, so the comparison above saw them change.
  EXPECT_EQ(run.live.back().frameName, "user1");
  EXPECT_EQ(run.live.back().limitMode, LimitMode::Sns);
  EXPECT_EQ(run.live.back().clearance, 3.0);
  EXPECT_EQ(run.live.front().clearance, kDefaultClearance);
  EXPECT_TRUE(run.live.front().cell.obstacles.empty());
  EXPECT_EQ(run.live.back().cell.obstacles.size(), 2u);
  EXPECT_EQ(run.live.back().cellSource, "mid-session.json");
  // The fault is on the timeline where it happened.
  bool faultMarked = false;
  for (const Event& e : replay.source().events())
    faultMarked |= e.severity == Severity::Error && std::abs(e.time - run.faultTime) < 1e-9;
  EXPECT_TRUE(faultMarked);
}

TEST(ReplayOfARecording, AFileCutShortReplaysUpToItsLastCompleteChunkAndSaysSo) {
  QTemporaryDir dir;
  const QString whole = dir.filePath("whole.mcap");
  const RecordedRun run = recordRun(0.6, 0.3, whole.toStdString());
  QFile f(whole);
  ASSERT_TRUE(f.open(QIODevice::ReadOnly));
  const QByteArray bytes = f.readAll();
  // The run's chunks are small (recordRun): the first half of the file holds several whole.
  const QString cut = dir.filePath("cut.mcap");
  QFile c(cut);
  ASSERT_TRUE(c.open(QIODevice::WriteOnly));
  c.write(bytes.left(bytes.size() / 2));
  c.close();
  QString err;
  std::optional<Session> s = openReplaySession(cut, &err);
  ASSERT_TRUE(s) << err.toStdString();
  ReplayConsole& replay = *s->replay;
  EXPECT_TRUE(replay.source().truncated());
  EXPECT_LE(replay.clock().end(), run.recording.cycles.back().time + 1e-9);
  ConsoleState st;
  replay.snapshot(st);
  ASSERT_FALSE(st.events.empty());
  EXPECT_EQ(st.events.front().text, kReplayTruncated);
  // What it holds is what was recorded: the last cycle it has, as the live console showed it.
  replay.clock().seek(replay.clock().end());
  replay.snapshot(st);
  ASSERT_TRUE(replay.readError().empty()) << replay.readError();
  std::size_t k = 0;
  while (k + 1 < run.recording.cycles.size() && run.recording.cycles[k].cycle < replay.cycle()) ++k;
  ASSERT_EQ(run.recording.cycles[k].cycle, replay.cycle());
  for (int j = 0; j < st.phi.size(); ++j) EXPECT_NEAR(st.phi[j], run.live[k].phi[j], 1e-12);
}

TEST(ReplayOfARecording, OpensInAReplayWindow) {
  QTemporaryDir dir;
  const QString path = dir.filePath("window.mcap");
  recordRun(0.2, 0.1, path.toStdString());
  QString err;
  auto w = openReplayWindow(path, &err, static_cast<int>(TrussView::Renderer::Painter));
  ASSERT_TRUE(w) << err.toStdString();
  EXPECT_TRUE(w->window->windowTitle().startsWith("REPLAY — window.mcap"));
  ASSERT_NE(w->window->timeline(), nullptr);
  ASSERT_NE(w->window->replayBanner(), nullptr);
  EXPECT_FALSE(w->window->jogPanel()->isEnabled());
}

TEST(ReplayOfARecording, AFileThatIsNoRecordingIsRefusedWithItsNameAndWhy) {
  QTemporaryDir dir;
  const QString path = dir.filePath("notes.mcap");
  QFile f(path);
  ASSERT_TRUE(f.open(QIODevice::WriteOnly));
  f.write("these are my notes, not a recording\n");
  f.close();
  QString err;
  EXPECT_FALSE(openReplayWindow(path, &err));
  EXPECT_NE(err.indexOf(path), -1) << err.toStdString();
  EXPECT_NE(err.indexOf("Problem:"), -1) << err.toStdString();
  EXPECT_FALSE(openReplaySession(dir.filePath("missing.mcap"), &err));
  EXPECT_NE(err.indexOf("missing.mcap"), -1) << err.toStdString();
}

// The E-stop keys are application-wide: a replay window open beside the live one must not
// take them (two actions on one key would make it ambiguous, and neither would stop).
TEST_F(Console, TheEStopKeysStopTheLiveSessionWithAReplayWindowOpen) {
  QTemporaryDir dir;
  const QString path = dir.filePath("beside.mcap");
  recordRun(0.1, 0.05, path.toStdString());
  QString err;
  auto replay = openReplayWindow(path, &err, static_cast<int>(TrussView::Renderer::Painter));
  ASSERT_TRUE(replay) << err.toStdString();
  replay->window->show();
  enableAt100();
  window->activateWindow();
  ASSERT_TRUE(QTest::qWaitForWindowActive(window.get()));
  QTest::keyClick(window.get(), Qt::Key_Escape);
  run(0.05);
  EXPECT_TRUE(state().estopLatched);
  EXPECT_EQ(state().mode, Mode::Fault);
  // Pause, the other E-stop key, from the replay window: the live session's E-stop too.
  push("ackFaults")->click();
  run(0.1);
  push("resetFaults")->click();
  run(0.1);
  ASSERT_FALSE(state().estopLatched);
  replay->window->activateWindow();
  ASSERT_TRUE(QTest::qWaitForWindowActive(replay->window.get()));
  QTest::keyClick(replay->window.get(), Qt::Key_Pause);
  run(0.05, false);
  EXPECT_TRUE(state().estopLatched);
}

TEST(ReplayOfARecording, TheCommandLineOption) {
  StartOptions o;
  QString err;
  ASSERT_TRUE(parseStartOptions({"vgt-console", "--replay", "/tmp/s.mcap"}, o, &err))
      << err.toStdString();
  EXPECT_EQ(o.replay, "/tmp/s.mcap");
  StartOptions none;
  ASSERT_TRUE(parseStartOptions({"vgt-console"}, none, &err));
  EXPECT_TRUE(none.replay.isEmpty());
}

}  // namespace
}  // namespace vgt::gui::test
