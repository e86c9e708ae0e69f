#pragma once
// The console's ConsoleBackend: vgt::Runtime with the resolved-rate controller
// (ResolvedRateLaw) and a backend created by name from the backend registry ("sim", or "can"
// once vgt::can::registerCanBackend() has run).
//
// It adds to the runtime only what the console needs: event ids and the operator's
// acknowledgement of faults (a reset is refused until every fault is acknowledged), the jog
// frame as a console setting, unit jog rates scaled to the runtime's units, the limit mode,
// null space and obstacles as controller settings, and the readouts the runtime does not
// compute (the allowed virtual ranges, the paper-versus-exact distance).
//
// Threading: every call comes from the UI thread and returns at once. Commands are posted
// into the runtime's mailbox; snapshot() reads its triple buffer and event ring, which the
// loop never waits for. Connecting (which for a bus backend creates the device on the bus
// thread) runs on a thread of its own, so that not even the start-up waits on the bus.
//
// Two ways to run: threaded (the console; the runtime's loop thread at its period), or in
// virtual time (tests, screenshots): nothing moves until advance() steps the loop, and the
// simulated backend's servos follow the same virtual clock, so a run is repeatable.

#include "vgt/controller/settings.hpp"
#include "vgt/manipulator.hpp"
#include "vgt/runtime/backend_registry.hpp"
#include "vgt/runtime/runtime.hpp"
#include "vgt/widgets/console_model.hpp"

#include <memory>
#include <string>

namespace vgt {
class ResolvedRateLaw;
}

namespace vgt::gui {

// The range of each virtual joint that the real limits allow with the other joints held, for
// the readouts (element by element: module IK is local to its element).
void allowedVirtualRanges(const Manipulator& m, const JointVector& phi, JointVector& phiMin,
                          JointVector& phiMax);

class RuntimeConsole final : public ConsoleBackend {
 public:
  struct Options {
    std::string backend = "sim";    // a name in the backend registry
    BackendOptions backendOptions;  // the description and the backend's own parameters
    bool virtualTime = false;       // tests: nothing runs until advance()
    RuntimeConfig runtime;          // period, deadman, fault thresholds
    // The controller's settings; the console's limit mode, null space and obstacles replace
    // their parts (the console starts at stop and no null-space motion, as the toolbar shows).
    ControllerSettings controller;
    double maxLinear = 6.5;        // in/s at unit rate and 100 % (the paper's Fig. 9 jog)
    double maxAngular = 0.1;       // rad/s
    double maxJointAngular = 0.1;  // rad/s, virtual or real revolute joints
    double maxJointLinear = 1.0;   // in/s, battens and extensions
  };

  // Fails, with the reason, when the backend cannot be created: an unknown name, a bad
  // hardware section of the description.
  static Result<std::unique_ptr<RuntimeConsole>> create(
      std::shared_ptr<const Manipulator> manipulator, Options options);
  ~RuntimeConsole() override;
  RuntimeConsole(const RuntimeConsole&) = delete;
  RuntimeConsole& operator=(const RuntimeConsole&) = delete;

  // Start connecting. Returns at once (in virtual time the backend's connect() has run when
  // it returns); the outcome shows in snapshots: `connected`, or `connectError` with why.
  void connect();
  // Virtual time only: run the loop for `seconds` (rounded to whole periods).
  void advance(double seconds);

  // For tests and diagnostics (fault injection into the simulated backend, statistics).
  Runtime& runtime();
  Backend& backend();
  ResolvedRateLaw& law();
  const Options& options() const;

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
  // An information line in the event log (where the session's recording goes).
  void noteInfo(const std::string& text);

 private:
  struct Impl;
  explicit RuntimeConsole(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> d_;
};

}  // namespace vgt::gui
