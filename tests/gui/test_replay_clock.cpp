// The replay's playback model alone: speeds, reverse, clamping to the recorded span, and
// stepping by exactly one control period of the recording.
#include "vgt/widgets/replay_clock.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace vgt::gui {
namespace {

// A recording of 1000 cycles at 250 Hz that starts at 2.5 s on the runtime's clock.
constexpr double kStart = 2.5;
constexpr double kPeriod = 0.004;
constexpr double kEnd = kStart + 1000 * kPeriod;

TEST(ReplayClock, StartsPausedAtTheStartAtRealTime) {
  const ReplayClock c(kStart, kEnd, kPeriod);
  EXPECT_EQ(c.position(), kStart);
  EXPECT_FALSE(c.playing());
  EXPECT_EQ(c.speed(), 1.0);
  EXPECT_FALSE(c.reverse());
  EXPECT_EQ(c.cycleIndex(), 0u);
}

TEST(ReplayClock, StepsExactlyOneCycleOfTheRecording) {
  ReplayClock c(kStart, kEnd, kPeriod);
  for (int k = 1; k <= 250; ++k) {
    c.stepForward();
    ASSERT_NEAR(c.position(), kStart + k * kPeriod, 1e-9) << k;
    ASSERT_EQ(c.cycleIndex(), static_cast<std::uint64_t>(k));
  }
  for (int k = 249; k >= 0; --k) {
    c.stepBack();
    ASSERT_NEAR(c.position(), kStart + k * kPeriod, 1e-9) << k;
  }
  // From between two cycles, a step lands on the neighbouring cycle in its direction.
  c.seek(kStart + 10.4 * kPeriod);
  EXPECT_EQ(c.cycleIndex(), 10u);
  c.stepForward();
  EXPECT_NEAR(c.position(), kStart + 11 * kPeriod, 1e-9);
  c.seek(kStart + 10.4 * kPeriod);
  c.stepBack();
  EXPECT_NEAR(c.position(), kStart + 10 * kPeriod, 1e-9);
  // A step pauses playing.
  c.play();
  c.stepForward();
  EXPECT_FALSE(c.playing());
}

TEST(ReplayClock, PlaysAtEachOfferedSpeedForwardAndBack) {
  for (double speed : ReplayClock::kSpeeds) {
    ReplayClock c(kStart, kEnd, kPeriod);
    c.setSpeed(speed);
    const double mid = kStart + 2.0;
    c.seek(mid);
    c.play();
    for (int i = 0; i < 10; ++i) c.advance(0.01);  // 0.1 s of wall time
    EXPECT_NEAR(c.position(), mid + 0.1 * speed, 1e-9) << speed;
    c.setReverse(true);
    for (int i = 0; i < 5; ++i) c.advance(0.01);
    EXPECT_NEAR(c.position(), mid + 0.05 * speed, 1e-9) << speed;
    EXPECT_TRUE(c.playing());
  }
}

TEST(ReplayClock, SpeedIsClampedToTheOfferedRange) {
  ReplayClock c(kStart, kEnd, kPeriod);
  c.setSpeed(0.01);
  EXPECT_EQ(c.speed(), 0.1);
  c.setSpeed(100.0);
  EXPECT_EQ(c.speed(), 10.0);
  c.setSpeed(std::nan(""));
  EXPECT_EQ(c.speed(), 10.0);
  EXPECT_EQ(ReplayClock::kSpeeds.front(), ReplayClock::kMinSpeed);
  EXPECT_EQ(ReplayClock::kSpeeds.back(), ReplayClock::kMaxSpeed);
}

TEST(ReplayClock, NeverLeavesTheRecordedSpan) {
  ReplayClock c(kStart, kEnd, kPeriod);
  c.seek(-100.0);
  EXPECT_EQ(c.position(), kStart);
  c.stepBack();
  EXPECT_EQ(c.position(), kStart);
  c.seek(1e9);
  EXPECT_EQ(c.position(), kEnd);
  c.stepForward();
  EXPECT_EQ(c.position(), kEnd);
  // Playing into an end stops there.
  c.seek(kEnd - 0.05);
  c.setSpeed(10.0);
  c.play();
  EXPECT_TRUE(c.advance(1.0));
  EXPECT_EQ(c.position(), kEnd);
  EXPECT_FALSE(c.playing());
  // Play at the end starts over; in reverse at the start it starts from the end.
  c.play();
  EXPECT_EQ(c.position(), kStart);
  c.pause();
  c.setReverse(true);
  c.play();
  EXPECT_EQ(c.position(), kEnd);
  c.advance(100.0);
  EXPECT_EQ(c.position(), kStart);
  EXPECT_FALSE(c.playing());
  // Paused, time passing moves nothing.
  c.seek(kStart + 1.0);
  EXPECT_FALSE(c.advance(1.0));
  EXPECT_EQ(c.position(), kStart + 1.0);
}

TEST(ReplayClock, ADegenerateSpanStaysPut) {
  ReplayClock c(5.0, 4.0, 0.0);
  EXPECT_EQ(c.end(), 5.0);
  EXPECT_GT(c.period(), 0.0);
  c.play();
  EXPECT_FALSE(c.playing());
  c.stepForward();
  EXPECT_EQ(c.position(), 5.0);
}

}  // namespace
}  // namespace vgt::gui
