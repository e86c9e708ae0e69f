#pragma once
// `vgt-sim jog` in virtual time: the resolved-rate controller alone, stepped at --dt as fast
// as the host allows, from --real, --virtual or the description's start.
#include "jog_options.hpp"

#include "vgt/controller/obstacle_file.hpp"
#include "vgt/controller/settings.hpp"
#include "vgt/manipulator.hpp"

namespace vgt::cli {

// Prints the run's JSON on stdout. The exit code: 0, 2 for a bad start or --csv, 1 when the
// run cannot start or its --csv cannot be saved.
int runVirtualTime(const JogOptions& o, const Manipulator& m, const ControllerSettings& settings,
                   const ObstacleSet& obstacles, const Twist& command);

}  // namespace vgt::cli
