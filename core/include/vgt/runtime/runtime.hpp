#pragma once
// The controller runtime: the fixed-period control loop between the operator console and a
// Backend. It orchestrates its components, each in a file of its own: the modes and their
// transition table (mode_machine.hpp), the safety supervisor (safety_supervisor.hpp), the
// program player (program_player.hpp), the loop statistics (loop_statistics.hpp) and the session
// recorder (recording/session_recorder.hpp); it keeps the deadman, the mailbox, the
// fault reactions and the event log. See docs/runtime.md.
//
// Threads. The loop runs either on its own thread (start(): absolute-time sleeps at the
// period, never waiting on anyone) or, for tests, in virtual time (step(): the caller advances
// a VirtualClock one period and runs one cycle, through the very same cycle()). Every public
// command may be called from any thread; commands are posted into a mailbox that the loop
// picks up with try_lock, so the loop never blocks on a caller. Outputs go the other way
// without locks held by the loop: a triple-buffered snapshot and a single-producer event ring.
// The loop does not allocate: fixed-capacity Eigen storage, fixed-size event text.
//
// Safety. Every check on what comes in (operator input, measurements, backend state, timing)
// and on what goes out lives in the SafetySupervisor; its send() is the only path to
// Backend::writeCommand. See docs/safety.md.

#include "vgt/hardware/backend.hpp"
#include "vgt/manipulator.hpp"
#include "vgt/result.hpp"
#include "vgt/runtime/clock.hpp"
#include "vgt/runtime/control_law.hpp"
#include "vgt/runtime/lockfree.hpp"
#include "vgt/runtime/loop_statistics.hpp"
#include "vgt/runtime/mode_machine.hpp"
#include "vgt/runtime/program.hpp"
#include "vgt/runtime/program_player.hpp"
#include "vgt/runtime/runtime_config.hpp"
#include "vgt/runtime/safety_supervisor.hpp"

#include <array>
#include <atomic>
#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

namespace vgt {

class SessionRecorder;  // vgt/recording/session_recorder.hpp
struct RecordingOptions;
struct CycleRecord;
struct CommandRecord;

// Mode and its transitions: runtime/mode_machine.hpp. FaultKind: runtime/safety_supervisor.hpp.

enum class Severity : std::uint8_t { Info, Warning, Error };
enum class EventKind : std::uint8_t {
  ModeChange,
  LimitReached,
  Singularity,
  Fault,
  Deadman,
  Program,
  Connection,
  Refused,
  Recording  // the session recorder fell behind or failed (session_recorder.hpp)
};
std::string_view toString(Severity s);
std::string_view toString(EventKind k);

struct Event {
  double time = 0.0;  // s, the runtime's clock
  std::uint64_t cycle = 0;
  Severity severity = Severity::Info;
  EventKind kind = EventKind::ModeChange;
  char text[160] = {};
  std::string_view message() const { return text; }
};

// LoopStatistics: runtime/loop_statistics.hpp. RuntimeConfig: runtime/runtime_config.hpp.

struct RuntimeSnapshot {
  std::uint64_t cycle = 0;
  double time = 0.0;
  Mode mode = Mode::Disabled;
  FaultKind fault = FaultKind::None;
  char faultText[160] = {};
  bool estop = false;
  bool connected = false;  // feedback arrived and Phi was computed from it
  BackendState backendState = BackendState::Disconnected;
  bool paused = false;  // a move or program is paused by the deadman
  bool jogActive = false;
  JointVector phi;            // virtual joints
  JointVector realCommanded;  // last command sent
  JointVector realMeasured;
  Pose pose = Pose::Identity();  // {P} in {B}, from Phi
  double sigmaMin = 0.0, conditionNumber = 0.0;
  bool singular = false;
  int limitJoint = -1;  // real joint holding the motion at its limit, or -1
  bool limitAtMax = false;
  Twist unfollowable = Twist::Zero();
  // The work cell's nearest member-obstacle pair at the last command the final check passed
  // (ClearanceGuard::nearest): the distance, in (infinity without a cell), and the member
  // (Manipulator::geometry's order) and obstacle (the cell's order), or -1.
  double clearance = std::numeric_limits<double>::infinity();
  int clearanceMember = -1, clearanceObstacle = -1;
  // The pair at the clearance that bound this cycle's step (StepStatus::member, obstacle), or -1.
  int bindingMember = -1, bindingObstacle = -1;
  double speedOverride = 1.0;
  int recoveryJoint = -1;  // real joint with the recovery permission, or -1
  // A real joint permitRecovery() would accept now (Fault or Disabled, no recovery yet, its
  // latest reading outside its limits within the recovery margin), or -1.
  int recoverableJoint = -1;
  int programIndex = -1;  // waypoint being played, or -1
  int programSize = 0;
  bool dwelling = false;
  std::uint64_t overruns = 0;
};

class Runtime {
 public:
  Runtime(const Manipulator& manipulator, Backend& backend, ControlLaw& law, const Clock& clock,
          RuntimeConfig config = {});
  ~Runtime();
  Runtime(const Runtime&) = delete;
  Runtime& operator=(const Runtime&) = delete;

