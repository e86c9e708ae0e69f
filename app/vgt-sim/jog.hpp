#pragma once
// `vgt-sim jog`: the paper's Sec. 4.1 simulation, headless. Prints one JSON
// object with t_end, stop_reason, limit, travel and the final virtual, real and pose.

namespace vgt::cli {

// argv[0] is "jog"; the rest are its options. Returns the process exit code: 0 on success,
// 2 for a bad argument (one line on stderr naming it), 1 when the run cannot start.
int runJog(int argc, char** argv);

}  // namespace vgt::cli
