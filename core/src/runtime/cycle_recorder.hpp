#pragma once
// Inside the runtime only (core/src/runtime): the CSV recording of the cycles.
#include "vgt/atomic_file.hpp"
#include "vgt/manipulator.hpp"
#include "vgt/result.hpp"
#include "vgt/runtime/mode_machine.hpp"

#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace vgt {

// CSV recording. The loop copies one row per cycle into a preallocated ring (no allocation, no
// file I/O in the cycle); a writer thread formats and writes the rows. Each row carries the
// session number so that a row pushed while a recording was being stopped is never written
// into the next recording. The file is an AtomicFile: it appears under its name only when the
// recording stops, so an earlier recording of that name survives a crash or a full disk whole.
class CycleRecorder {
 public:
  CycleRecorder(const Manipulator& m, bool waitWhenFull)
      : manipulator_(m),
        width_(3 + m.virtualDof() + 2 * m.realDof() + 3),
        data_(kRows * width_),
        wait_(waitWhenFull) {}
  ~CycleRecorder() { (void)stop(); }

  Result<> start(const std::string& path);
  // Ends the recording and puts the file in place; fails (with the reason) if any write, the
  // sync or the rename failed, and then the file of that name is as it was before.
  Result<> stop();

  // The loop's side.
  void push(double t, std::uint64_t cycle, Mode mode, const JointVector& phi,
            const JointVector& cmd, const JointVector& meas, const Eigen::Vector3d& p) {
    const std::uint32_t s = active_.load(std::memory_order_acquire);
    if (s == 0) return;
    const std::uint64_t h = head_.load(std::memory_order_relaxed);
    while (h - tail_.load(std::memory_order_acquire) >= kRows) {
      // Real time drops the row; virtual time may wait, nobody depends on its wall speed.
      if (!wait_) {
        dropped_.fetch_add(1, std::memory_order_relaxed);
        return;
      }
      std::this_thread::yield();
    }
    sessions_[h % kRows] = s;
    double* row = data_.data() + (h % kRows) * width_;
    std::size_t k = 0;
    row[k++] = t;
    row[k++] = static_cast<double>(cycle);
    row[k++] = static_cast<double>(static_cast<int>(mode));
    for (int i = 0; i < manipulator_.virtualDof(); ++i) row[k++] = phi.size() > i ? phi[i] : 0.0;
    for (int i = 0; i < manipulator_.realDof(); ++i) row[k++] = cmd.size() > i ? cmd[i] : 0.0;
    for (int i = 0; i < manipulator_.realDof(); ++i) row[k++] = meas.size() > i ? meas[i] : 0.0;
    row[k++] = p.x();
    row[k++] = p.y();
    row[k++] = p.z();
    head_.store(h + 1, std::memory_order_release);
  }
  std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

 private:
  static constexpr std::size_t kRows = 1024;
  static constexpr std::size_t kFlushBytes = 1 << 16;

  void run(std::uint32_t session);

  const Manipulator& manipulator_;
  std::size_t width_;
  std::vector<double> data_;
  std::array<std::uint32_t, kRows> sessions_{};
  bool wait_;
  std::atomic<std::uint64_t> head_{0}, tail_{0}, dropped_{0};
  std::atomic<std::uint32_t> session_{0}, active_{0};
  std::atomic<bool> quit_{false};
  std::thread writer_;
  std::unique_ptr<AtomicFile> file_;
};

}  // namespace vgt