  // Before start() or the first step(): connect the backend. The loop then waits for the
  // first feedback (up to connectTimeout), computes Phi by module FK and goes to Disabled.
  Result<> connect();
  // Threaded mode. Needs a clock that follows steady time (not a VirtualClock).
  Result<> start();
  void stop();
  bool running() const { return thread_.joinable(); }
  // Virtual-time mode: advance the VirtualClock by one period and run one cycle, `cycles` times.
  // (With any other clock it runs the cycles back to back; ignored while the thread runs.)
  void step(int cycles = 1);

  // ---- commands, from any thread ----
  // Enable waits (up to connectTimeout) for the backend to be Ready and a fresh, valid
  // measurement; the first command is that measured position.
  void enable();
  void disable();
  // The work cell for the final check of every command (docs/safety.md): from the next
  // cycle, no command brings a truss member closer than `clearance` (in) to an obstacle of
  // `cell` unless it moves that member away; a refused command holds with a CommandRefused
  // fault naming the member and the obstacle. An empty cell switches the check off. The
  // check is built here, on the caller's thread; the loop only swaps it in.
  void setCell(const ObstacleSet& cell, double clearance);
  // Holds at once (next cycle); latches until a resetFault() handled in a later cycle than
  // the one that latched it. Never queued: it cannot be lost to a full mailbox.
  void emergencyStop();
  void resetFault();  // clears a fault or E-stop; the mode becomes Disabled
  // Jogs: each call also refreshes the deadman; the GUI repeats it while the button is held.
  void jogCartesian(const Twist& rate, const ControlFrame& frame);
  void jogVirtual(int joint, double rate);
  void jogReal(int joint, double rate);
  // Hold-to-run: refresh the deadman of the present motion (jog, move or program).
  void deadman();
  void stopMotion();  // ends a jog, move or program; stays Enabled (never lost to a full mailbox)
  void moveTo(const MoveTarget& target);
  void playProgram(std::shared_ptr<const Program> program, std::size_t first = 0,
                   bool singleStep = false);
  // Clamped to [kMinSpeedOverride, kMaxSpeedOverride]; NaN is refused.
  void setSpeedOverride(double fraction);
  // The recovery permission for real joint `joint`, measured outside its limits (after a
  // mechanical intervention, or a drive that drifted out): accepted only in Fault or
  // Disabled, for a joint whose latest reading lies outside [min, max] by no more than the
  // recovery margin, and only if the backend grants it too; otherwise a Refused event says
  // why. While it holds, that joint's reading may lie outside its limits, only a jogReal() of
  // that joint toward its range moves anything (its commands may lie outside the limits, each
  // no further out than the one before), and every other motion is refused. It ends by
  // itself once the joint is measured (and commanded) inside its limits. docs/runtime.md.
  void permitRecovery(int joint);
  // Jogs, moves and overrides outside their range (SafetySupervisor::checkJog/checkMoveTarget)
  // are not posted: they are refused with a Refused event naming the reason, and a refused
  // jog or move does not refresh the deadman.

