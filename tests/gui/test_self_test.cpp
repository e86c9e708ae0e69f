// The self-test's count of deadman stops, on the real runtime in virtual time: it counts the
// events by the kind the runtime gave them, so a jog the deadman stopped counts once, a jog
// held by its refreshes does not, and no wording of a message counts by itself.
#include "console_app.hpp"
#include "gui_test_support.hpp"
#include "self_test_report.hpp"

#include <gtest/gtest.h>

#include <QJsonDocument>
#include <QJsonObject>

#include <algorithm>

using namespace vgt;
using namespace vgt::gui;

namespace {

ConsoleState advance(RuntimeConsole& rc, double seconds) {
  rc.advance(seconds);
  ConsoleState s;
  EXPECT_TRUE(rc.snapshot(s));
  return s;
}

}  // namespace

TEST(SelfTest, CountsTheJogsTheDeadmanStopped) {
  auto rc = test::virtualConsole();
  ASSERT_TRUE(rc);
  rc->enable(true);
  ConsoleState s = advance(*rc, 0.1);
  ASSERT_EQ(s.mode, Mode::Enabled);
  EXPECT_EQ(deadmanStops(s), 0);

  Twist up = Twist::Zero();
  up[2] = 0.2;
  // Released at once: the deadman stops it after its timeout.
  rc->jogCartesian(up);
  s = advance(*rc, 0.05);
  EXPECT_EQ(s.mode, Mode::Jogging);
  s = advance(*rc, 0.5);
  EXPECT_EQ(s.mode, Mode::Enabled);
  EXPECT_EQ(deadmanStops(s), 1);
  // The event is the runtime's, with its kind carried into the console's event.
  const auto stopped = std::find_if(s.events.begin(), s.events.end(), [](const ConsoleEvent& e) {
    return e.text == "jog stopped: deadman released";
  });
  ASSERT_NE(stopped, s.events.end());
  EXPECT_EQ(stopped->kind, EventKind::Deadman);
  const auto jogging = std::find_if(s.events.begin(), s.events.end(), [](const ConsoleEvent& e) {
    return e.text == "mode Enabled -> Jogging";
  });
  ASSERT_NE(jogging, s.events.end());
  EXPECT_EQ(jogging->kind, EventKind::ModeChange);

  // Held by refreshes well inside the timeout: no stop; then released: one more.
  rc->jogCartesian(up);
  for (int i = 0; i < 10; ++i) {
    s = advance(*rc, 0.05);
    EXPECT_EQ(s.mode, Mode::Jogging) << "refresh " << i;
    rc->refreshHold();
  }
  EXPECT_EQ(deadmanStops(s), 1);
  s = advance(*rc, 0.5);
  EXPECT_EQ(deadmanStops(s), 2);
}

TEST(SelfTest, CountsByKindNotByWording) {
  ConsoleState s;
  ConsoleEvent refused;
  refused.kind = EventKind::Refused;
  refused.text = "jog refused: deadman released";
  ConsoleEvent deadman;
  deadman.kind = EventKind::Deadman;
  deadman.text = "jog stopped";
  s.events = {refused, deadman, refused};
  EXPECT_EQ(deadmanStops(s), 1);
}

// The report is JSON a script can read: the view's size next to the frame rate, the loop's
// statistics nested, a path with quotes in it escaped.
TEST(SelfTest, ReportsTheViewsSizeAndTheFrameRateAsJson) {
  SelfTestFigures f;
  f.screenshot = R"(/tmp/a "b"\c.png)";
  f.image = QSize(1030, 610);
  f.view = QSize(1030, 610);
  f.window = QSize(1280, 720);
  f.renderer = "qt3d";
  f.fps = {58.0, 62.0, 66.0};
  f.cpuMsPerFrame = 12.5;
  f.loadAverage = "1.00 0.50 0.25";
  f.realtime = "off";
  f.loop.nominalPeriod = 0.004;
  f.loop.periodP99 = 0.0041;
  const std::string line = selfTestReport(f);
  EXPECT_EQ(line.find('\n'), std::string::npos) << "one line";
  QJsonParseError err{};
  const QJsonDocument doc = QJsonDocument::fromJson(QByteArray::fromStdString(line), &err);
  ASSERT_EQ(err.error, QJsonParseError::NoError) << err.errorString().toStdString() << ": " << line;
  const QJsonObject o = doc.object();
  EXPECT_EQ(o["screenshot"].toString(), f.screenshot);
  EXPECT_EQ(o["view_width"].toInt(), 1030);
  EXPECT_EQ(o["view_height"].toInt(), 610);
  EXPECT_EQ(o["window_width"].toInt(), 1280);
  EXPECT_EQ(o["window_height"].toInt(), 720);
  EXPECT_DOUBLE_EQ(o["fps"].toDouble(), 62.0);  // the mean of the samples
  EXPECT_DOUBLE_EQ(o["fps_min"].toDouble(), 58.0);
  EXPECT_EQ(o["fps_samples"].toInt(), 3);
  EXPECT_DOUBLE_EQ(o["cpu_ms_per_frame"].toDouble(), 12.5);
  EXPECT_EQ(o["renderer"].toString(), "qt3d");
  EXPECT_EQ(o["loadavg"].toString(), "1.00 0.50 0.25");
  EXPECT_DOUBLE_EQ(o["loop"].toObject()["nominal_ms"].toDouble(), 4.0);
  EXPECT_DOUBLE_EQ(o["loop"].toObject()["p99_ms"].toDouble(), 4.1);
}
