#pragma once
// The ConsoleBackend over the controller runtime of issue 4 (vgt::Runtime with its simulated
// backend and a ControlLaw). Built only with -DVGT_CONSOLE_USE_RUNTIME=ON, once the runtime is
// on the branch (widgets/CMakeLists.txt); until then the console uses SimConsole.
//
// It adds to the runtime what only the console needs: event ids and the operator's
// acknowledgement of faults (a reset is refused until every fault is acknowledged), the jog
// frame as a console setting, unit jog rates scaled to the runtime's units, and the readouts
// the runtime does not compute (the allowed virtual ranges, the paper-versus-exact distance).
// snapshot() reads the runtime's triple buffer and event ring: it never waits on the loop.

#include "vgt/manipulator.hpp"
#include "vgt/widgets/console_model.hpp"

#include <memory>

namespace vgt {
class Runtime;
class SimBackend;
class ControlLaw;
class Clock;
class VirtualClock;
}  // namespace vgt

namespace vgt::gui {

class RuntimeConsole final : public ConsoleBackend {
 public:
  struct Options {
    bool virtualTime = false;  // tests: nothing runs until advance()
    double maxLinear = 6.5;    // in/s at unit rate (before the override)
    double maxAngular = 0.1;   // rad/s
    double maxJointAngular = 0.1;
    double maxJointLinear = 1.0;
  };
  RuntimeConsole(std::shared_ptr<const Manipulator> manipulator, Options options);
  ~RuntimeConsole() override;

  bool connect(std::string* error);  // connect the backend; start the loop thread unless virtual time
  void advance(double seconds);      // virtual time only
  Runtime& runtime() { return *runtime_; }

  bool snapshot(ConsoleState& out) override;
  void enable(bool on) override;
  void estop() override;
  void acknowledge(std::uint64_t eventId) override;
  void reset() override;
  void setSpeedOverride(double fraction) override;
  void setJogFrame(const JogFrame& frame) override;
  void setLimitMode(LimitMode mode) override;
  void setNullSpace(NullSpaceObjective objective, double gain) override;
  void setObstacles(std::vector<Obstacle> obstacles) override;
  void jogCartesian(const Twist& unitRate) override;
  void jogVirtual(int joint, double unitRate) override;
  void jogReal(int joint, double unitRate) override;
  void stepCartesian(int component, double delta) override;
  void stepVirtual(int joint, double delta) override;
  void stepReal(int joint, double delta) override;
  void moveTo(const MotionTarget& target) override;
  void playProgram(const std::vector<ProgramStep>& steps, int fromIndex, bool singleStep) override;
  void refreshHold() override;
  void stopMotion() override;

 private:
  void settingsChanged();
  struct Impl;
  std::unique_ptr<Impl> d_;
  Runtime* runtime_ = nullptr;
};

}  // namespace vgt::gui
