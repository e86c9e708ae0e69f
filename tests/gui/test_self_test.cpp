// The self-test's count of deadman stops, on the real runtime in virtual time: it counts the
// events by the kind the runtime gave them, so a jog the deadman stopped counts once, a jog
// held by its refreshes does not, and no wording of a message counts by itself.
#include "console_app.hpp"
#include "gui_test_support.hpp"

#include <gtest/gtest.h>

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
