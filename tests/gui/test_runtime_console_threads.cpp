// RuntimeConsole in its threaded mode, as vgt-console runs it: the runtime's loop thread at its
// period, the connector thread, and this thread in the role of the UI thread, jogging,
// refreshing, changing settings and polling snapshots the way the views do. Built and run
// under ThreadSanitizer too (label tsan-console), which is what it is for; the assertions
// check what the UI thread sees: a jog moves {P}, a stop or a lapsed deadman ends it, and
// no snapshot ever shows a commanded length outside its limits.
//
// No Qt event loop here: the adapter is plain C++ behind the views, and Qt itself is not
// built with ThreadSanitizer.
#include "vgt/config.hpp"
#include "vgt/widgets/runtime_console.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <functional>
#include <thread>

using namespace vgt;
using namespace vgt::gui;
using Wall = std::chrono::steady_clock;

namespace {

std::shared_ptr<const Manipulator> sers() {
  static std::shared_ptr<const Manipulator> m(loadManipulator("sers-8dof"));
  return m;
}

class RuntimeConsoleThreads : public ::testing::Test {
 protected:
  void SetUp() override {
    RuntimeConsole::Options o;
    o.virtualTime = false;
    auto made = RuntimeConsole::create(sers(), o);
    ASSERT_TRUE(made) << made.error();
    rc = std::move(made).value();
  }

