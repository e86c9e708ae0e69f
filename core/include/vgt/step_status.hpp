#pragma once
// What one control step did. One status for the resolved-rate controller and for every
// ControlLaw the runtime runs, so that a value means the same thing in every layer. Small and
// trivially copyable: it is the error contract of the hot path (docs/architecture.md).

#include <cstdint>

namespace vgt {

enum class StepCode : std::uint8_t {
  Ok,              // the step went as commanded (possibly scaled by limits, possibly damped)
  Held,            // nothing was commanded: Phi and L stay where they are
  TargetReached,   // a move arrived at its target and is at rest
  JointLimit,      // a real joint limit stops the motion (joint, atMax)
  Singular,        // the undamped (paper) pseudoinverse has no solution here; nothing moved
  Unassemblable,   // the step would leave the set where a module can be assembled (element)
  Unreachable,     // a target with no solution or of the wrong size; nothing moved
  NoTarget,        // a step towards a target while there is none
  InvalidCommand,  // a non-finite rate, dt <= 0, a joint index or speed out of range
  Clearance,       // a truss member would come closer to an obstacle than the clearance
                   // (member, obstacle)
};

// "none", "joint_limit", ...: the names the command-line tools print.
const char* toString(StepCode code);

struct StepStatus {
  StepCode code = StepCode::Held;
  // The real joint at a limit: the one that stops the motion (JointLimit), or, while the sns
  // limit policy carries the motion on, the most critical one it holds at a limit. -1: none.
  int joint = -1;
  bool atMax = false;  // the side of `joint`'s limit
  int element = -1;    // Unassemblable: the chain element that cannot be assembled, or -1
  // The truss member (index into Manipulator::geometry()'s members) and the obstacle (index
  // into the settings' obstacles) at the clearance: the pair that stops the motion
  // (Clearance), or, while sns carries the motion on along an obstacle, the pair it holds at
  // the clearance. -1: none.
  int member = -1;
  int obstacle = -1;

  // The motion ended (or never started) because of this step: everything but Ok and Held.
  // TargetReached is an end as well, a wanted one.
  bool ended() const { return code != StepCode::Ok && code != StepCode::Held; }
  // A stop the operator must be told about: every end but TargetReached.
  bool failed() const { return ended() && code != StepCode::TargetReached; }
  // For the operator: a static sentence naming why the motion stopped, or nullptr for Ok/Held.
  const char* reason() const;
};

}  // namespace vgt
