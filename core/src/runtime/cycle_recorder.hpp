#pragma once
// Inside the runtime only (core/src/runtime): the CSV recording of the cycles.
#include "vgt/runtime/runtime.hpp"

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

namespace vgt {

// CSV recording. The loop copies one row per cycle into a preallocated ring (no allocation, no
// file I/O in the cycle); a writer thread formats and writes the rows. Each row carries the
// session number so that a row pushed while a recording was being stopped is never written
// into the next recording.
class Runtime::Recorder {
 public:
  Recorder(const Manipulator& m, bool waitWhenFull)
      : m_(m), width_(3 + m.virtualDof() + 2 * m.realDof() + 3), data_(kRows * width_), wait_(waitWhenFull) {}
  ~Recorder() { stop(); }

  bool start(const std::string& path, std::string* error) {
    stop();
    file_ = std::fopen(path.c_str(), "w");
    if (!file_) {
      if (error) *error = "cannot open " + path + " for writing: " + std::strerror(errno);
      return false;
    }
    std::fprintf(file_, "t,cycle,mode");
    for (const auto& n : m_.virtualNames()) std::fprintf(file_, ",%s", n.c_str());
    for (const auto& n : m_.realNames()) std::fprintf(file_, ",%s_cmd", n.c_str());
    for (const auto& n : m_.realNames()) std::fprintf(file_, ",%s_meas", n.c_str());
    std::fprintf(file_, ",x,y,z\n");
    const std::uint32_t s = session_.load(std::memory_order_relaxed) + 1;
    session_.store(s, std::memory_order_relaxed);
    quit_.store(false, std::memory_order_relaxed);
    // The loop starts pushing only once the writer knows the session.
    writer_ = std::thread([this, s] { run(s); });
    active_.store(s, std::memory_order_release);
    return true;
  }

  void stop() {
    active_.store(0, std::memory_order_release);
    if (writer_.joinable()) {
      quit_.store(true, std::memory_order_release);
      writer_.join();
    }
    if (file_) {
      std::fclose(file_);
      file_ = nullptr;
    }
  }

  // The loop's side.
  void push(double t, std::uint64_t cycle, Mode mode, const JointVector& phi, const JointVector& cmd,
            const JointVector& meas, const Eigen::Vector3d& p) {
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

  void run(std::uint32_t session) {
    for (;;) {
      const bool quitting = quit_.load(std::memory_order_acquire);
      std::uint64_t t = tail_.load(std::memory_order_relaxed);
      const std::uint64_t h = head_.load(std::memory_order_acquire);
      for (; t < h; ++t) {
        if (sessions_[t % kRows] == session) {
          const double* row = data_.data() + (t % kRows) * width_;
          std::fprintf(file_, "%.6f,%.0f,%.0f", row[0], row[1], row[2]);
          for (std::size_t k = 3; k < width_; ++k) std::fprintf(file_, ",%.9g", row[k]);
          std::fputc('\n', file_);
        }
        tail_.store(t + 1, std::memory_order_release);
      }
      if (quitting) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    std::fflush(file_);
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
  std::FILE* file_ = nullptr;
};

}  // namespace vgt
