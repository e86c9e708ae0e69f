#include "fake_console.hpp"

namespace vgt::gui::test {

const char* toString(SentCommand::Kind k) {
  using K = SentCommand::Kind;
  switch (k) {
    case K::Enable:
      return "Enable";
    case K::Estop:
      return "Estop";
    case K::Acknowledge:
      return "Acknowledge";
    case K::Reset:
      return "Reset";
    case K::PermitRecovery:
      return "PermitRecovery";
    case K::SpeedOverride:
      return "SpeedOverride";
    case K::JogFrame:
      return "JogFrame";
    case K::LimitMode:
      return "LimitMode";
    case K::NullSpace:
      return "NullSpace";
    case K::Cell:
      return "Cell";
    case K::Clearance:
      return "Clearance";
    case K::JogCartesian:
      return "JogCartesian";
    case K::JogVirtual:
      return "JogVirtual";
    case K::JogReal:
      return "JogReal";
    case K::StepCartesian:
      return "StepCartesian";
    case K::StepVirtual:
      return "StepVirtual";
    case K::StepReal:
      return "StepReal";
    case K::MoveTo:
      return "MoveTo";
    case K::PlayProgram:
      return "PlayProgram";
    case K::RefreshHold:
      return "RefreshHold";
    case K::StopMotion:
      return "StopMotion";
    case K::HoldLost:
      return "HoldLost";
    case K::NoteWarning:
      return "NoteWarning";
  }
  return "?";
}

int FakeConsole::count(Kind k) const {
  int n = 0;
  for (const auto& c : sent) n += c.kind == k;
  return n;
}

const SentCommand* FakeConsole::last(Kind k) const {
  for (auto it = sent.rbegin(); it != sent.rend(); ++it)
    if (it->kind == k) return &*it;
  return nullptr;
}

const SentCommand* FakeConsole::latest() const {
  return sent.empty() ? nullptr : &sent.back();
}

std::string FakeConsole::sequence() const {
  std::string s;
  for (const auto& c : sent) {
    if (!s.empty()) s.push_back(' ');
    s.append(toString(c.kind));
  }
  return s;
}

SentCommand& FakeConsole::record(Kind k) {
  sent.emplace_back();
  sent.back().kind = k;
  return sent.back();
}

bool FakeConsole::snapshot(ConsoleState& out) {
  if (busy) return false;
  out = state;
  ++snapshots;
  return true;
}

void FakeConsole::enable(bool on) {
  record(Kind::Enable).on = on;
}
void FakeConsole::estop() {
  record(Kind::Estop);
}
void FakeConsole::acknowledge(std::uint64_t eventId) {
  record(Kind::Acknowledge).eventId = eventId;
}
void FakeConsole::reset() {
  record(Kind::Reset);
}
void FakeConsole::permitRecovery(int realJoint) {
  record(Kind::PermitRecovery).index = realJoint;
}
void FakeConsole::setSpeedOverride(double fraction) {
  record(Kind::SpeedOverride).value = fraction;
}
void FakeConsole::setJogFrame(const ControlFrame& frame, const std::string& name) {
  SentCommand& c = record(Kind::JogFrame);
  c.frame = frame;
  c.text = name;
}
void FakeConsole::setLimitMode(LimitMode mode) {
  record(Kind::LimitMode).limitMode = mode;
}
void FakeConsole::setNullSpace(NullSpaceObjective objective, double gain) {
  SentCommand& c = record(Kind::NullSpace);
  c.nullSpace = objective;
  c.value = gain;
}
void FakeConsole::setCell(ObstacleSet cell, const std::string& source) {
  SentCommand& c = record(Kind::Cell);
  c.cell = std::move(cell);
  c.text = source;
}
void FakeConsole::setClearance(double inches) {
  record(Kind::Clearance).value = inches;
}
void FakeConsole::jogCartesian(const Twist& unitRate) {
  record(Kind::JogCartesian).twist = unitRate;
}
void FakeConsole::jogVirtual(int joint, double unitRate) {
  SentCommand& c = record(Kind::JogVirtual);
  c.index = joint;
  c.value = unitRate;
}
void FakeConsole::jogReal(int joint, double unitRate) {
  SentCommand& c = record(Kind::JogReal);
  c.index = joint;
  c.value = unitRate;
}
void FakeConsole::stepCartesian(int component, double delta) {
  SentCommand& c = record(Kind::StepCartesian);
  c.index = component;
  c.value = delta;
}
void FakeConsole::stepVirtual(int joint, double delta) {
  SentCommand& c = record(Kind::StepVirtual);
  c.index = joint;
  c.value = delta;
}
void FakeConsole::stepReal(int joint, double delta) {
  SentCommand& c = record(Kind::StepReal);
  c.index = joint;
  c.value = delta;
}
void FakeConsole::moveTo(const MoveTarget& target) {
  record(Kind::MoveTo).target = target;
}
void FakeConsole::playProgram(std::shared_ptr<const Program> program, int fromIndex,
                              bool singleStep) {
  SentCommand& c = record(Kind::PlayProgram);
  c.program = std::move(program);
  c.index = fromIndex;
  c.singleStep = singleStep;
}
void FakeConsole::refreshHold() {
  record(Kind::RefreshHold);
}
void FakeConsole::stopMotion() {
  record(Kind::StopMotion);
}
void FakeConsole::holdLost(const std::string& why) {
  record(Kind::HoldLost).text = why;
}
void FakeConsole::noteWarning(const std::string& text) {
  record(Kind::NoteWarning).text = text;
}

}  // namespace vgt::gui::test
