#pragma once
// The command line of `vgt-sim jog`, read by the one option parser of vgt-sim (cli::Options)
// and checked as a whole before anything runs: each option on its own (jog_checks.hpp), and
// the combinations (a run through a backend starts where the actuators are, and so on).
#include "vgt/controller/settings.hpp"

#include <string>
#include <vector>

namespace vgt::cli {

struct JogOptions {
  std::string config = "sers-8dof";
  std::string frame = "base";   // base or tool
  std::string limits = "stop";  // stop, scale or sns
  std::string model = "exact";  // exact or paper
  std::string csvPath, obstaclesPath;
  std::string mcapPath;  // the session recording (runs through the runtime)
  std::vector<double> rate = std::vector<double>(6, 0.0);  // in/s and deg/s
  std::vector<double> realStart, virtualStart;             // display units; empty: the config's
  bool untilStop = false, haveDuration = false;
  double duration = 0.0, dt = 0.01;  // s
  long maxSteps = 0;                 // of control, from --dt and --duration (jogSteps)
  NullspaceSettings nullspace;
  double clearance = kDefaultClearance;  // in, the hard minimum member-obstacle distance
  // A run through vgt::Runtime: the backend by name, and the CAN bus of --backend can.
  std::string backend = "sim";
  bool realtime = false;
  std::string canPlugin, canInterface;
  int canBitrate = 0;
  bool help = false;
};

extern const char* const kJogUsage;

// argv[0] is "jog". Throws UsageError naming the option and the reason.
JogOptions parseJogOptions(int argc, char** argv);

}  // namespace vgt::cli
