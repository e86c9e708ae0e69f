#pragma once
// `vgt-sim jog` through vgt::Runtime (--backend can, or --realtime): the runtime's control
// thread at the period --dt, a backend made by name, the deadman held as an operator holds
// the button. Its JSON and its CSV are those of the virtual-time run (jog_report.hpp,
// jog_trace.hpp), plus what only a run on actuators has: the real joints they report once
// settled, the loop's statistics and the wall time.
#include "jog_options.hpp"

#include "vgt/controller/settings.hpp"
#include "vgt/manipulator.hpp"

namespace vgt::cli {

// Prints the run's JSON on stdout. The exit code: 0, 1 when the backend fails or the --csv
// cannot be saved, 2 for a bad --csv.
int runThroughRuntime(const JogOptions& o, const Manipulator& m, const ControllerSettings& settings,
                      const Twist& command);

}  // namespace vgt::cli
