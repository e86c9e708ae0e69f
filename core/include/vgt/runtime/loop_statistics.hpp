#pragma once
// How the control loop keeps its period: LoopStatistics is what a reader gets, LoopMonitor the
// component the loop feeds once per cycle (docs/runtime.md, "Loop statistics"). The loop's
// side is a few relaxed atomic increments; percentiles are computed on the reader's side.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>

namespace vgt {

struct LoopStatistics {
  double nominalPeriod = 0.0;  // s
  std::uint64_t cycles = 0;
  std::uint64_t overruns = 0;  // cycles that ended after the next tick was due
  // Period between cycle starts, s (1 us resolution; max exact).
  double periodP50 = 0.0, periodP99 = 0.0, periodMax = 0.0;
  // Time spent inside a cycle, s.
  double execP50 = 0.0, execP99 = 0.0, execMax = 0.0;
  std::uint64_t droppedEvents = 0, droppedRecords = 0;
};

// A histogram of 1 us bins up to maxNs (longer values fall into the last bin; the max is
// exact), written by one thread and read by any.
class LoopHistogram {
 public:
  explicit LoopHistogram(std::int64_t maxNs);
  void add(std::int64_t ns);
  // Upper edge of the bin holding quantile q, s.
  double quantile(double q) const;
  double max() const;  // s

 private:
  std::size_t bins_;
  std::unique_ptr<std::atomic<std::uint32_t>[]> counts_;
  std::atomic<std::int64_t> max_{0};
  std::atomic<std::uint64_t> total_{0};
};

class LoopMonitor {
 public:
  // `virtualTime`: the loop is stepped by a caller and nobody sleeps between cycles, so an
  // overrun is a cycle whose own work took longer than the period.
  LoopMonitor(std::int64_t periodNs, bool virtualTime);

  // The loop thread woke up after the next tick was due (threaded mode).
  void noteLateWakeUp();
  // The end of a cycle: when it started on the runtime's clock, and how long its own work
  // took on the host's clock. Returns whether that work took longer than the period.
  bool endCycle(std::int64_t startNs, std::int64_t workNs);

  std::uint64_t overruns() const { return overruns_.load(std::memory_order_relaxed); }
  // Everything but the dropped events and records, which their owners count.
  LoopStatistics read() const;

 private:
  std::int64_t periodNs_;
  bool virtualTime_;
  LoopHistogram period_, work_;
  std::int64_t lastStartNs_ = -1;
  std::atomic<std::uint64_t> cycles_{0}, overruns_{0};
};

}  // namespace vgt
