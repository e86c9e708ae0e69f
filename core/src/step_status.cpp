#include "vgt/step_status.hpp"

#include "enum_names.hpp"

#include <array>

namespace vgt {

namespace {

constexpr std::array<const char*, 10> kCodeNames{
    "none",          "held",        "target_reached", "joint_limit",     "singular",
    "unassemblable", "unreachable", "no_target",      "invalid_command", "clearance"};
static_assert(kCodeNames.size() == detail::countUpTo(StepCode::Clearance));

// nullptr: nothing to tell the operator.
constexpr std::array<const char*, 10> kReasons{
    nullptr,
    nullptr,
    "target reached",
    "a real joint limit stops the motion",
    "singular: the undamped (paper) pseudoinverse has no solution here",
    "a module cannot be assembled there",
    "the target cannot be reached (no solution or wrong size)",
    "no target",
    "invalid command",
    "a truss member would come closer to an obstacle than the minimum clearance"};
static_assert(kReasons.size() == kCodeNames.size());

}  // namespace

const char* toString(StepCode code) {
  return detail::nameOf(code, kCodeNames);
}

const char* StepStatus::reason() const {
  return detail::nameOf(code, kReasons);
}

}  // namespace vgt
