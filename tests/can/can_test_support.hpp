#pragma once
// Shared helpers for the CAN tests: a private virtualcan bus per test process, a manipulator
// with its CAN configuration, and a stand-in for the runtime's control loop.

#include "vgt/can/can_backend.hpp"
#include "vgt/can/can_config.hpp"
#include "vgt/can/drive_emulator.hpp"
#include "vgt/config.hpp"

#include <QProcess>
#include <QStringList>

#include <chrono>
#include <functional>
#include <memory>
#include <string>

namespace vgt::can::test {

// "tcp://127.0.0.1:PORT/can0" on a port that was free when this process first asked. The
// virtualcan server (one per process, in the plugin) is started on a thread that lives as long
// as the process, so that it survives the backends and emulators of each test.
const std::string& privateBus();
int privateBusPort();
// A port that is free now (for a bus hosted by another process).
int freePort();
// Under a sanitizer every frame costs several times as long (ThreadSanitizer more than
// AddressSanitizer): latency bounds and waits (not the safety assertions) widen by this factor.
#if defined(VGT_TSAN_BUILD)
inline constexpr double kTimingSlack = 3.0;
#elif defined(VGT_ASAN_BUILD)
inline constexpr double kTimingSlack = 2.0;
#else
inline constexpr double kTimingSlack = 1.0;
#endif
// SCHED_FIFO priority of the tests' bus threads (0: normal scheduling).
int testRealtimePriority();
// The rig's feedback_missing_cycles (see makeRig for why it is not the default 3).
extern const int kTestFeedbackMissingCycles;
// The feedback_missing_cycles of the tests against the vgt-drive-sim program (and vgt-sim
// through it): every frame crosses two processes and loopback TCP, and the drives' replies once
// missed 20 ms (5 cycles) in CI while the master's own SYNC never slipped (longest gap 4.6 ms).
// Those tests are about the programs; a silence of 25 cycles (100 ms) still faults, but only
// on a real loss. The master's reaction times are checked in-process (test_can_faults.cpp).
inline constexpr int kCrossProcessFeedbackMissingCycles = 25;

struct Rig {
  std::unique_ptr<Manipulator> manipulator;
  CanConfig config;
  std::unique_ptr<DriveEmulator> drives;
  std::unique_ptr<CanBackend> backend;
};
// sers-6dof on the default CAN configuration, on the private bus; `tweak` may change the
// configuration before anything starts. Fails the current test (gtest) on error.
bool makeRig(Rig& rig, const std::function<void(CanConfig&)>& tweak = {}, bool connect = true);
// The same on a built-in description of choice, with the drives powered up at `start` (the
// description's start pose if empty).
bool makeRigOf(Rig& rig, const std::string& manipulator,
               const std::function<void(CanConfig&)>& tweak, bool connect,
               const JointVector& start = JointVector());

using Clock = std::chrono::steady_clock;

// Plays the runtime: reads, computes and writes a command once per period on this thread.
struct LoopResult {
  bool faulted = false;
  BackendStatus status;         // at the end (or at the fault)
  Clock::time_point faultSeen;  // when the loop first saw the fault
  JointVector lastMeasured, lastCommand;
  int cycles = 0;
};
// command(t, measured) returns the command; the loop stops at a fault if stopAtFault.
// CanBackend::waitReady, with the reason it is not Ready in `why` (empty when it is).
bool becomesReady(CanBackend& b, int timeoutMs, std::string& why);

LoopResult runLoop(CanBackend& b, double seconds, double periodS,
                   const std::function<JointVector(double t, const JointVector& measured)>& command,
                   bool stopAtFault = true);

double ms(Clock::duration d);

// Reads `b` every millisecond until it reports a fault, at most limitMs * kTimingSlack; false
// if none came. `status` holds the last status read.
bool waitForFault(CanBackend& b, BackendStatus& status, double limitMs);

// A program run by a test (vgt-drive-sim, vgt-sim) that cannot outlive it: killed by the
// destructor when the test ends or fails, and by the kernel (PR_SET_PDEATHSIG) if the test
// process itself dies or ctest kills it on a timeout.
struct ChildProgram {
  QProcess process;
  std::string output;  // stdout and stderr, merged, as read so far

  ChildProgram();
  ~ChildProgram();
  ChildProgram(const ChildProgram&) = delete;
  ChildProgram& operator=(const ChildProgram&) = delete;
  bool start(const QString& program, const QStringList& args);
  // Reads output until `text` appears (true), the program ends or the time is up (false).
  bool waitForOutput(const std::string& text, double seconds);
  // Reads whatever it prints for `seconds`.
  void readFor(double seconds);
  void kill();
};

// vgt-drive-sim hosting a virtualcan bus of its own (a free port), ready for a master.
struct DriveSim : ChildProgram {
  std::string interface;
  bool start(const std::string& config, QStringList extra = {});
};

}  // namespace vgt::can::test
