#pragma once
// The runtime's modes and the one table of their transitions (docs/runtime.md, "Modes"): for
// every mode, what each request or event does to it. The runtime changes its mode only
// through this table; a request the table refuses is answered with a Refused event.

#include <cstdint>
#include <string_view>

namespace vgt {

enum class Mode : std::uint8_t {
  Disabled,  // no commands are sent; the drives hold
  Enabled,   // idle: holding the present position
  Jogging,
  MovingToTarget,
  PlayingProgram,
  Fault,  // quick-stopped; needs resetFault() (E-stop included)
};
std::string_view toString(Mode m);
inline constexpr int kModeCount = 6;
// The modes in which the runtime sends a command every cycle.
constexpr bool sendsCommands(Mode m) {
  return m != Mode::Disabled && m != Mode::Fault;
}

// What may change a mode: the operator's requests, and what the loop finds.
enum class ModeEvent : std::uint8_t {
  Enable,       // enable() completed: the backend is Ready and the command re-synced
  Disable,      // disable()
  Jog,          // a jog held on the deadman
  MoveTo,       // moveTo()
  Play,         // playProgram()
  MotionEnded,  // a jog released, a target reached, a program finished, stopMotion(), an abort
  Fault,        // any fault, E-stop included
  Reset,        // resetFault() accepted
  Recover,      // permitRecovery(): changes no mode, allowed in some
};
std::string_view toString(ModeEvent e);
inline constexpr int kModeEventCount = 9;

struct Transition {
  enum class Kind : std::uint8_t {
    Go,      // the mode becomes `to`
    Stay,    // accepted; the mode stays (an enable while enabled, a reset without a fault)
    Refuse,  // refused: the runtime says so with a Refused event
  };
  Kind kind = Kind::Refuse;
  Mode to = Mode::Disabled;  // for Go
};

// The transition table (mode_machine.cpp), row by row:
//
//   from \ event    Enable   Disable   Jog      MoveTo   Play     MotionEnded Fault  Reset Recover
//   Disabled        Enabled  stay      refuse   refuse   refuse   stay        Fault  stay     stay
//   Enabled         stay     Disabled  Jogging  Moving   Playing  stay        Fault  stay refuse
//   Jogging         stay     Disabled  stay     Moving   Playing  Enabled     Fault  stay refuse
//   MovingToTarget  stay     Disabled  refuse   refuse   refuse   Enabled     Fault  stay refuse
//   PlayingProgram  stay     Disabled  refuse   refuse   refuse   Enabled     Fault  stay refuse
//   Fault           refuse   stay      refuse   refuse   refuse   stay        stay   Disabled stay
Transition transition(Mode from, ModeEvent event);

}  // namespace vgt