  // The session recording (docs/recording.md): every cycle's state, every event and every
  // operator command into an MCAP file, by a writer thread; the loop never waits for it.
  // Returns the first file's path; fails, naming the file and the reason, if it cannot be
  // created (a recording is never written over an existing file).
  Result<std::string> startRecording(const RecordingOptions& options);
  Result<> startRecording(const std::string& mcapPath);  // one file at mcapPath, defaults else
  // Ends the file (its summary and index). Fails with the reason if the recording had stopped
  // early (a write error, a writer behind the loop: each was also a Warning event).
  Result<> stopRecording();
  bool recording() const;
  std::vector<std::string> recordingFiles() const;  // every part of the recording so far
  // A console-side command the runtime does not see (acknowledge, limit mode, null space, jog
  // frame, clearance, ...), recorded with the operator's commands: `fields` a JSON object, or
  // empty. From any thread but the loop's; it may take a lock.
  void noteOperator(const std::string& kind, const std::string& fields = {});

  // ---- outputs, from any thread ----
  RuntimeSnapshot snapshot() const;
  void snapshot(RuntimeSnapshot& out) const;
  // Append the events since the last poll; returns how many.
  std::size_t pollEvents(std::vector<Event>& out);
  LoopStatistics statistics() const;

  const RuntimeConfig& config() const { return config_; }
  const Manipulator& manipulator() const { return manipulator_; }
  const char* lawName() const { return law_.name(); }

 private:
  // Refused: an input the caller's thread refused, reported as an event by the loop (the
  // event ring has one producer, the loop).
  enum class RequestType : std::uint8_t {
    Enable,
    Disable,
    Reset,
    Stop,
    MoveTo,
    Play,
    Refused,
    Recover
  };
  struct Request {
    RequestType type = RequestType::Stop;
    MoveTarget target;
    std::shared_ptr<const Program> program;
    std::size_t first = 0;
    bool singleStep = false;
    char text[120] = {};
    int joint = -1;  // Recover
  };
  static constexpr std::size_t kRequests = 16;

  // The caller's side (runtime_api.cpp).
  void post(Request r);
  void postJog(const ControlCommand& jog);
  void refuse(const char* text);
  // The loop (runtime.cpp), in the order of cycle()'s steps.
  void threadMain();
  void cycle();
  bool readFeedback();                                     // 1: whether a sample arrived
  void latchEStop();                                       // 2
  bool checkSample(bool got);                              // 3: whether a new, valid sample arrived
  void intake();                                           // 4
  void advanceConnection(bool fresh, std::int64_t nowNs);  // 5
  void detectFaults();                                     // 6
  // 7 (runtime_requests.cpp).
  void handle(Request& r);
  void handleReset();
  void finishEnable(bool fresh, std::int64_t nowNs);
  void arbitrateJog(bool held);  // 8
  void planCommand(bool held);
  void runLaw();  // 9
  void reportStep();
  void publish(std::int64_t nowNs);  // 10
  void recordCycle(std::int64_t nowNs, std::int64_t workNs);
  void recordCommand(CommandRecord& c);
  void recordRequest(const Request& r);
  void recordJog(const ControlCommand& jog);
  void watchRecording(std::int64_t nowNs);
  // Mode changes, all through the transition table.
  Transition check(ModeEvent e);  // the table's answer; a refusal is reported
  bool apply(ModeEvent e);        // check(), and the change if it is a Go
  void setMode(Mode m);
  void enterFault(FaultKind kind, const char* text);
  void finishMotion(const char* why);
  void beginWaypoint();
  bool resync(const char* why);
  void sendCommand();
  void event(Severity s, EventKind k, const char* fmt, ...) __attribute__((format(printf, 4, 5)));
  void retire(std::shared_ptr<const Program> p);
  // Recovery (runtime_recovery.cpp).
  void handleRecover(int joint);
  double latestReading(int joint) const;  // NaN if none
  int recoverableJoint() const;
  bool recoveryRefuses(const ControlCommand* jog);  // nullptr: a move or program
  bool stepRecoveryJog();
  void checkRecoveryDone(bool fresh);

