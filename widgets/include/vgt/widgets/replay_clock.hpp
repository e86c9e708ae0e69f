#pragma once
// The playback position of a replay, as a plain model (no Qt): where in the recording the
// console is, whether it plays, how fast and which way. The recording's span [start, end] and
// its control period come from the recording; the position never leaves the span.
//
// Stepping moves by exactly one control period on the recording's grid of cycles
// (start + k * period): from between two cycles a step lands on the next one in its direction.

#include <array>
#include <cstdint>

namespace vgt::gui {

class ReplayClock {
 public:
  // The speeds the timeline offers, as factors of real time.
  static constexpr std::array<double, 7> kSpeeds{0.1, 0.25, 0.5, 1.0, 2.0, 5.0, 10.0};
  static constexpr double kMinSpeed = 0.1;
  static constexpr double kMaxSpeed = 10.0;

  ReplayClock() = default;
  // An end before the start is taken as the start; a period that is not positive as 1 ms
  // (a recording always has one; this only keeps the grid defined).
  ReplayClock(double start, double end, double period);

  double start() const { return start_; }
  double end() const { return end_; }
  double period() const { return period_; }
  double position() const { return position_; }
  // The cycle of the grid at or before the position, counted from the start (0 at start).
  std::uint64_t cycleIndex() const;

  bool playing() const { return playing_; }
  void play();  // at the end going forward (or the start in reverse) it starts over
  void pause();
  void togglePlay();

  double speed() const { return speed_; }
  void setSpeed(double factor);  // clamped to [kMinSpeed, kMaxSpeed]; NaN is ignored
  bool reverse() const { return reverse_; }
  void setReverse(bool on);

  // One cycle forward or back (pauses).
  void stepForward();
  void stepBack();
  // To `time`, clamped to the span (scrubbing, a click on an event). Keeps playing if it was.
  void seek(double time);

  // Playing: move by `wallSeconds` * speed in the direction of play; at an end of the span
  // the position stops there and playing ends. Returns whether the position moved.
  bool advance(double wallSeconds);

 private:
  double clamp(double t) const;
  double start_ = 0.0, end_ = 0.0, period_ = 0.001;
  double position_ = 0.0;
  double speed_ = 1.0;
  bool playing_ = false, reverse_ = false;
};

}  // namespace vgt::gui
