#pragma once
// What a view shows of one runtime snapshot, whichever backend delivered it: the live runtime
// (RuntimeConsole) or a recorded session (ReplayConsole). The console's own settings (the
// frame's name, the limit mode, the null space, the events, the stop reason) and the
// backend's connection state stay with the backend that knows them.

#include "vgt/manipulator.hpp"
#include "vgt/runtime/runtime.hpp"
#include "vgt/widgets/console_model.hpp"

namespace vgt::gui {

// {F} in {B} for a frame, with {P} at `tool` (a tool frame moves with {P}).
Pose frameInBase(const ControlFrame& frame, const Pose& tool);

// Fills the parts of `out` that follow from the snapshot `r` of manipulator `m`, with the cell
// and clearance in force and the active jog frame: mode, fault and E-stop, the recovery
// joints, Phi and L with their limits, {P} and {F}, sigma_min and the condition number, the
// paper-versus-exact distance, the unfollowed twist, the override, the program's waypoint,
// and the nearest member-obstacle pair. Everything else in `out` is left as it was.
void fillFromSnapshot(const Manipulator& m, const RuntimeSnapshot& r, const ObstacleSet& cell,
                      double clearance, const ControlFrame& frame, ConsoleState& out);

}  // namespace vgt::gui
