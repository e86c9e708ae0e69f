#pragma once
// Inside the runtime only (core/src/runtime): the CSV recording of the cycles.
#include "vgt/atomic_file.hpp"
#include "vgt/runtime/runtime.hpp"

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
class Runtime::Recorder {
 public:
  Recorder(const Manipulator& m, bool waitWhenFull)
      : m_(m),
        width_(3 + m.virtualDof() + 2 * m.realDof() + 3),
        data_(kRows * width_),
        wait_(waitWhenFull) {}
  ~Recorder() { stop(); }

  bool start(const std::string& path, std::string* error) {
    stop();
    file_ = std::make_unique<AtomicFile>(path);
    std::string header = "t,cycle,mode";
    for (const auto& n : m_.virtualNames()) header += "," + n;
    for (const auto& n : m_.realNames()) header += "," + n + "_cmd";
    for (const auto& n : m_.realNames()) header += "," + n + "_meas";
    header += ",x,y,z\n";
    if (!file_->write(header)) {
      if (error) *error = file_->error();
      file_.reset();
      return false;
    }
    const std::uint32_t s = session_.load(std::memory_order_relaxed) + 1;
    session_.store(s, std::memory_order_relaxed);
    quit_.store(false, std::memory_order_relaxed);
    // The loop starts pushing only once the writer knows the session.
    writer_ = std::thread([this, s] { run(s); });
    active_.store(s, std::memory_order_release);
    return true;
  }

  // Ends the recording and puts the file in place; false (with the reason) if any write, the
  // sync or the rename failed, and then the file of that name is as it was before.
  bool stop(std::string* error = nullptr) {
    active_.store(0, std::memory_order_release);
    if (writer_.joinable()) {
      quit_.store(true, std::memory_order_release);
      writer_.join();
    }
    if (!file_) return true;
    const bool ok = file_->commit();
    if (!ok && error) *error = file_->error();
    file_.reset();
    return ok;
  }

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
    for (int i = 0; i < m_.virtualDof(); ++i) row[k++] = phi.size() > i ? phi[i] : 0.0;
    for (int i = 0; i < m_.realDof(); ++i) row[k++] = cmd.size() > i ? cmd[i] : 0.0;
    for (int i = 0; i < m_.realDof(); ++i) row[k++] = meas.size() > i ? meas[i] : 0.0;
    row[k++] = p.x();
    row[k++] = p.y();
    row[k++] = p.z();
    head_.store(h + 1, std::memory_order_release);
  }
  std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

 private:
  static constexpr std::size_t kRows = 1024;
  static constexpr std::size_t kFlushBytes = 1 << 16;

  void run(std::uint32_t session) {
    std::string text;
    char field[64];
    for (;;) {
      const bool quitting = quit_.load(std::memory_order_acquire);
      std::uint64_t t = tail_.load(std::memory_order_relaxed);
      const std::uint64_t h = head_.load(std::memory_order_acquire);
      for (; t < h; ++t) {
        if (sessions_[t % kRows] == session) {
          const double* row = data_.data() + (t % kRows) * width_;
          std::snprintf(field, sizeof field, "%.6f,%.0f,%.0f", row[0], row[1], row[2]);
          text += field;
          for (std::size_t k = 3; k < width_; ++k) {
            std::snprintf(field, sizeof field, ",%.9g", row[k]);
            text += field;
          }
          text += '\n';
        }
        tail_.store(t + 1, std::memory_order_release);
      }
      // After a failed write the AtomicFile refuses the rest and stop() reports it.
      if (!text.empty() && (quitting || text.size() >= kFlushBytes)) {
        file_->write(text);
        text.clear();
      }
      if (quitting) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }

  const Manipulator& m_;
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
