// The transition table against the rules it must keep (docs/runtime.md, "Modes"), stated
// here on their own: walked over every mode and every event.
#include "vgt/runtime/mode_machine.hpp"

#include <gtest/gtest.h>

#include <string>

using namespace vgt;

namespace {

using K = Transition::Kind;

constexpr Mode kModes[] = {Mode::Disabled,       Mode::Enabled,        Mode::Jogging,
                           Mode::MovingToTarget, Mode::PlayingProgram, Mode::Fault};
constexpr ModeEvent kEvents[] = {ModeEvent::Enable, ModeEvent::Disable, ModeEvent::Jog,
                                 ModeEvent::MoveTo, ModeEvent::Play,    ModeEvent::MotionEnded,
                                 ModeEvent::Fault,  ModeEvent::Reset,   ModeEvent::Recover};

bool moving(Mode m) {
  return m == Mode::Jogging || m == Mode::MovingToTarget || m == Mode::PlayingProgram;
}

std::string at(Mode m, ModeEvent e) {
  return std::string(toString(m)) + " + " + std::string(toString(e));
}

TEST(ModeMachine, EveryCellKeepsTheRules) {
  static_assert(sizeof kModes / sizeof kModes[0] == kModeCount);
  static_assert(sizeof kEvents / sizeof kEvents[0] == kModeEventCount);
  for (Mode m : kModes) {
    for (ModeEvent e : kEvents) {
      const Transition t = transition(m, e);
      SCOPED_TRACE(at(m, e));
      // A Go changes the mode; anything else keeps it.
      if (t.kind == K::Go) {
        EXPECT_NE(t.to, m);
      }
      // Only a reset leaves Fault, and it leaves to Disabled, never straight into motion.
      if (m == Mode::Fault && t.kind == K::Go) {
        EXPECT_EQ(e, ModeEvent::Reset);
        EXPECT_EQ(t.to, Mode::Disabled);
      }
      // Every fault ends in Fault.
      if (e == ModeEvent::Fault) {
        EXPECT_TRUE(t.kind == K::Go ? t.to == Mode::Fault : m == Mode::Fault);
      }
      // Motion starts only from Enabled or a jog, never from Disabled or Fault.
      if (e == ModeEvent::Jog || e == ModeEvent::MoveTo || e == ModeEvent::Play) {
        const bool allowed = m == Mode::Enabled || m == Mode::Jogging;
        EXPECT_EQ(t.kind != K::Refuse, allowed || (e == ModeEvent::Jog && m == Mode::Jogging));
        if (t.kind == K::Go) {
          EXPECT_TRUE(moving(t.to));
        }
      }
      // Nothing enters a motion mode but a motion request.
      if (t.kind == K::Go && moving(t.to)) {
        EXPECT_TRUE(e == ModeEvent::Jog || e == ModeEvent::MoveTo || e == ModeEvent::Play);
      }
      // Disable always works, except in Fault, which only a reset leaves.
      if (e == ModeEvent::Disable && m != Mode::Fault) {
        EXPECT_EQ(t.kind == K::Go ? t.to : m, Mode::Disabled);
      }
      // The end of a motion goes back to Enabled, and is nothing outside one.
      if (e == ModeEvent::MotionEnded) {
        if (moving(m)) {
          EXPECT_EQ(t.to, Mode::Enabled);
        } else {
          EXPECT_EQ(t.kind, K::Stay);
        }
      }
      // Enabling: from Disabled only; refused in Fault.
      if (e == ModeEvent::Enable) {
        if (m == Mode::Disabled) {
          EXPECT_EQ(t.to, Mode::Enabled);
        }
        if (m == Mode::Fault) {
          EXPECT_EQ(t.kind, K::Refuse);
        }
        if (m != Mode::Disabled && m != Mode::Fault) {
          EXPECT_EQ(t.kind, K::Stay);
        }
      }
      // The recovery permission: asked for in Fault or Disabled only, and no mode change.
      if (e == ModeEvent::Recover) {
        EXPECT_EQ(t.kind, m == Mode::Fault || m == Mode::Disabled ? K::Stay : K::Refuse);
      }
      // A reset outside Fault changes nothing.
      if (e == ModeEvent::Reset && m != Mode::Fault) {
        EXPECT_EQ(t.kind, K::Stay);
      }
    }
  }
}

TEST(ModeMachine, CommandsFlowOnlyOutsideDisabledAndFault) {
  for (Mode m : kModes)
    EXPECT_EQ(sendsCommands(m), m != Mode::Disabled && m != Mode::Fault) << toString(m);
}

}  // namespace
