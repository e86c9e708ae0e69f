#include "vgt/runtime/loop_statistics.hpp"

#include <algorithm>
#include <cmath>

namespace vgt {

LoopHistogram::LoopHistogram(std::int64_t maxNs)
    : bins_(static_cast<std::size_t>(std::max<std::int64_t>(maxNs, 0) / 1000 + 2)),
      counts_(new std::atomic<std::uint32_t>[bins_]) {
  for (std::size_t i = 0; i < bins_; ++i) counts_[i].store(0, std::memory_order_relaxed);
}

void LoopHistogram::add(std::int64_t ns) {
  const auto bin = std::min<std::size_t>(
      static_cast<std::size_t>(std::max<std::int64_t>(ns, 0) / 1000), bins_ - 1);
  counts_[bin].fetch_add(1, std::memory_order_relaxed);
  std::int64_t prev = max_.load(std::memory_order_relaxed);
  while (ns > prev && !max_.compare_exchange_weak(prev, ns, std::memory_order_relaxed)) {
  }
  total_.fetch_add(1, std::memory_order_relaxed);
}

double LoopHistogram::quantile(double q) const {
  const std::uint64_t n = total_.load(std::memory_order_relaxed);
  if (n == 0) return 0.0;
  const auto want = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(n)));
  std::uint64_t seen = 0;
  for (std::size_t i = 0; i < bins_; ++i) {
    seen += counts_[i].load(std::memory_order_relaxed);
    if (seen >= want) return std::min(static_cast<double>(i + 1) * 1e-6, max());
  }
  return max();
}

double LoopHistogram::max() const {
  return static_cast<double>(max_.load(std::memory_order_relaxed)) * 1e-9;
}

// The histograms reach 8 periods: enough to see how late a late cycle was.
LoopMonitor::LoopMonitor(std::int64_t periodNs, bool virtualTime)
    : periodNs_(periodNs), virtualTime_(virtualTime), period_(8 * periodNs), work_(8 * periodNs) {}

void LoopMonitor::noteLateWakeUp() {
  overruns_.fetch_add(1, std::memory_order_relaxed);
}

bool LoopMonitor::endCycle(std::int64_t startNs, std::int64_t workNs) {
  if (lastStartNs_ >= 0) period_.add(startNs - lastStartNs_);
  lastStartNs_ = startNs;
  work_.add(workNs);
  const bool overran = workNs > periodNs_;
  // In virtual time nobody waits, but a cycle longer than the period would overrun for real.
  if (virtualTime_ && overran) overruns_.fetch_add(1, std::memory_order_relaxed);
  cycles_.fetch_add(1, std::memory_order_relaxed);
  return overran;
}

LoopStatistics LoopMonitor::read() const {
  LoopStatistics s;
  s.nominalPeriod = static_cast<double>(periodNs_) * 1e-9;
  s.cycles = cycles_.load(std::memory_order_relaxed);
  s.overruns = overruns_.load(std::memory_order_relaxed);
  s.periodP50 = period_.quantile(0.50);
  s.periodP99 = period_.quantile(0.99);
  s.periodMax = period_.max();
  s.execP50 = work_.quantile(0.50);
  s.execP99 = work_.quantile(0.99);
  s.execMax = work_.max();
  return s;
}

}  // namespace vgt
