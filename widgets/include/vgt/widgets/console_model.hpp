#pragma once
// The console's whole view of the controller runtime: one snapshot struct that the views read,
// and one command sink that they write to. Views never see the runtime, the controller or the
// backend directly; RuntimeConsole (runtime_console.hpp) implements ConsoleBackend over
// vgt::Runtime, and the views can be tested against any other implementation.
//
// Threading contract: snapshot() must not block (an implementation that runs its loop on
// another thread copies under a try-lock and returns false when the lock is busy); commands
// only enqueue. The UI thread therefore never waits on the runtime or the bus.
//
// Units are the core's (inches, radians); the views convert angles to degrees for people.

#include "vgt/controller/clearance.hpp"
#include "vgt/controller/obstacle_file.hpp"
#include "vgt/controller/settings.hpp"
#include "vgt/frame.hpp"
#include "vgt/runtime/program.hpp"
#include "vgt/runtime/runtime.hpp"
#include "vgt/runtime/runtime_config.hpp"
#include "vgt/types.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace vgt::gui {

// The words the views show for the core's modes and severities ("Moving", "fault").
const char* modeLabel(Mode m);
const char* severityLabel(Severity s);

// Null-space objectives, one at a time from the toolbar; the console turns the chosen one
// into its gain in the controller's NullspaceSettings (which can combine them).
enum class NullSpaceObjective { None, Ones, Limits, Manipulability, Obstacles };
const char* toString(NullSpaceObjective o);

struct ConsoleEvent {
  std::uint64_t id = 0;
  double time = 0.0;  // seconds since the backend started
  Severity severity = Severity::Info;
  EventKind kind = EventKind::ModeChange;  // as the runtime gave it
  std::string text;
  bool acknowledged = false;  // errors (faults) must be acknowledged before a reset
};

// Everything a view may show. Copied once per display frame, so it holds values, not pointers.
struct ConsoleState {
  std::uint64_t sequence = 0;  // increases whenever anything changed
  double time = 0.0;
  std::string manipulator;
  std::string backend = "sim";
  std::string backendState = "disconnected";  // disconnected, connecting, connected, fault
  std::string backendMessage;
  bool connected = false;    // the backend delivered feedback and Phi was computed from it
  std::string connectError;  // why connecting failed (then it will not connect by itself)

  Mode mode = Mode::Disabled;
  bool estopLatched = false;
  std::string faultReason;  // why the console is in Fault, empty otherwise
  std::string stopReason;   // why the last motion stopped, e.g. "L32 min"
  // Recovery of a real joint that stands outside its limits (docs/user-guide.md, "Recovery"):
  // the joint the operator may give the permission for now, and the one recovering; -1: none.
  int recoverableJoint = -1, recoveryJoint = -1;
  std::string recoverableName, recoveryName;

  JointVector phi;  // virtual joints
  JointVector phiMin,
      phiMax;  // range of each virtual joint allowed by the real limits, others held
  JointVector realCommanded, realMeasured, realMin, realMax;

  Pose toolInBase = Pose::Identity();   // {P} in {B} (exact model, from Phi)
  ControlFrame frame;                   // the active {F}
  std::string frameName = "base";       // how the operator named it
  Pose frameInBase = Pose::Identity();  // {F} in {B} now (for Tool it moves with {P})
  double sigmaMin = 0.0;
  double conditionNumber = 0.0;
  double paperDiscrepancy = 0.0;  // |p_paper - p_exact| of {P}, inches
  // The part of the last Cartesian jog that the task cannot follow, as a twist in {P}
  // (for SERS: rotation about x_P). Zero when everything is followed.
  Twist unfollowed = Twist::Zero();
  unsigned taskMask = 0x3F;  // controlled components of {P}'s twist (TaskSelection::mask)

  double speedOverride = 0.25;  // 0.01..1
  LimitMode limitMode = LimitMode::Stop;
  NullSpaceObjective nullSpace = NullSpaceObjective::None;
  double nullSpaceGain = 0.0;

  int programIndex = -1;  // waypoint being played or approached, -1 if none
  LoopStatistics loop;
  // The runtime's deadman timeout: hold-to-run controls refresh well within it.
  double deadmanTimeout = kDefaultDeadmanTimeout;  // s
  std::vector<ConsoleEvent> events;                // the most recent events, oldest first