  // Poll snapshots (every 2 ms, as a busy UI would) until `done` or `seconds` have passed;
  // every snapshot is checked against the limits. False on timeout.
  bool pollUntil(const std::function<bool(const ConsoleState&)>& done, double seconds,
                 const std::function<void()>& each = {}) {
    const auto end = Wall::now() + std::chrono::duration<double>(seconds);
    while (Wall::now() < end) {
      if (each) each();
      if (rc->snapshot(s)) {
        checkLimits();
        if (done(s)) return true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return false;
  }
  void checkLimits() {
    const Manipulator& m = *sers();
    if (s.realCommanded.size() != m.realDof()) return;  // before the first feedback
    for (int j = 0; j < m.realDof(); ++j) {
      ASSERT_GE(s.realCommanded[j], m.realMin()[j] - 1e-9)
          << m.realNames()[static_cast<std::size_t>(j)];
      ASSERT_LE(s.realCommanded[j], m.realMax()[j] + 1e-9)
          << m.realNames()[static_cast<std::size_t>(j)];
    }
  }
  void connectAndEnable() {
    rc->connect();
    ASSERT_TRUE(pollUntil(
        [](const ConsoleState& st) { return st.connected || !st.connectError.empty(); }, 20.0));
    ASSERT_TRUE(s.connected) << s.connectError;
    rc->enable(true);
    ASSERT_TRUE(pollUntil([](const ConsoleState& st) { return st.mode == Mode::Enabled; }, 20.0))
        << "mode " << toString(s.mode) << " " << s.faultReason;
  }
  bool stopped(const ConsoleState& st) const { return st.mode == Mode::Enabled; }

  std::unique_ptr<RuntimeConsole> rc;
  ConsoleState s;
};

}  // namespace

TEST_F(RuntimeConsoleThreads, JogRefreshStopAndDeadmanWhileTheLoopRuns) {
  ASSERT_NO_FATAL_FAILURE(connectAndEnable());
  rc->setSpeedOverride(0.25);
  const double z0 = s.toolInBase.translation().z();
  const Twist up = (Twist() << 0, 0, 1, 0, 0, 0).finished();
  // Held: re-sent every 10 ms (well within the deadman) with settings changes in between, as
  // an operator moves the toolbar's controls during a jog.
  int n = 0;
  auto held = [&] {
    rc->jogCartesian(up);
    if (++n % 25 == 0) {
      rc->setLimitMode(n % 50 == 0 ? LimitMode::Scale : LimitMode::Stop);
      rc->setNullSpace(NullSpaceObjective::Limits, 0.1);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(8));
  };
  ASSERT_TRUE(
      pollUntil([&](const ConsoleState& st) { return st.toolInBase.translation().z() - z0 > 0.5; },
                20.0, held))
      << "{P} did not rise while jogging; mode " << toString(s.mode);
  EXPECT_EQ(s.mode, Mode::Jogging);
  rc->stopMotion();
  ASSERT_TRUE(pollUntil([&](const ConsoleState& st) { return stopped(st); }, 5.0));
  const double zStop = s.toolInBase.translation().z();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ASSERT_TRUE(rc->snapshot(s) || pollUntil([](const ConsoleState&) { return true; }, 1.0));
  EXPECT_NEAR(s.toolInBase.translation().z(), zStop, 1e-9) << "moved after the stop";

  // Pressed once and never refreshed: the runtime's deadman ends it by itself.
  rc->jogCartesian(up);
  ASSERT_TRUE(pollUntil([](const ConsoleState& st) { return st.mode == Mode::Jogging; }, 5.0));
  const auto t0 = Wall::now();
  ASSERT_TRUE(pollUntil([&](const ConsoleState& st) { return stopped(st); }, 5.0));
  const double lapse = std::chrono::duration<double>(Wall::now() - t0).count();
  // Real time on a shared machine (and under TSan): no tighter bound than "it ended".
  EXPECT_LT(lapse, 5.0);
  EXPECT_EQ(s.stopReason, "deadman released");

  // A hold that lost its input: stopped at once, and the reason shown.
  auto refresh = [&] {
    rc->jogCartesian(-up);
    std::this_thread::sleep_for(std::chrono::milliseconds(8));
  };
  ASSERT_TRUE(
      pollUntil([](const ConsoleState& st) { return st.mode == Mode::Jogging; }, 5.0, refresh));
  rc->holdLost("jog stopped: window lost focus");
  ASSERT_TRUE(pollUntil([&](const ConsoleState& st) { return stopped(st); }, 5.0));
  EXPECT_EQ(s.stopReason, "jog stopped: window lost focus");
}

TEST_F(RuntimeConsoleThreads, StepsJointJogsEStopAndResetWhileTheLoopRuns) {
  ASSERT_NO_FATAL_FAILURE(connectAndEnable());
  rc->setSpeedOverride(0.5);
  const JointVector l0 = s.realCommanded;
  const Manipulator& m = *sers();
  int j = 0;  // a length with half an inch of room
  while (j < m.realDof() && (m.realIsAngle(j) || l0[j] + 0.5 > m.realMax()[j])) ++j;
  ASSERT_LT(j, m.realDof());
  // An incremental real-joint jog, held until it is done.
  auto step = [&] {
    rc->stepReal(j, 0.5);
    std::this_thread::sleep_for(std::chrono::milliseconds(8));
  };
  ASSERT_TRUE(pollUntil([](const ConsoleState& st) { return st.stopReason == "target reached"; },
                        20.0, step))
      << "stop reason \"" << s.stopReason << "\"";
  rc->stopMotion();
  ASSERT_TRUE(pollUntil([&](const ConsoleState& st) { return stopped(st); }, 5.0));
  EXPECT_NEAR(s.realCommanded[j] - l0[j], 0.5, 1e-3);

  auto jogJoints = [&] {
    rc->jogVirtual(0, 1.0);
    rc->refreshHold();
    std::this_thread::sleep_for(std::chrono::milliseconds(8));
  };
  ASSERT_TRUE(
      pollUntil([](const ConsoleState& st) { return st.mode == Mode::Jogging; }, 5.0, jogJoints));
  rc->setJogFrame(ControlFrame::tool(), "tool");  // stops the jog
  ASSERT_TRUE(pollUntil([&](const ConsoleState& st) { return stopped(st); }, 5.0));

  // E-stop from the UI thread while a jog is being refreshed.
  const Twist x = (Twist() << 1, 0, 0, 0, 0, 0).finished();
  auto jogX = [&] {
    rc->jogCartesian(x);
    std::this_thread::sleep_for(std::chrono::milliseconds(8));
  };
  ASSERT_TRUE(
      pollUntil([](const ConsoleState& st) { return st.mode == Mode::Jogging; }, 5.0, jogX));
  rc->estop();
  ASSERT_TRUE(pollUntil(
      [](const ConsoleState& st) { return st.mode == Mode::Fault && st.estopLatched; }, 5.0, jogX));
  rc->reset();  // refused: the E-stop is not acknowledged yet
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_TRUE(pollUntil([](const ConsoleState&) { return true; }, 1.0));
  EXPECT_EQ(s.mode, Mode::Fault);
  rc->acknowledge(0);
  rc->reset();
  ASSERT_TRUE(pollUntil([](const ConsoleState& st) { return st.mode != Mode::Fault; }, 5.0))
      << s.faultReason;
}

// Connecting runs on a thread of its own while the UI thread polls; the console is closed
// while a jog is being refreshed (the window's close with a button held).
TEST_F(RuntimeConsoleThreads, SnapshotsWhileConnectingThenCloseWhileJogging) {
  rc->connect();
  int polls = 0;
  ASSERT_TRUE(pollUntil(
      [&](const ConsoleState& st) {
        ++polls;
        EXPECT_TRUE(st.backendState == "connecting" || st.backendState == "connected")
            << st.backendState;
        return st.connected;
      },
      20.0, [&] { rc->setSpeedOverride(0.1 + 0.001 * (polls % 100)); }));
  rc->enable(true);
  ASSERT_TRUE(pollUntil([](const ConsoleState& st) { return st.mode == Mode::Enabled; }, 20.0));
  const Twist up = (Twist() << 0, 0, 1, 0, 0, 0).finished();
  ASSERT_TRUE(pollUntil([](const ConsoleState& st) { return st.mode == Mode::Jogging; }, 5.0,
                        [&] { rc->jogCartesian(up); }));
  rc.reset();  // joins the connector, stops the loop
  EXPECT_EQ(rc, nullptr);
}
