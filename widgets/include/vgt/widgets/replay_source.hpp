#pragma once
// What a replay reads from a recorded session: its span, its control period, the runtime's
// state at a time, the loop statistics and the events. A vgt::SessionRecording (an MCAP file,
// recording_replay_source.hpp) is the console's source; tests serve their own.

#include "vgt/recording/session_recording.hpp"
#include "vgt/result.hpp"
#include "vgt/runtime/loop_statistics.hpp"
#include "vgt/runtime/runtime.hpp"

#include <string>
#include <vector>

namespace vgt::gui {

class ReplaySource {
 public:
  virtual ~ReplaySource() = default;
  virtual std::string name() const = 0;     // the file, for the window's title and messages
  virtual std::string backend() const = 0;  // the backend the session ran on ("sim", "can")
  // The file was cut before its end (a power loss): what it holds up to its last complete
  // chunk replays.
  virtual bool truncated() const { return false; }
  virtual double startTime() const = 0;  // s, the runtime's clock
  virtual double endTime() const = 0;
  virtual double period() const = 0;  // the control period, s
  // The state of the last cycle at or before `time` (the first for an earlier time).
  virtual Result<RuntimeSnapshot> stateAt(double time) const = 0;
  virtual LoopStatistics loopAt(double time) const = 0;
  // Every event and fault, and every operator command, in time order.
  virtual const std::vector<Event>& events() const = 0;
  virtual const std::vector<RecordedCommand>& commands() const = 0;
};

}  // namespace vgt::gui
