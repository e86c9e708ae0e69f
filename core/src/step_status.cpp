#include "vgt/step_status.hpp"

namespace vgt {

const char* toString(StepCode code) {
  switch (code) {
    case StepCode::Ok:
      return "none";
    case StepCode::Held:
      return "held";
    case StepCode::TargetReached:
      return "target_reached";
    case StepCode::JointLimit:
      return "joint_limit";
    case StepCode::Singular:
      return "singular";
    case StepCode::Unassemblable:
      return "unassemblable";
    case StepCode::Unreachable:
      return "unreachable";
    case StepCode::NoTarget:
      return "no_target";
    case StepCode::InvalidCommand:
      return "invalid_command";
  }
  return "unknown";
}

const char* StepStatus::reason() const {
  switch (code) {
    case StepCode::Ok:
    case StepCode::Held:
      return nullptr;
    case StepCode::TargetReached:
      return "target reached";
    case StepCode::JointLimit:
      return "a real joint limit stops the motion";
    case StepCode::Singular:
      return "singular: the undamped (paper) pseudoinverse has no solution here";
    case StepCode::Unassemblable:
      return "a module cannot be assembled there";
    case StepCode::Unreachable:
      return "the target cannot be reached (no solution or wrong size)";
    case StepCode::NoTarget:
      return "no target";
    case StepCode::InvalidCommand:
      return "invalid command";
  }
  return "unknown";
}

}  // namespace vgt
