#include "vgt/widgets/console_model.hpp"

namespace vgt::gui {

const char* toString(ConsoleMode m) {
  switch (m) {
    case ConsoleMode::Disabled:
      return "Disabled";
    case ConsoleMode::Enabled:
      return "Enabled";
    case ConsoleMode::Jogging:
      return "Jogging";
    case ConsoleMode::Moving:
      return "Moving";
    case ConsoleMode::Playing:
      return "Playing";
    case ConsoleMode::Fault:
      return "Fault";
  }
  return "?";
}

const char* toString(Severity s) {
  switch (s) {
    case Severity::Info:
      return "info";
    case Severity::Warning:
      return "warning";
    case Severity::Fault:
      return "fault";
  }
  return "?";
}

const char* toString(LimitMode m) {
  switch (m) {
    case LimitMode::Stop:
      return "stop";
    case LimitMode::Scale:
      return "scale";
    case LimitMode::Sns:
      return "sns";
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
