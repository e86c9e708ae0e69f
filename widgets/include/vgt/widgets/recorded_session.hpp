#pragma once
// A recording opened for replay: the manipulator and the cell from the recording's own
// attachments, and the ReplayConsole over it. Nothing outside the recording is read, so a
// recording replays on any machine.

#include "vgt/manipulator.hpp"
#include "vgt/result.hpp"
#include "vgt/widgets/replay_console.hpp"
#include "vgt/widgets/replay_source.hpp"

#include <memory>
#include <string>

namespace vgt::gui {

struct RecordedSession {
  std::shared_ptr<const Manipulator> manipulator;
  std::unique_ptr<ReplayConsole> console;
};

// The attachments as text: the manipulator description (JSON), the cell (a vgt-obstacles
// file, or empty: none) and the session's settings (JSON; the clearance, in inches, as
// "clearance" at its top, in its "session" object or that object's "console" or
// "controller"; the default if none). A bad attachment is an error naming the recording, the
// attachment, the field and the reason.
Result<RecordedSession> replayRecordedSession(std::unique_ptr<ReplaySource> source,
                                              const std::string& manipulatorDescription,
                                              const std::string& cellDescription,
                                              const std::string& settings);

// An MCAP recording of a session (vgt::SessionRecording). Errors name the file and the reason.
Result<RecordedSession> openRecordedSession(const std::string& path);

}  // namespace vgt::gui