  // The work cell: its obstacles in {B} with their names, and where it was loaded from
  // (empty: none, or not saved yet).
  ObstacleSet cell;
  std::string cellSource;
  double clearance = kDefaultClearance;  // the hard minimum member-obstacle distance, in
  // The nearest member-obstacle pair now (from the measured configuration; not valid without
  // a cell), and their names for the readout ("module 2 batten L22", "pipe").
  Clearance nearest;
  std::string nearestMember, nearestObstacle;

  // Control authority, with a runtime in another process (remote/remote_console.hpp): whether
  // this console holds control (an in-process runtime: always), who does ("" nobody), and
  // whether the holder accepts jogs from ROS 2 nodes.
  bool shared = false;  // the runtime is another process's, shared with other consoles
  bool inControl = true;
  std::string controlHolder;
  bool externalInput = false;
};

// What the views may ask for. Every call returns at once; effects show in later snapshots.
// Hold-to-run commands (jogs, go-to, play) expire unless refreshed within the deadman timeout
// (ConsoleState::deadmanTimeout): a view refreshes them while its button or key is held and simply
// stops refreshing on release, so a lost release event or a frozen UI still stops the motion.
class ConsoleCommands {
 public:
  virtual ~ConsoleCommands() = default;

  virtual void enable(bool on) = 0;
  virtual void estop() = 0;
  virtual void acknowledge(std::uint64_t eventId) = 0;  // 0: all
  virtual void reset() = 0;
  // The recovery permission for a real joint measured outside its limits (a deliberate
  // override: the view asks the operator to confirm first). Refusals come back as events.
  virtual void permitRecovery(int realJoint) = 0;

  virtual void setSpeedOverride(double fraction) = 0;
  // `name` is what the views call the frame ("base", "tool", "user1").
  virtual void setJogFrame(const ControlFrame& frame, const std::string& name) = 0;
  virtual void setLimitMode(LimitMode mode) = 0;
  virtual void setNullSpace(NullSpaceObjective objective, double gain) = 0;
  // The work cell the controller avoids and the clearance it keeps to it; both take effect
  // from the next control cycle. `source` is the file it came from (for the views), or empty.
  // A cell the controller refuses (more than kMaxObstacles) keeps the old one, with an event
  // saying why.
  virtual void setCell(ObstacleSet cell, const std::string& source) = 0;
  virtual void setClearance(double inches) = 0;

  // Continuous jogs, unitless in [-1, 1] per component, scaled by the maximum rates and the
  // override. Cartesian: (vx, vy, vz, wx, wy, wz) in {F}.
  virtual void jogCartesian(const Twist& unitRate) = 0;
  virtual void jogVirtual(int joint, double unitRate) = 0;
  virtual void jogReal(int joint, double unitRate) = 0;
  // Incremental jogs: move by `delta` (inches or radians) and stop. Still hold-to-run.
  virtual void stepCartesian(int component, double delta) = 0;
  virtual void stepVirtual(int joint, double delta) = 0;
  virtual void stepReal(int joint, double delta) = 0;
  // Position control to a target (a waypoint's, see vgt::Program::target), and programs, in
  // the one program format of the core (vgt/runtime/program.hpp).
  virtual void moveTo(const MoveTarget& target) = 0;
  virtual void playProgram(std::shared_ptr<const Program> program, int fromIndex,
                           bool singleStep) = 0;
  // Re-arm the active hold-to-run command (the deadman is still held).
  virtual void refreshHold() = 0;
  // Stop any motion now (release of a hold-to-run control).
  virtual void stopMotion() = 0;
  // Stop any motion now because the input that held it stopped being live (the window lost
  // the focus, the button was hidden; HoldGuard). `why` is for the operator: it goes to the
  // event log and becomes the stop reason.
  virtual void holdLost(const std::string& why) = 0;
  // A problem a view met that the operator should find in the event log too (a cell file
  // that cannot be read): a warning event, nothing else changes.
  virtual void noteWarning(const std::string& text) = 0;

  // Control authority over a runtime that several consoles share (remote/remote_console.hpp):
  // ask for control, give it up, accept jogs from ROS 2 nodes (TwistStamped). A runtime in
  // this process is this console's alone, so they do nothing there.
  virtual void takeControl() {}
  virtual void releaseControl() {}
  virtual void setExternalInput(bool /*on*/) {}
};

class ConsoleBackend : public ConsoleCommands {
 public:
  // Copy the latest state without waiting; false if none is available right now.
  virtual bool snapshot(ConsoleState& out) = 0;
};

}  // namespace vgt::gui
