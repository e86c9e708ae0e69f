// `vgt-sim jog`: Cartesian jog of a manipulator through the resolved-rate controller, until a
// stop or for a duration. Lengths in inches, angles in degrees on the command line, in the JSON
// and in the CSV (the core works in radians).
//
// Two ways to run it, with the same output and the same CSV (jog_trace.hpp):
// - virtual time (the default, `--backend sim`): the controller alone, stepped as fast as the
//   host allows; the paper's figures (docs/paper-run.md) come from this run (jog_virtual.cpp).
// - through vgt::Runtime (`--backend can`, or `--realtime` with any backend): the runtime's own
//   control thread at the period --dt, a backend made by name (createBackend), the deadman held
//   by this program as an operator holds the button, and the real joints read back from the
//   actuators. The jog ends on the runtime's limit/stop event (jog_runtime.cpp).
#include "jog.hpp"

#include "cli.hpp"
#include "jog_options.hpp"
#include "jog_runtime.hpp"
#include "jog_virtual.hpp"

#include "vgt/config.hpp"
#include "vgt/controller/obstacle_file.hpp"

#include <iostream>
#include <memory>

namespace vgt::cli {

int runJog(int argc, char** argv) {
  JogOptions o;
  try {
    o = parseJogOptions(argc, argv);
  } catch (const UsageError& e) {
    std::cerr << "vgt-sim jog: " << e.what() << "\n";
    return 2;
  }
  if (o.help) {
    std::cout << kJogUsage << "\n";
    return 0;
  }

  std::unique_ptr<Manipulator> m;
  try {
    m = loadManipulator(o.config);
  } catch (const std::exception& e) {
    std::cerr << "vgt-sim jog: bad value for --config: " << e.what() << "\n";
    return 2;
  }
  // --model paper reproduces the paper (Table 1 chain, undamped pseudoinverse, open-loop
  // integration); --model exact is the console's default controller.
  ControllerSettings settings =
      o.model == "paper" ? ControllerSettings::paper() : ControllerSettings{};
  settings.limits.mode = o.limits == "stop"    ? LimitMode::Stop
                         : o.limits == "scale" ? LimitMode::Scale
                                               : LimitMode::Sns;
  settings.nullspace = o.nullspace;
  settings.clearance = o.clearance;
  // --obstacles, or else the cell the description names.
  ObstacleSet obstacles;
  try {
    if (!o.obstaclesPath.empty())
      obstacles = loadObstacleSet(o.obstaclesPath);
    else if (auto cell = loadManipulatorCell(*m))
      obstacles = std::move(*cell);
    settings.obstacles = obstacles.obstacles;
  } catch (const std::exception& e) {
    std::cerr << "vgt-sim jog: bad value for "
              << (o.obstaclesPath.empty() ? "--config" : "--obstacles") << ": " << e.what() << "\n";
    return 2;
  }
  // An objective without anything to avoid would silently do nothing.
  if (o.nullspace.obstacles != 0.0 && obstacles.obstacles.empty()) {
    std::cerr << "vgt-sim jog: bad value for --nullspace: obstacles:K needs --obstacles FILE or a "
                 "description that names its cell\n";
    return 2;
  }

  Twist command;
  for (int k = 0; k < 6; ++k) {
    const double v = o.rate[static_cast<std::size_t>(k)];
    command[k] = k < 3 ? v : degToRad(v);
  }
  if (o.realtime) return runThroughRuntime(o, *m, settings, command);
  return runVirtualTime(o, *m, settings, obstacles, command);
}

}  // namespace vgt::cli
