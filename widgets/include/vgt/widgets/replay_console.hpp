#pragma once
// The console's second ConsoleBackend: a recorded session played back. The views are the
// live console's; what they show is the recorded state at the playback position (the 3D
// view, readouts, charts), and the events recorded up to it. There is no backend: every
// command is refused, and the first attempt leaves one note in the event log saying so.
//
// The position is a ReplayClock; the timeline (timeline_panel.hpp) moves it, snapshot() reads
// the state there. Everything runs on the UI thread; snapshot() reads the recording (a chunk
// at a time, cached by the source) only when the position has moved.

#include "vgt/manipulator.hpp"
#include "vgt/widgets/console_model.hpp"
#include "vgt/widgets/replay_clock.hpp"
#include "vgt/widgets/replay_settings.hpp"
#include "vgt/widgets/replay_source.hpp"

#include <cstdint>
#include <memory>
#include <string>

namespace vgt::gui {

// The note a refused command leaves.
inline constexpr const char* kReplayRefusal = "replay: nothing can be commanded";
// The note of a recording cut before its end, first in the event log.
inline constexpr const char* kReplayTruncated =
    "replay: the recording was cut before its end; it replays up to its last complete chunk";

class ReplayConsole final : public ConsoleBackend {
 public:
  // `cell` and `clearance`: the session's at its start, for the clearance readout and the
  // view; the console's settings then follow the recorded commands (replay_settings.hpp).
  ReplayConsole(std::unique_ptr<ReplaySource> source, std::shared_ptr<const Manipulator> m,
                ObstacleSet cell = {}, double clearance = kDefaultClearance);
  ~ReplayConsole() override;
  ReplayConsole(const ReplayConsole&) = delete;
  ReplayConsole& operator=(const ReplayConsole&) = delete;

  ReplayClock& clock() { return clock_; }
  const ReplayClock& clock() const { return clock_; }
  const ReplaySource& source() const { return *source_; }
  const Manipulator& manipulator() const { return *m_; }
  // The recorded cycle number at the position (as of the last snapshot).
  std::uint64_t cycle() const { return cycle_; }
  // Why the state at the position could not be read (a bad chunk), or empty.
  const std::string& readError() const { return readError_; }
  // Forget the commands refused so far: views send their initial settings (the toolbar its
  // override) when they are built, which is no attempt of the operator's. A window calls it
  // once its views exist.
  void forgetRefusals();

  bool snapshot(ConsoleState& out) override;
  // The recorded state at `time` (joints, pose, the clearance to the cell in force then, the
  // settings), without moving the position or reading the events: for views that draw a
  // stretch of the recording, as the strip charts do after a jump. False if it cannot be read.
  bool stateAt(double time, ConsoleState& out) const;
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

 private:
  void refuse();
  void rebuild(ConsoleState& out);
  void fillRecorded(const RuntimeSnapshot& state, const ReplaySettings& settings,
                    ConsoleState& out) const;

  std::unique_ptr<ReplaySource> source_;
  std::shared_ptr<const Manipulator> m_;
  ObstacleSet cell_;
  ReplaySettingsTrack settings_;
  ReplayClock clock_;
  ConsoleState state_;  // at shownAt_
  double shownAt_ = 0.0;
  bool built_ = false;
  bool refused_ = false;  // the refusal note is in the log
  double refusedAt_ = 0.0;
  std::uint64_t cycle_ = 0;
  std::uint64_t sequence_ = 0;
  std::string readError_;
};

}  // namespace vgt::gui
