#pragma once
// The console's own settings over a recorded session: the jog frame, the limit mode, the null
// space and the clearance are the console's, not the runtime's cycle state, so a replay reads
// them from the operator's recorded commands (docs/recording.md, /vgt/commands): each takes
// effect at its command's time (a console's note right after it: the cycle of that time was
// shown before the change). So does a cell loaded during the session.

#include "vgt/recording/session_recording.hpp"
#include "vgt/widgets/console_model.hpp"

#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace vgt::gui {

struct ReplaySettings {
  ControlFrame frame;  // {F}; a user frame's pose as its Cartesian jogs recorded it
  std::string frameName = "base";
  LimitMode limitMode = LimitMode::Stop;
  NullSpaceObjective nullSpace = NullSpaceObjective::None;
  double nullSpaceGain = 0.0;
  double clearance = kDefaultClearance;
  // The cell an operator set during the session (a set_cell command), or null: the cell the
  // recording started with (its attachment).
  std::shared_ptr<const ObstacleSet> cell;
  std::string cellSource;
};

class ReplaySettingsTrack {
 public:
  ReplaySettingsTrack() = default;
  // `initial`: the settings before the first command. Commands this does not know, or whose
  // fields do not parse, change nothing.
  ReplaySettingsTrack(const std::vector<RecordedCommand>& commands, ReplaySettings initial);
  // The settings in force at `time`.
  const ReplaySettings& at(double time) const;
  std::size_t changes() const { return changes_.size(); }

 private:
  ReplaySettings initial_;
  std::vector<std::pair<double, ReplaySettings>> changes_;  // after each command, in time order
};

}  // namespace vgt::gui
