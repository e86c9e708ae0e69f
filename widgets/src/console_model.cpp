#include "vgt/widgets/console_model.hpp"

namespace vgt::gui {

const char* modeLabel(Mode m) {
  switch (m) {
    case Mode::Disabled:
      return "Disabled";
    case Mode::Enabled:
      return "Enabled";
    case Mode::Jogging:
      return "Jogging";
    case Mode::MovingToTarget:
      return "Moving";
    case Mode::PlayingProgram:
      return "Playing";
    case Mode::Fault:
      return "Fault";
  }
  return "?";
}

// An Error is what stopped the machine, so the operator reads "fault".
const char* severityLabel(Severity s) {
  switch (s) {
    case Severity::Info:
      return "info";
    case Severity::Warning:
      return "warning";
    case Severity::Error:
      return "fault";
  }
  return "?";
}

const char* toString(NullSpaceObjective o) {
  switch (o) {
    case NullSpaceObjective::None:
      return "none";
    case NullSpaceObjective::Ones:
      return "ones";
    case NullSpaceObjective::Limits:
      return "limits";
    case NullSpaceObjective::Manipulability:
      return "manip";
    case NullSpaceObjective::Obstacles:
      return "obstacles";
  }
  return "?";
}

}  // namespace vgt::gui
