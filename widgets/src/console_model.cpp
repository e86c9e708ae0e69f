#include "vgt/widgets/console_model.hpp"

#include <array>
#include <cstddef>

namespace vgt::gui {

namespace {

// Each table in its enum's order; the static_asserts keep a new value from going without a
// label.
constexpr std::array<const char*, 6> kModeLabels{"Disabled", "Enabled", "Jogging",
                                                 "Moving",   "Playing", "Fault"};
static_assert(kModeLabels.size() == static_cast<std::size_t>(Mode::Fault) + 1);

// An Error is what stopped the machine, so the operator reads "fault".
constexpr std::array<const char*, 3> kSeverityLabels{"info", "warning", "fault"};
static_assert(kSeverityLabels.size() == static_cast<std::size_t>(Severity::Error) + 1);

constexpr std::array<const char*, 5> kObjectiveNames{"none", "ones", "limits", "manip",
                                                     "obstacles"};
static_assert(kObjectiveNames.size() ==
              static_cast<std::size_t>(NullSpaceObjective::Obstacles) + 1);

template <class Enum, std::size_t N>
const char* labelOf(Enum value, const std::array<const char*, N>& labels) {
  const auto i = static_cast<std::size_t>(value);
  return i < N ? labels[i] : "?";
}

}  // namespace

const char* modeLabel(Mode m) {
  return labelOf(m, kModeLabels);
}

const char* severityLabel(Severity s) {
  return labelOf(s, kSeverityLabels);
}

const char* toString(NullSpaceObjective o) {
  return labelOf(o, kObjectiveNames);
}

}  // namespace vgt::gui
