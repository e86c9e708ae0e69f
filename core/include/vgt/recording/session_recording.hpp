#pragma once
// A recorded session, read back: what the runtime's session recorder (session_recorder.hpp)
// wrote into an MCAP file (docs/recording.md lists its channels, schemas and attachments).
// The replay in the console and `vgt-sim export` read recordings only through this type.
//
// Opening reads the summary, the attachments (the manipulator description, the cell, the
// settings), the events and the operator's commands; the per-cycle state is read on demand
// through the chunk indexes, so opening a one-hour file is fast. A truncated file (a power
// loss) opens with everything up to its last complete chunk, and says so.

#include "vgt/recording/mcap.hpp"
#include "vgt/result.hpp"
#include "vgt/runtime/loop_statistics.hpp"
#include "vgt/runtime/runtime.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace vgt {

// The channels' topics (docs/recording.md).
namespace topics {
inline constexpr const char* kJoints = "/vgt/joints";  // per cycle: Phi, L commanded, L measured
inline constexpr const char* kPose = "/vgt/pose";      // per cycle: {P} in {B}
inline constexpr const char* kStatus = "/vgt/status";  // per cycle: mode, sigma_min, limit, ...
inline constexpr const char* kCommands = "/vgt/commands";  // per command of the operator
inline constexpr const char* kEvents = "/vgt/events";      // per event or fault
inline constexpr const char* kLoop = "/vgt/loop";          // loop statistics, once a second
}  // namespace topics

// An operator's command as recorded: a jog with its frame and rates, a move, a mode change,
// E-stop, acknowledge, reset, a setting.
struct RecordedCommand {
  double time = 0.0;  // s, the runtime's clock
  std::uint64_t cycle = 0;
  std::string kind;     // e.g. "jog_cartesian", "move_to", "enable", "estop", "acknowledge"
  std::string summary;  // for people, e.g. "jog_cartesian in tool: vz 0.25"
  std::string json;     // the message as recorded
};

class SessionRecording {
 public:
  // Errors name the file and the reason (not an MCAP file, not a vgt recording, a bad chunk).
  static Result<SessionRecording> open(const std::string& path);

  SessionRecording(SessionRecording&&) noexcept;
  SessionRecording& operator=(SessionRecording&&) noexcept;
  ~SessionRecording();

  const std::string& path() const;
  bool truncated() const;  // cut before its end: read up to the last complete chunk

  // Attachments and metadata: enough to replay the recording on its own.
  const std::string& manipulatorName() const;
  const std::string& manipulatorDescription() const;  // the description JSON
  const std::string& cellDescription() const;         // vgt-obstacles JSON, or empty
  const std::string& settings() const;                // the session's settings, JSON
  const std::string& backend() const;                 // "sim", "can", ...

  // The recorded span on the runtime's clock, s, and the cycles in it.
  double startTime() const;
  double endTime() const;
  double period() const;  // the control period, s
  std::uint64_t cycleCount() const;

  // The state of the last cycle at or before `time` (the first cycle for an earlier time),
  // as the runtime published it. Consecutive calls near each other reuse the chunk read last.
  Result<RuntimeSnapshot> stateAt(double time) const;
  // Loop statistics as last recorded at or before `time`.
  LoopStatistics loopAt(double time) const;

  // Every event and fault, and every operator command, in time order.
  const std::vector<Event>& events() const;
  const std::vector<RecordedCommand>& commands() const;

  const mcap::McapReader& file() const;

 private:
  SessionRecording();
  struct Impl;
  std::unique_ptr<Impl> d_;
};

}  // namespace vgt
