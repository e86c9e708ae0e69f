#include "cycle_recorder.hpp"

namespace vgt {

Result<> CycleRecorder::start(const std::string& path) {
  (void)stop();
  file_ = std::make_unique<AtomicFile>(path);
  std::string header = "t,cycle,mode";
  for (const auto& n : manipulator_.virtualNames()) header += "," + n;
  for (const auto& n : manipulator_.realNames()) header += "," + n + "_cmd";
  for (const auto& n : manipulator_.realNames()) header += "," + n + "_meas";
  header += ",x,y,z\n";
  if (!file_->write(header)) {
    std::string error = file_->error();
    file_.reset();
    return fail(std::move(error));
  }
  const std::uint32_t s = session_.load(std::memory_order_relaxed) + 1;
  session_.store(s, std::memory_order_relaxed);
  quit_.store(false, std::memory_order_relaxed);
  // The loop starts pushing only once the writer knows the session.
  writer_ = std::thread([this, s] { run(s); });
  active_.store(s, std::memory_order_release);
  return {};
}

Result<> CycleRecorder::stop() {
  active_.store(0, std::memory_order_release);
  if (writer_.joinable()) {
    quit_.store(true, std::memory_order_release);
    writer_.join();
  }
  if (!file_) return {};
  const bool ok = file_->commit();
  std::string error = ok ? std::string() : file_->error();
  file_.reset();
  if (!ok) return fail(std::move(error));
  return {};
}

void CycleRecorder::run(std::uint32_t session) {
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

}  // namespace vgt
