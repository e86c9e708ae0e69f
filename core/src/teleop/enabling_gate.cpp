#include "vgt/teleop/enabling_gate.hpp"

namespace vgt::teleop {

const char* toString(GateState s) {
  switch (s) {
    case GateState::Idle:
      return "idle";
    case GateState::AwaitNeutral:
      return "return to neutral";
    case GateState::Ready:
      return "ready";
    case GateState::Jogging:
      return "jogging";
    case GateState::MustRelease:
      return "release the enabling control";
  }
  return "?";
}

namespace {

GateAction action(GateAction::Kind k, const char* why, const Twist& rate = Twist::Zero()) {
  GateAction a;
  a.kind = k;
  a.why = why;
  a.rate = rate;
  return a;
}

}  // namespace

GateAction EnablingGate::step(const GateInput& in, const ShapingSettings& s) {
  using K = GateAction::Kind;
  const bool wasJogging = state_ == GateState::Jogging;
  const char* lost = !in.deviceLive ? "input device stopped reporting"
                     : !in.focused  ? "window lost focus"
                                    : nullptr;
  if (lost) {
    // Held through the loss: a control that comes back held was not pressed again.
    state_ = in.enabling ? GateState::MustRelease : GateState::Idle;
    return wasJogging ? action(K::Lost, lost) : GateAction{};
  }
  if (!in.enabling) {
    state_ = GateState::Idle;
    return wasJogging ? action(K::Stop, "enabling control released") : GateAction{};
  }
  if (state_ == GateState::MustRelease) return {};
  const bool neutral = atNeutral(in.deflection, s);
  if (state_ == GateState::Idle) state_ = neutral ? GateState::Ready : GateState::AwaitNeutral;
  if (state_ == GateState::AwaitNeutral) {
    if (!neutral) return {};
    state_ = GateState::Ready;
  }
  const Twist rate = shape(in.deflection, s);
  if (rate.isZero(0.0)) {
    state_ = GateState::Ready;
    return wasJogging ? action(K::Stop, "input device at neutral") : GateAction{};
  }
  state_ = GateState::Jogging;
  return action(K::Jog, "", rate);
}

GateAction EnablingGate::requireNeutral() {
  const bool wasJogging = state_ == GateState::Jogging;
  if (state_ != GateState::Idle && state_ != GateState::MustRelease)
    state_ = GateState::AwaitNeutral;
  return wasJogging ? action(GateAction::Kind::Stop, "device must return to neutral")
                    : GateAction{};
}

}  // namespace vgt::teleop
