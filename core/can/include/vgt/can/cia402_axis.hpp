#pragma once
// The CiA 402 state machine of one drive as the master drives it: the state its statusword
// shows, the controlword of each SYNC (the enable sequence with fault reset, operation, quick
// stop), and what a change of state means while enabling or running. Which target goes with the
// controlword is the master's, through TargetGuard.

#include "vgt/can/canopen.hpp"
#include "vgt/hardware/backend.hpp"

#include <cstdint>
#include <optional>
#include <string>

namespace vgt::can {

class Cia402Axis {
 public:
  // What the master wants of the drive this SYNC.
  enum class Goal { Hold, Enable, Operate };

  struct Fault {
    BackendFault kind;
    std::string what;  // for the operator, without the node's name
  };

  // A new enable sequence: no Operation enabled seen yet, fault reset from low.
  void restart() {
    reachedEnabled_ = false;
    faultResetHigh_ = false;
  }
  // The statusword of a TPDO or of an SDO read; returns the state before.
  DriveState update(std::uint16_t statusword);
  void noteEmcy(std::uint16_t code) { lastEmcy_ = code; }

  std::uint16_t statusword() const { return statusword_; }
  DriveState state() const { return state_; }
  bool enabled() const { return state_ == DriveState::OperationEnabled; }

  // Hold: quick stop. Operate: enable operation. Enable: one step towards Operation enabled (a
  // drive in Fault gets a fault reset, alternating so that bit 7 has a rising edge), but never
  // "enable operation" before `haveReference` (a validated target reference of this sequence).
  std::uint16_t controlword(Goal goal, bool haveReference);

  // After update() with the state before: a drive that had reached Operation enabled in this
  // enable sequence and left it.
  std::optional<Fault> checkEnabling(DriveState before);
  // While running: a drive in Fault, out of Operation enabled, or reporting a following error.
  std::optional<Fault> checkRunning() const;

 private:
  // One step towards Operation enabled from the present state.
  std::uint16_t towardsEnabled();

  std::uint16_t statusword_ = 0;
  DriveState state_ = DriveState::NotReadyToSwitchOn;
  bool reachedEnabled_ = false;  // in this enable sequence
  bool faultResetHigh_ = false;
  std::uint16_t lastEmcy_ = 0;
};

}  // namespace vgt::can
