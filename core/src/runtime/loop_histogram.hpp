#pragma once
// Inside the runtime only (core/src/runtime): the loop statistics' histograms.
#include "vgt/runtime/runtime.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <memory>

namespace vgt {

// Loop statistics: histograms of 1 us bins, written by the loop with relaxed atomic increments
// and read by anyone. Percentiles are computed on the reader's side, so the loop pays one
// increment per cycle.
class Runtime::Histogram {
 public:
  explicit Histogram(std::int64_t maxNs)
      : bins_(static_cast<std::size_t>(maxNs / 1000 + 2)),
        counts_(new std::atomic<std::uint32_t>[bins_]) {
    for (std::size_t i = 0; i < bins_; ++i) counts_[i].store(0, std::memory_order_relaxed);
  }
  void add(std::int64_t ns) {
    const auto bin = std::min<std::size_t>(
        static_cast<std::size_t>(std::max<std::int64_t>(ns, 0) / 1000), bins_ - 1);
    counts_[bin].fetch_add(1, std::memory_order_relaxed);
    std::int64_t prev = max_.load(std::memory_order_relaxed);
    while (ns > prev && !max_.compare_exchange_weak(prev, ns, std::memory_order_relaxed)) {
    }
    total_.fetch_add(1, std::memory_order_relaxed);
  }
  // Upper edge of the bin holding quantile q, s.
  double quantile(double q) const {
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
  double max() const { return static_cast<double>(max_.load(std::memory_order_relaxed)) * 1e-9; }

 private:
  std::size_t bins_;
  std::unique_ptr<std::atomic<std::uint32_t>[]> counts_;
  std::atomic<std::int64_t> max_{0};
  std::atomic<std::uint64_t> total_{0};
};

}  // namespace vgt