  const Manipulator& manipulator_;
  Backend& backend_;
  ControlLaw& law_;
  const Clock& clock_;
  VirtualClock* virtualClock_ = nullptr;
  RuntimeConfig config_;
  std::int64_t periodNs_;

  // ---- shared with callers ----
  std::mutex inMutex_;
  std::unique_ptr<ClearanceGuard> cellMailbox_;  // setCell's guard, or the one it replaced
  bool cellPending_ = false;
  std::array<Request, kRequests> requests_{};
  std::size_t requestCount_ = 0;
  ControlCommand jogMailbox_;
  std::uint64_t jogSerial_ = 0;
  std::array<std::shared_ptr<const Program>, kRequests + 1> retired_{};
  std::atomic<std::uint64_t> estopPresses_{0};  // emergencyStop() calls, ever
  std::uint64_t droppedRequests_ = 0;           // under inMutex_
  std::atomic<std::int64_t> deadmanNs_{INT64_MIN / 2};
  std::atomic<double> speedOverride_{1.0};
  std::atomic<bool> stopThread_{false};
  std::thread thread_;

  mutable std::mutex readMutex_;  // serializes readers of the snapshot (never the loop)
  mutable TripleBuffer<RuntimeSnapshot> snapshots_;
  std::mutex eventReadMutex_;
  SpscRing<Event, 512> events_;
  LoopMonitor loop_;
  SafetySupervisor supervisor_;
  std::unique_ptr<SessionRecorder> recorder_;

  // ---- the loop's own ----
  std::array<Request, kRequests> pending_{};
  std::size_t pendingCount_ = 0;
  std::array<std::shared_ptr<const Program>, kRequests + 1> retiredLocal_{};
  std::uint64_t jogSeen_ = 0;
  ControlCommand jog_, command_;
  bool jogFresh_ = false, jogRefusedReported_ = false;
  Mode mode_ = Mode::Disabled;
  FaultKind fault_ = FaultKind::None;
  char faultText_[160] = {};
  char sampleRefused_[160] = {};  // why this cycle's sample was refused, or empty
  bool estopLatched_ = false;
  std::uint64_t estopSeen_ = 0, estopCycle_ = 0, droppedSeen_ = 0;
  bool enablePending_ = false;
  std::int64_t enableSinceNs_ = 0;
  bool connected_ = false, connecting_ = false, commandsActive_ = false, synced_ = false;
  std::int64_t connectNs_ = 0;
  std::uint64_t cycle_ = 0, lastSequence_ = 0;
  JointVector phi_, realCmd_, measured_, reading_, syncReal_;  // measured_: the last valid sample
  BackendStatus status_;
  bool haveFeedback_ = false;
  bool haveReading_ = false;              // reading_ holds a sample of the right size
  bool recoveryRefusedReported_ = false;  // this press was already told "recovery: only ..."
  ControlResult result_;
  int limitJoint_ = -1;
  bool limitAtMax_ = false, singular_ = false;
  ProgramPlayer player_;  // moves and programs
  // The recording's, loop-side: the claimed cycle slot, the last jog and override recorded,
  // what was reported of the present recording.
  CycleRecord* recordSlot_ = nullptr;
  std::int64_t lastCycleNs_ = -1;
  ControlCommand recordedJog_;
  double recordedOverride_ = 1.0;
  std::uint32_t recordingSeen_ = 0;
  std::uint64_t dropsReported_ = 0;
  std::int64_t firstDropNs_ = 0;
  bool recordingFailureReported_ = false;
};

}  // namespace vgt
