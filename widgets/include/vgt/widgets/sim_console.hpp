#pragma once
// A self-contained ConsoleBackend that drives the core kinematics directly: a plain damped
// pseudoinverse on the virtual chain, module IK to the real joints, a first-order servo lag for
// the "measured" lengths, deadman expiry, E-stop latch, limit stop/scale, joint-space moves and
// programs. It stands in for the controller (issue 3) and the runtime (issue 4) until those are
// merged, so that the console runs and its tests exercise every view. It is deliberately
// simple: SNS is treated as scale, and only the `ones`, `limits` and `manipulability`
// null-space objectives are implemented (see the report / docs/user-guide.md).
//
// Two ways to run it:
//  - virtual time (tests, screenshots): nothing runs until advance() is called, on the caller's
//    thread; fully deterministic;
//  - threaded (the console): start() runs the loop on its own thread at the nominal period.
// In both, commands are queued and executed at the start of the next cycle, and snapshot()
// never waits (try-lock).

#include "vgt/manipulator.hpp"
#include "vgt/widgets/console_model.hpp"

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>

namespace vgt::gui {

// The range of each virtual joint that the real limits allow with the other joints held, for
// the readouts (element by element: module IK is local to its element).
void allowedVirtualRanges(const Manipulator& m, const JointVector& phi, JointVector& phiMin, JointVector& phiMax);

class SimConsole final : public ConsoleBackend {
 public:
  struct Options {
    double period = 0.004;  // s (250 Hz)
    VirtualModel model = VirtualModel::Exact;  // the chain the rate loop uses
    bool damping = true;          // false: undamped pseudoinverse (the paper's setting)
    bool driftCorrection = true;  // false: pure rate integration (the paper's setting)
    double maxLinear = 6.5;       // in/s at unit rate and 100 % (the Fig. 9 jog speed)
    double maxAngular = 0.1;      // rad/s
    double maxJointAngular = 0.1;  // rad/s, virtual or real revolute joints
    double maxJointLinear = 1.0;   // in/s, batten lengths and extensions
    double servoLag = 0.03;        // s, first-order lag of the measured lengths
    double quantum = 1e-4;         // in or rad, encoder quantization of the measured lengths
  };

  SimConsole(std::shared_ptr<const Manipulator> manipulator, Options options);
  explicit SimConsole(std::shared_ptr<const Manipulator> manipulator) : SimConsole(std::move(manipulator), Options{}) {}
  ~SimConsole() override;
  SimConsole(const SimConsole&) = delete;
  SimConsole& operator=(const SimConsole&) = delete;

  const Manipulator& manipulator() const { return *manip_; }
  std::shared_ptr<const Manipulator> manipulatorPtr() const { return manip_; }

  // Threaded mode: run the loop on its own thread until stop() or destruction.
  void start();
  void stop();
  bool threaded() const { return thread_.joinable(); }
  // Virtual time: run as many cycles as fit into `seconds` on this thread.
  void advance(double seconds);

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

  // Start from these real joints (module FK gives Phi); default: the description's start.
  bool setStartReal(const JointVector& real, std::string* error);

 private:
  struct Loop;  // everything the loop thread owns
  void post(std::function<void(Loop&)> command);
  void cycle();
  void run();

  std::shared_ptr<const Manipulator> manip_;
  Options options_;
  std::unique_ptr<Loop> loop_;

  std::mutex commandMutex_;
  std::vector<std::function<void(Loop&)>> commands_;

  std::mutex snapshotMutex_;
  ConsoleState published_;

  std::thread thread_;
  std::atomic<bool> running_{false};
};

}  // namespace vgt::gui
