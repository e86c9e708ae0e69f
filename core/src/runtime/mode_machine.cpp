#include "vgt/runtime/mode_machine.hpp"
#include "enum_names.hpp"

#include <array>

namespace vgt {

namespace {

using K = Transition::Kind;
constexpr Transition go(Mode m) {
  return {K::Go, m};
}
constexpr Transition kStay{K::Stay, Mode::Disabled};
constexpr Transition kRefuse{K::Refuse, Mode::Disabled};

// Rows: Mode; columns: ModeEvent (Enable, Disable, Jog, MoveTo, Play, MotionEnded, Fault,
// Reset, Recover). The header draws the same table.
constexpr std::array<std::array<Transition, kModeEventCount>, kModeCount> kTable = {{
    // Disabled
    {go(Mode::Enabled), kStay, kRefuse, kRefuse, kRefuse, kStay, go(Mode::Fault), kStay, kStay},
    // Enabled
    {kStay, go(Mode::Disabled), go(Mode::Jogging), go(Mode::MovingToTarget),
     go(Mode::PlayingProgram), kStay, go(Mode::Fault), kStay, kRefuse},
    // Jogging
    {kStay, go(Mode::Disabled), kStay, go(Mode::MovingToTarget), go(Mode::PlayingProgram),
     go(Mode::Enabled), go(Mode::Fault), kStay, kRefuse},
    // MovingToTarget
    {kStay, go(Mode::Disabled), kRefuse, kRefuse, kRefuse, go(Mode::Enabled), go(Mode::Fault),
     kStay, kRefuse},
    // PlayingProgram
    {kStay, go(Mode::Disabled), kRefuse, kRefuse, kRefuse, go(Mode::Enabled), go(Mode::Fault),
     kStay, kRefuse},
    // Fault: only a reset leaves it; a second fault keeps the first reason.
    {kRefuse, kStay, kRefuse, kRefuse, kRefuse, kStay, kStay, go(Mode::Disabled), kStay},
}};

}  // namespace

Transition transition(Mode from, ModeEvent event) {
  const auto m = static_cast<std::size_t>(from), e = static_cast<std::size_t>(event);
  if (m >= kTable.size() || e >= kTable[m].size()) return kRefuse;
  return kTable[m][e];
}

constexpr std::array<std::string_view, 6> kModeNames{"Disabled",       "Enabled",        "Jogging",
                                                     "MovingToTarget", "PlayingProgram", "Fault"};
static_assert(kModeNames.size() == detail::countUpTo(Mode::Fault));

std::string_view toString(Mode m) {
  return detail::nameOf(m, kModeNames);
}

constexpr std::array<std::string_view, 9> kModeEventNames{
    "enable", "disable", "jog", "move", "program", "motion ended", "fault", "reset", "recovery"};
static_assert(kModeEventNames.size() == detail::countUpTo(ModeEvent::Recover));

std::string_view toString(ModeEvent e) {
  return detail::nameOf(e, kModeEventNames);
}

}  // namespace vgt
