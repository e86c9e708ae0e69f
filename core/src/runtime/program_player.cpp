#include "vgt/runtime/program_player.hpp"

namespace vgt {

void ProgramPlayer::move(const MoveTarget& target) {
  target_ = target;
  fresh_ = true;
  paused_ = dwelling_ = false;
}

ProgramPlayer::Progress ProgramPlayer::play(std::shared_ptr<const Program>& program,
                                            std::size_t first, bool singleStep) {
  program_ = std::move(program);
  waypoint_ = first;
  singleStep_ = singleStep;
  paused_ = false;
  begin();
  return Progress::NextWaypoint;
}

void ProgramPlayer::begin() {
  target_ = program_->target(waypoint_);
  fresh_ = true;
  dwelling_ = false;
}

std::shared_ptr<const Program> ProgramPlayer::end() {
  paused_ = dwelling_ = false;
  return std::move(program_);
}

ProgramPlayer::Pause ProgramPlayer::hold(bool held) {
  if (!held) {
    const bool was = paused_;
    paused_ = true;
    return was ? Pause::Unchanged : Pause::Paused;
  }
  if (!paused_) return Pause::Unchanged;
  paused_ = false;
  fresh_ = true;  // the law re-plans from where it stopped
  return Pause::Resumed;
}

ProgramPlayer::Progress ProgramPlayer::dwell(double period) {
  if (paused_ || !dwelling_) return Progress::Moving;
  dwellLeft_ -= period;
  if (dwellLeft_ > 0.0) return Progress::Moving;
  dwelling_ = false;
  if (++waypoint_ >= program_->waypoints.size()) return Progress::Finished;
  if (singleStep_) return Progress::StepDone;
  begin();
  return Progress::NextWaypoint;
}

bool ProgramPlayer::command(ControlCommand& c) {
  if (paused_ || dwelling_) return false;
  c.kind = ControlCommand::Kind::MoveTo;
  c.target = target_;
  c.fresh = fresh_;
  fresh_ = false;
  return true;
}

ProgramPlayer::Progress ProgramPlayer::arrived() {
  if (!program_) return Progress::Finished;
  dwelling_ = true;
  dwellLeft_ = program_->waypoints[waypoint_].dwell;
  return Progress::Moving;
}

}  // namespace vgt
