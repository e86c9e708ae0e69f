#include "vgt/can/cia402_axis.hpp"

namespace vgt::can {

DriveState Cia402Axis::update(std::uint16_t statusword) {
  const DriveState before = state_;
  statusword_ = statusword;
  state_ = decodeStatusword(statusword);
  return before;
}

std::uint16_t Cia402Axis::controlword(Goal goal, bool haveReference) {
  if (goal == Goal::Operate) return cw::kEnableOperation;
  if (goal == Goal::Hold) return cw::kQuickStop;
  std::uint16_t c = cw::kDisableVoltage;
  switch (state_) {
    case DriveState::Fault:
      faultResetHigh_ = !faultResetHigh_;
      c = faultResetHigh_ ? cw::kFaultReset : cw::kDisableVoltage;
      break;
    case DriveState::FaultReactionActive:
    case DriveState::NotReadyToSwitchOn:
      c = cw::kDisableVoltage;  // wait: the drive leaves these states by itself
      break;
    case DriveState::QuickStopActive:
      // Leave the quick stop through Switch on disabled rather than transition 16, so that
      // re-enabling always takes the same, fully checked path.
      c = cw::kDisableVoltage;
      break;
    case DriveState::SwitchOnDisabled:
      c = cw::kShutdown;
      break;
    case DriveState::ReadyToSwitchOn:
      c = cw::kSwitchOn;
      break;
    case DriveState::SwitchedOn:
    case DriveState::OperationEnabled:
      c = cw::kEnableOperation;
      break;
  }
  // No enable before the target is a validated reference of this sequence.
  if (c == cw::kEnableOperation && !haveReference) c = cw::kSwitchOn;
  return c;
}

std::optional<Cia402Axis::Fault> Cia402Axis::checkEnabling(DriveState before) {
  if (enabled()) {
    reachedEnabled_ = true;
    return std::nullopt;
  }
  if (reachedEnabled_ && before == DriveState::OperationEnabled)
    return Fault{BackendFault::DriveFault,
                 std::string("drive left Operation enabled during the enable sequence (now ") +
                     driveStateName(state_) + ")"};
  return std::nullopt;
}

std::optional<Cia402Axis::Fault> Cia402Axis::checkRunning() const {
  if (state_ == DriveState::Fault || state_ == DriveState::FaultReactionActive)
    return Fault{BackendFault::DriveFault,
                 std::string("drive in ") + driveStateName(state_) + " state (statusword " +
                     hex(statusword_, 4) + ")" +
                     (lastEmcy_ ? ", last EMCY " + emcyText(lastEmcy_) : std::string())};
  if (!enabled())
    return Fault{BackendFault::DriveFault,
                 std::string("drive left Operation enabled (now ") + driveStateName(state_) + ")"};
  if (statusword_ & sw::kFollowingError)
    return Fault{BackendFault::FollowingError, "the drive reports a following error"};
  return std::nullopt;
}

}  // namespace vgt::can
