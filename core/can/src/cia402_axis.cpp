#include "vgt/can/cia402_axis.hpp"

namespace vgt::can {

DriveState Cia402Axis::update(std::uint16_t statusword) {
  const DriveState before = state_;
  statusword_ = statusword;
  state_ = decodeStatusword(statusword);
  return before;
}

std::uint16_t Cia402Axis::towardsEnabled() {
  switch (state_) {
    case DriveState::Fault:
      faultResetHigh_ = !faultResetHigh_;
      return faultResetHigh_ ? cw::kFaultReset : cw::kDisableVoltage;
    case DriveState::FaultReactionActive:
    case DriveState::NotReadyToSwitchOn:
      return cw::kDisableVoltage;  // wait: the drive leaves these states by itself
    case DriveState::QuickStopActive:
      // Leave the quick stop through Switch on disabled rather than transition 16, so that
      // re-enabling always takes the same, fully checked path.
      return cw::kDisableVoltage;
    case DriveState::SwitchOnDisabled:
      return cw::kShutdown;
    case DriveState::ReadyToSwitchOn:
      return cw::kSwitchOn;
    case DriveState::SwitchedOn:
    case DriveState::OperationEnabled:
      return cw::kEnableOperation;
  }
  return cw::kDisableVoltage;
}

std::uint16_t Cia402Axis::controlword(Goal goal, bool haveReference) {
  if (goal == Goal::Operate) return cw::kEnableOperation;
  if (goal == Goal::Hold) return cw::kQuickStop;
  const std::uint16_t c = towardsEnabled();
  // No enable before the target is a validated reference of this sequence.
  return c == cw::kEnableOperation && !haveReference ? cw::kSwitchOn : c;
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
