#include "vgt/widgets/replay_clock.hpp"

#include <algorithm>
#include <cmath>

namespace vgt::gui {

namespace {
// A position within this fraction of a period of a grid point counts as on it (the sum of
// many steps drifts by rounding).
constexpr double kOnGrid = 1e-6;
}  // namespace

ReplayClock::ReplayClock(double start, double end, double period)
    : start_(start),
      end_(std::max(start, end)),
      period_(period > 0.0 && std::isfinite(period) ? period : 0.001),
      position_(start) {}

double ReplayClock::clamp(double t) const {
  return std::clamp(t, start_, end_);
}

std::uint64_t ReplayClock::cycleIndex() const {
  const double k = std::floor((position_ - start_) / period_ + kOnGrid);
  return k > 0.0 ? static_cast<std::uint64_t>(k) : 0;
}

void ReplayClock::play() {
  if (!reverse_ && position_ >= end_) position_ = start_;
  if (reverse_ && position_ <= start_) position_ = end_;
  playing_ = end_ > start_;
}

void ReplayClock::pause() {
  playing_ = false;
}

void ReplayClock::togglePlay() {
  playing_ ? pause() : play();
}

void ReplayClock::setSpeed(double factor) {
  if (std::isnan(factor)) return;
  speed_ = std::clamp(factor, kMinSpeed, kMaxSpeed);
}

void ReplayClock::setReverse(bool on) {
  reverse_ = on;
}

void ReplayClock::stepForward() {
  playing_ = false;
  const double k = std::floor((position_ - start_) / period_ + kOnGrid) + 1.0;
  position_ = clamp(start_ + k * period_);
}

void ReplayClock::stepBack() {
  playing_ = false;
  const double k = std::ceil((position_ - start_) / period_ - kOnGrid) - 1.0;
  position_ = clamp(start_ + k * period_);
}

void ReplayClock::seek(double time) {
  if (std::isnan(time)) return;
  position_ = clamp(time);
}

bool ReplayClock::advance(double wallSeconds) {
  if (!playing_ || !(wallSeconds > 0.0)) return false;
  const double before = position_;
  position_ = clamp(position_ + (reverse_ ? -1.0 : 1.0) * wallSeconds * speed_);
  if ((!reverse_ && position_ >= end_) || (reverse_ && position_ <= start_)) playing_ = false;
  return position_ != before;
}

}  // namespace vgt::gui
