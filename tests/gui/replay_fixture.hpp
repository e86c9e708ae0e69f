#pragma once
// A recorded session for the replay's tests, without a recording file: the real runtime
// (vgt::Runtime, the resolved-rate controller, the simulated backend) run in virtual time
// through RuntimeConsole, with every cycle's RuntimeSnapshot and every event kept, and what
// the live console showed at each cycle kept beside them for comparison.

#include "gui_test_support.hpp"

#include "vgt/widgets/replay_source.hpp"
#include "vgt/widgets/runtime_console.hpp"

#include <memory>
#include <string>
#include <vector>

namespace vgt::gui::test {

// Serves kept cycles as a recording does: the last cycle at or before a time.
class KeptRecording final : public ReplaySource {
 public:
  std::string file = "/tmp/vgt-replay-test.mcap";
  double controlPeriod = 0.004;
  std::vector<RuntimeSnapshot> cycles;
  std::vector<Event> log;
  std::vector<RecordedCommand> orders;
  mutable int reads = 0;  // stateAt() calls

  std::string name() const override { return file; }
  std::string backend() const override { return "sim"; }
  double startTime() const override { return cycles.empty() ? 0.0 : cycles.front().time; }
  double endTime() const override { return cycles.empty() ? 0.0 : cycles.back().time; }
  double period() const override { return controlPeriod; }
  Result<RuntimeSnapshot> stateAt(double time) const override;
  LoopStatistics loopAt(double time) const override;
  const std::vector<Event>& events() const override { return log; }
  const std::vector<RecordedCommand>& commands() const override { return orders; }
};

struct RecordedRun {
  KeptRecording recording;
  std::vector<ConsoleState> live;  // RuntimeConsole::snapshot() after each kept cycle
  double faultTime = -1.0;         // the drive fault's event
  std::size_t eventsBefore = 0;    // the live console's events before the recording started
};

// Enable, set the limit mode (sns), the null space (ones, 0.5), a user frame "user1" at {B}
// and a clearance of 3 in, jog {P} up for `jogSeconds`, inject a drive fault into L22, then
// `afterSeconds` more, all on the SERS. With `mcapPath`, the runtime's session recorder also
// records the run into that file (Runtime::startRecording, 16 KiB chunks) and ends it.
RecordedRun recordRun(double jogSeconds = 0.6, double afterSeconds = 0.3,
                      const std::string& mcapPath = {});

}  // namespace vgt::gui::test
