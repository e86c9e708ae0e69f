#pragma once
// The runtime's move and program playback: the target of a move or of the waypoint being
// played, the dwell at each waypoint, single step, and the pause while the deadman is
// released. It owns no mode and sends nothing: the runtime asks it each cycle what to command
// and tells it what the law did; it says what happened, and the runtime reports it.
// Loop thread only; nothing allocates (the program is freed by whoever end() hands it to).

#include "vgt/runtime/control_law.hpp"
#include "vgt/runtime/program.hpp"

#include <cstddef>
#include <cstdint>
#include <memory>

namespace vgt {

class ProgramPlayer {
 public:
  enum class Pause : std::uint8_t { Unchanged, Paused, Resumed };
  enum class Progress : std::uint8_t {
    Moving,        // on the way, or dwelling
    NextWaypoint,  // a new waypoint's target is set: the runtime checks it and reports it
    Finished,      // a move arrived, or the program's last dwell ran out
    StepDone,      // single step: one waypoint played
  };

  // A single move.
  void move(const MoveTarget& target);
  // A program from waypoint `first` (< its size, checked by the caller); `program` is moved
  // from. Returns NextWaypoint.
  Progress play(std::shared_ptr<const Program>& program, std::size_t first, bool singleStep);
  // Ends a move or a program. The program, if any, goes back to the caller.
  std::shared_ptr<const Program> end();

  // Once per cycle, with whether the deadman is held.
  Pause hold(bool held);
  // One period of the dwell, if dwelling and not paused.
  Progress dwell(double period);
  // The command of this cycle; false while paused or dwelling (hold).
  bool command(ControlCommand& c);
  // The law reached the target: a move is finished, a program's waypoint starts its dwell.
  Progress arrived();

  const MoveTarget& target() const { return target_; }
  const Program* program() const { return program_.get(); }
  std::size_t waypoint() const { return waypoint_; }
  bool paused() const { return paused_; }
  bool dwelling() const { return dwelling_; }

 private:
  void begin();

  MoveTarget target_;
  std::shared_ptr<const Program> program_;
  std::size_t waypoint_ = 0;
  bool singleStep_ = false, paused_ = false, dwelling_ = false, fresh_ = false;
  double dwellLeft_ = 0.0;
};

}  // namespace vgt
