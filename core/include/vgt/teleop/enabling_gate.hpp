#pragma once
// The enabling rule of a 6-axis input device, as a state machine over plain values: the
// console samples the device, the enabling control and the window's focus on each refresh
// and sends what step() decides.
//
//  - Motion needs the enabling control held (a device button or Space), the console's window
//    in focus, and a device that is reporting.
//  - Releasing the control stops the jog; losing the focus or the device ends it as a loss
//    (the operator is told why), and the control must then be released and pressed again.
//  - A device deflected when the control is pressed, or at requireNeutral() (the console was
//    enabled or reset), commands nothing until it has been back within the deadband.
//  - While moving, every step re-sends the rate, which refreshes the runtime's deadman; a
//    console that stops stepping (a frozen UI) stops the motion through the runtime's timeout.

#include "vgt/teleop/shaping.hpp"
#include "vgt/types.hpp"

namespace vgt::teleop {

struct GateInput {
  bool enabling = false;    // the enabling control is held
  bool focused = false;     // the console's window is the active one
  bool deviceLive = false;  // the device is connected and reporting
  Twist deflection = Twist::Zero();
};

struct GateAction {
  enum class Kind {
    None,  // send nothing
    Jog,   // send (or re-send) jogCartesian(rate)
    Stop,  // stopMotion(): a release, or the device back at neutral
    Lost,  // holdLost(why): the input that held the jog stopped being live
  };
  Kind kind = Kind::None;
  Twist rate = Twist::Zero();
  const char* why = "";
};

enum class GateState {
  Idle,          // enabling control not held
  AwaitNeutral,  // held, but the device was deflected when it had to be at rest
  Ready,         // held, device at neutral (or shaped to zero)
  Jogging,       // held, commanding a rate
  MustRelease,   // held through a loss: release and press again
};
const char* toString(GateState s);

class EnablingGate {
 public:
  GateAction step(const GateInput& in, const ShapingSettings& s);
  // The device must come back to neutral before it commands anything (the console was just
  // enabled or reset). Returns Stop if a jog was running.
  GateAction requireNeutral();
  GateState state() const { return state_; }

 private:
  GateState state_ = GateState::Idle;
};

}  // namespace vgt::teleop
