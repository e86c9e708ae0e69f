#pragma once
// vgt-console --self-test: start on the options' backend, show the main window, optionally jog
// {P} up and down while measuring (--measure), save a screenshot of the 3D view and print the
// measurements as one line of JSON.

#include "start_options.hpp"
#include "vgt/widgets/console_model.hpp"

namespace vgt::gui {

// 0 when a frame was captured and saved to `options.selfTest`; 2 when the session does not
// start, 1 when no image could be written, 3 when the 3D view delivers no frame.
int runSelfTest(const StartOptions& options);

// The jogs the deadman stopped among the events of `state` (the self-test only jogs, so every
// deadman event is one), counted by the events' kind.
int deadmanStops(const ConsoleState& state);

}  // namespace vgt::gui
