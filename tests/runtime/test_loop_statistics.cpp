// The loop statistics on their own: overruns, the period and the work time, fed with known
// durations (no clock involved, so every count is exact).
#include "vgt/runtime/loop_statistics.hpp"

#include <gtest/gtest.h>

using namespace vgt;

namespace {

constexpr std::int64_t kPeriod = 4'000'000;  // ns

TEST(LoopMonitor, InVirtualTimeACycleLongerThanThePeriodIsAnOverrun) {
  LoopMonitor loop(kPeriod, true);
  std::int64_t t = 0;
  for (int i = 0; i < 10; ++i, t += kPeriod) EXPECT_FALSE(loop.endCycle(t, 50'000));
  EXPECT_EQ(loop.overruns(), 0U);
  EXPECT_TRUE(loop.endCycle(t, kPeriod + 1));  // one nanosecond too long
  t += kPeriod;
  EXPECT_EQ(loop.overruns(), 1U);
  EXPECT_FALSE(loop.endCycle(t, kPeriod));  // exactly the period still fits
  EXPECT_EQ(loop.overruns(), 1U);
  const LoopStatistics s = loop.read();
  EXPECT_EQ(s.cycles, 12U);
  EXPECT_EQ(s.overruns, 1U);
  EXPECT_DOUBLE_EQ(s.nominalPeriod, 0.004);
  // Eleven periods between twelve starts, every one exactly 4 ms.
  EXPECT_DOUBLE_EQ(s.periodP50, 0.004);
  EXPECT_DOUBLE_EQ(s.periodMax, 0.004);
  // Work: ten of 50 us (bin 50..51 us), the 4 ms ones; the max is exact.
  EXPECT_DOUBLE_EQ(s.execP50, 51e-6);
  EXPECT_DOUBLE_EQ(s.execMax, (kPeriod + 1) * 1e-9);
}

TEST(LoopMonitor, InRealTimeOnlyALateWakeUpIsAnOverrun) {
  // A thread that sleeps to its ticks knows when it woke up late; a long cycle alone is the
  // overrun fault's business (the return value), not a second count.
  LoopMonitor loop(kPeriod, false);
  EXPECT_TRUE(loop.endCycle(0, 2 * kPeriod));
  EXPECT_EQ(loop.overruns(), 0U);
  loop.noteLateWakeUp();
  loop.noteLateWakeUp();
  EXPECT_EQ(loop.read().overruns, 2U);
}

TEST(LoopHistogram, QuantilesAreUpperBinEdgesAndTheMaxIsExact) {
  LoopHistogram h(8 * kPeriod);
  EXPECT_DOUBLE_EQ(h.quantile(0.5), 0.0);     // empty
  for (int i = 0; i < 99; ++i) h.add(1'500);  // 1.5 us: bin [1, 2) us
  h.add(100 * kPeriod);                       // beyond the last bin
  EXPECT_DOUBLE_EQ(h.quantile(0.50), 2e-6);
  EXPECT_DOUBLE_EQ(h.quantile(0.99), 2e-6);
  // The last bin, [32, 32.002) ms here (8 periods + 2 bins of 1 us), means "that or more".
  EXPECT_DOUBLE_EQ(h.quantile(1.00), 32002e-6);
  EXPECT_DOUBLE_EQ(h.max(), 100 * kPeriod * 1e-9);
}

}  // namespace
