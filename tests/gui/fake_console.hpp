#pragma once
// A ConsoleBackend for testing a view alone: it serves a state the test scripts and records
// every command a view sends, with its arguments, in order. Nothing moves: what a view shows
// follows only from the scripted state, and what it asks for is only what it sent.

#include "vgt/widgets/console_model.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace vgt::gui::test {

struct SentCommand {
  enum class Kind {
    Enable,
    Estop,
    Acknowledge,
    Reset,
    PermitRecovery,
    SpeedOverride,
    JogFrame,
    LimitMode,
    NullSpace,
    Cell,
    Clearance,
    JogCartesian,
    JogVirtual,
    JogReal,
    StepCartesian,
    StepVirtual,
    StepReal,
    MoveTo,
    PlayProgram,
    RefreshHold,
    StopMotion,
    HoldLost,
    NoteWarning,
  };
  Kind kind = Kind::StopMotion;
  bool on = false;              // Enable
  int index = -1;               // the joint, the Cartesian component, the first waypoint
  double value = 0.0;           // unit rate, step, override fraction, null-space gain
  std::uint64_t eventId = 0;    // Acknowledge
  Twist twist = Twist::Zero();  // JogCartesian
  ControlFrame frame;           // JogFrame
  std::string text;             // JogFrame: the frame's name; HoldLost: why; NoteWarning
  LimitMode limitMode = LimitMode::Stop;
  NullSpaceObjective nullSpace = NullSpaceObjective::None;
  ObstacleSet cell;  // Cell (text: its source)
  MoveTarget target;
  std::shared_ptr<const Program> program;
  bool singleStep = false;
};
const char* toString(SentCommand::Kind k);

class FakeConsole final : public ConsoleBackend {
 public:
  using Kind = SentCommand::Kind;

  ConsoleState state;  // what snapshot() hands out
  bool busy = false;   // snapshot() finds the state locked (returns false)
  int snapshots = 0;   // snapshot() calls that delivered
  std::vector<SentCommand> sent;

  int count(Kind k) const;
  const SentCommand* last(Kind k) const;  // the latest of that kind, or null
  const SentCommand* latest() const;      // the latest of any kind, or null
  std::string sequence() const;           // the kinds in order, "JogCartesian StopMotion"

  bool snapshot(ConsoleState& out) override;
  void enable(bool on) override;
  void estop() override;
  void acknowledge(std::uint64_t eventId) override;
  void reset() override;
  void permitRecovery(int realJoint) override;
  void setSpeedOverride(double fraction) override;
  void setJogFrame(const ControlFrame& frame, const std::string& name) override;
  void setLimitMode(LimitMode mode) override;
  void setNullSpace(NullSpaceObjective objective, double gain) override;
  void setCell(ObstacleSet cell, const std::string& source) override;
  void setClearance(double inches) override;
  void jogCartesian(const Twist& unitRate) override;
  void jogVirtual(int joint, double unitRate) override;
  void jogReal(int joint, double unitRate) override;
  void stepCartesian(int component, double delta) override;
  void stepVirtual(int joint, double delta) override;
  void stepReal(int joint, double delta) override;
  void moveTo(const MoveTarget& target) override;
  void playProgram(std::shared_ptr<const Program> program, int fromIndex, bool singleStep) override;
  void refreshHold() override;
  void stopMotion() override;
  void holdLost(const std::string& why) override;
  void noteWarning(const std::string& text) override;

 private:
  SentCommand& record(Kind k);
};

}  // namespace vgt::gui::test
