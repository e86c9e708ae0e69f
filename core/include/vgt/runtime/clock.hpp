#pragma once
// Time sources for the runtime and the simulated backend. Everything that depends on time (the
// control period, the deadman, the servo model, event stamps) reads one Clock, so that a test
// can swap in a VirtualClock and step the whole system deterministically through the same code
// that runs on the real-time thread.

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>

namespace vgt {

class Clock {
 public:
  virtual ~Clock() = default;
  // Monotonic time in nanoseconds from an arbitrary origin.
  virtual std::int64_t nowNs() const = 0;
  double now() const { return static_cast<double>(nowNs()) * 1e-9; }
};

// Wall-clock time for the threaded loop: std::chrono::steady_clock, origin at construction so
// that event stamps are small numbers.
class SteadyClock final : public Clock {
 public:
  SteadyClock() : origin_(std::chrono::steady_clock::now()) {}
  std::int64_t nowNs() const override {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() -
                                                                origin_)
        .count();
  }
  std::chrono::steady_clock::time_point origin() const { return origin_; }

 private:
  std::chrono::steady_clock::time_point origin_;
};

// Time that moves only when told to. Reads are atomic so that a GUI thread may stamp commands
// while a test thread steps the loop.
class VirtualClock final : public Clock {
 public:
  explicit VirtualClock(std::int64_t startNs = 0) : ns_(startNs) {}
  std::int64_t nowNs() const override { return ns_.load(std::memory_order_acquire); }
  void advanceNs(std::int64_t dt) { ns_.fetch_add(dt, std::memory_order_acq_rel); }
  void advance(double seconds) { advanceNs(std::llround(seconds * 1e9)); }

 private:
  std::atomic<std::int64_t> ns_;
};

}  // namespace vgt
