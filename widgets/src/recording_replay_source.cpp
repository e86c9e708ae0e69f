// The ReplaySource of an MCAP recording: vgt::SessionRecording, read as the replay asks.
#include "vgt/recording/session_recording.hpp"
#include "vgt/widgets/recorded_session.hpp"

#include <memory>
#include <utility>

namespace vgt::gui {

namespace {

class RecordingSource final : public ReplaySource {
 public:
  explicit RecordingSource(SessionRecording recording) : r_(std::move(recording)) {}
  std::string name() const override { return r_.path(); }
  std::string backend() const override { return r_.backend().empty() ? "recorded" : r_.backend(); }
  bool truncated() const override { return r_.truncated(); }
  double startTime() const override { return r_.startTime(); }
  double endTime() const override { return r_.endTime(); }
  double period() const override { return r_.period(); }
  Result<RuntimeSnapshot> stateAt(double time) const override { return r_.stateAt(time); }
  LoopStatistics loopAt(double time) const override { return r_.loopAt(time); }
  const std::vector<Event>& events() const override { return r_.events(); }
  const std::vector<RecordedCommand>& commands() const override { return r_.commands(); }
  const SessionRecording& recording() const { return r_; }

 private:
  SessionRecording r_;
};

}  // namespace

Result<RecordedSession> openRecordedSession(const std::string& path) {
  Result<SessionRecording> opened = SessionRecording::open(path);
  if (!opened) return fail(opened.error());
  auto source = std::make_unique<RecordingSource>(std::move(opened).value());
  const SessionRecording& r = source->recording();
  // Copies: the source moves into the console.
  const std::string manipulator = r.manipulatorDescription();
  const std::string cell = r.cellDescription();
  const std::string settings = r.settings();
  return replayRecordedSession(std::move(source), manipulator, cell, settings);
}

}  // namespace vgt::gui
