// `vgt-sim jog`: Cartesian jog of a manipulator through the resolved-rate controller, until a
// stop or for a duration. Lengths in inches, angles in degrees on the command line, in the JSON
// and in the CSV (the core works in radians).
//
// Two ways to run it:
// - virtual time (the default, `--backend sim`): the controller alone, stepped as fast as the
//   host allows; the paper's figures (docs/paper-run.md) come from this run.
// - through vgt::Runtime (`--backend can`, or `--realtime` with any backend): the runtime's own
//   control thread at the period --dt, a backend made by name (createBackend), the deadman held
//   by this program as an operator holds the button, and the real joints read back from the
//   actuators. The jog ends on the runtime's limit/stop event.
#include "jog.hpp"

#include "cli.hpp"
#include "jog_checks.hpp"
#include "jog_runtime.hpp"

#include "vgt/atomic_file.hpp"
#include "vgt/config.hpp"
#include "vgt/controller/controller.hpp"
#include "vgt/controller/obstacle_file.hpp"
#include "vgt/runtime/backend_registry.hpp"
#include "vgt/runtime/resolved_rate_law.hpp"
#include "vgt/runtime/runtime.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

namespace vgt::cli {

namespace {

// The one option parser of vgt-sim (cli.hpp); every bad option is a UsageError.
using BadArgument = UsageError;

constexpr const char* kUsage =
    "usage: vgt-sim jog [--config NAME|FILE] [--frame base|tool] [--rate vx,vy,vz,wx,wy,wz]\n"
    "                   (--until-stop | --duration T) [--limits stop|scale|sns] [--model "
    "paper|exact]\n"
    "                   [--dt S] [--csv FILE] [--real v,...|--virtual v,...]\n"
    "                   [--nullspace none|ones:K|limits:K|manip:K|obstacles:K[,...]] [--obstacles "
    "FILE]\n"
    "                   [--backend sim|can] [--realtime]\n"
    "                   [--can-plugin NAME] [--can-interface NAME] [--can-bitrate B]\n"
    "rates in in/s and deg/s, at most 12 in/s and 30 deg/s; joints in degrees and inches, inside "
    "their limits\n"
    "--dt in [0.0001, 1] s (default 0.01), --duration in (0, 3600] s; a run takes at most 1000000 "
    "steps\n"
    "--obstacles FILE: spheres, boxes and capsules in {B} (docs/config-format.md) for the\n"
    "obstacles objective; the output then has the smallest member-obstacle distance.\n"
    "--backend sim (default) runs in virtual time, the controller alone. --backend can, or\n"
    "--realtime, runs through the runtime's control thread at the period --dt (1 to 100 ms),\n"
    "with the deadman held, and reads the real joints back from the actuators; it starts where\n"
    "they are (no --real/--virtual), and --csv then records the runtime's rows (rad, in).\n"
    "CAN: start vgt-drive-sim first with the same --config and interface (docs/can-interface.md).";

double parseNumber(const std::string& option, const std::string& text) {
  const std::vector<double> v = parseList(text, option);
  if (v.size() != 1)
    throw BadArgument("bad value for " + option + ": expected one number, found '" + text + "'");
  return v[0];
}

void parseNullspace(const std::string& text, NullspaceSettings& ns) {
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item == "none") continue;
    const auto colon = item.find(':');
    if (colon == std::string::npos)
      throw BadArgument("bad value for --nullspace: '" + item + "' (expected NAME:K)");
    const std::string name = item.substr(0, colon);
    const double k = parseNumber("--nullspace " + name, item.substr(colon + 1));
    checkNullspaceGain(name, k);
    if (name == "ones")
      ns.ones = k;
    else if (name == "limits")
      ns.limits = k;
    else if (name == "manip")
      ns.manipulability = k;
    else if (name == "obstacles")
      ns.obstacles = k;
    else
      throw BadArgument("bad value for --nullspace: unknown objective '" + name + "'");
  }
}

// Values typed by a person (degrees for angle joints) to the core's units.
JointVector toCore(const std::vector<double>& values, int n,
                   bool (*isAngle)(const Manipulator&, int), const Manipulator& m,
                   const std::string& option) {
  if (static_cast<int>(values.size()) != n)
    throw BadArgument("bad value for " + option + ": expected " + std::to_string(n) +
                      " values, got " + std::to_string(values.size()));
  JointVector v(n);
  for (int i = 0; i < n; ++i)
    v[i] = isAngle(m, i) ? degToRad(values[static_cast<std::size_t>(i)])
                         : values[static_cast<std::size_t>(i)];
  return v;
}

}  // namespace

int runJog(int argc, char** argv) {
  std::string configName = "sers-8dof", frameName = "base", limitsName = "stop",
              modelName = "exact", csvPath;
  std::string obstaclesPath;
  std::vector<double> rate(6, 0.0), realStart, virtualStart;
  bool untilStop = false, haveDuration = false;
  double duration = 0.0, dt = 0.01;
  long maxSteps = 0;
  NullspaceSettings nullspace;
  // Through the runtime: the backend by name, and the CAN bus of --backend can.
  std::string backendName = "sim", canPlugin, canInterface;
  bool realtime = false;
  int canBitrate = 0;
  std::vector<std::string> canOptions;  // the --can-* options given, to refuse them without CAN
  try {
    for (int a = 1; a < argc; ++a) {
      const std::string opt = argv[a];
      auto value = [&]() -> std::string {
        if (a + 1 >= argc) throw BadArgument("missing value for " + opt);
        return argv[++a];
      };
      if (opt == "--config")
        configName = value();
      else if (opt == "--frame") {
        frameName = value();
        if (frameName != "base" && frameName != "tool")
          throw BadArgument("bad value for --frame: '" + frameName + "' (base or tool)");
      } else if (opt == "--rate") {
        rate = parseList(value(), opt);
        if (rate.size() != 6)
          throw BadArgument("bad value for --rate: expected 6 values vx,vy,vz,wx,wy,wz");
        checkJogRate(rate);
      } else if (opt == "--until-stop")
        untilStop = true;
      else if (opt == "--duration") {
        duration = parseNumber(opt, value());
        haveDuration = true;
      } else if (opt == "--limits") {
        limitsName = value();
        if (limitsName != "stop" && limitsName != "scale" && limitsName != "sns")
          throw BadArgument("bad value for --limits: '" + limitsName + "' (stop, scale or sns)");
      } else if (opt == "--model") {
        modelName = value();
        if (modelName != "paper" && modelName != "exact")
          throw BadArgument("bad value for --model: '" + modelName + "' (paper or exact)");
      } else if (opt == "--dt") {
        dt = parseNumber(opt, value());
      } else if (opt == "--csv")
        csvPath = value();
      else if (opt == "--real")
        realStart = parseList(value(), opt);
      else if (opt == "--virtual")
        virtualStart = parseList(value(), opt);
      else if (opt == "--nullspace")
        parseNullspace(value(), nullspace);
      else if (opt == "--obstacles")
        obstaclesPath = value();
      else if (opt == "--backend")
        backendName = value();
      else if (opt == "--realtime")
        realtime = true;
      else if (opt == "--can-plugin") {
        canPlugin = value();
        canOptions.push_back(opt);
      } else if (opt == "--can-interface") {
        canInterface = value();
        canOptions.push_back(opt);
      } else if (opt == "--can-bitrate") {
        const double b = parseNumber(opt, value());
        if (b != std::floor(b) || b < 10000 || b > 1000000)
          throw BadArgument(
              "bad value for --can-bitrate: expected a whole number of bit/s in [10000, 1000000]");
        canBitrate = static_cast<int>(b);
        canOptions.push_back(opt);
      } else if (opt == "--help" || opt == "-h") {
        std::cout << kUsage << "\n";
        return 0;
      } else
        throw BadArgument("unknown option " + opt);
    }
    if (!untilStop && !haveDuration) throw BadArgument("missing --until-stop or --duration");
    maxSteps = jogSteps(dt, haveDuration, duration);
    if (!realStart.empty() && !virtualStart.empty())
      throw BadArgument("bad value for --virtual: give --real or --virtual, not both");
    // An objective without anything to avoid would silently do nothing.
    if (nullspace.obstacles != 0.0 && obstaclesPath.empty())
      throw BadArgument("bad value for --nullspace: obstacles:K needs --obstacles FILE");
    const std::vector<std::string> names = backendNames();
    if (std::find(names.begin(), names.end(), backendName) == names.end()) {
      // "can" lives in the Qt-based vgt::can library, registered by programs built with it.
      if (backendName == "can")
        throw BadArgument(
            "bad value for --backend: this build of vgt-sim has no CAN support (it was built "
            "without Qt, "
            "VGT_BUILD_GUI=OFF); rebuild with VGT_BUILD_GUI=ON");
      std::string list;
      for (const auto& n : names) list += " " + n;
      throw BadArgument("bad value for --backend: unknown backend '" + backendName +
                        "' (available:" + list + ")");
    }
    if (!canOptions.empty() && backendName != "can")
      throw BadArgument("bad value for " + canOptions.front() + ": only with --backend can");
    // A backend that is not the built-in simulation moves real (or emulated) actuators: that
    // can only happen at the pace of the clock on the wall.
    if (backendName != "sim") realtime = true;
    if (realtime) {
      if (!realStart.empty() || !virtualStart.empty())
        throw BadArgument(std::string("bad value for ") +
                          (realStart.empty() ? "--virtual" : "--real") +
                          ": a run through a backend starts where the actuators are (for "
                          "vgt-drive-sim: its --start)");
      if (dt < 0.001 || dt > 0.1)
        throw BadArgument("bad value for --dt: a real-time run needs 0.001 to 0.1 s");
      // The SYNC timer of the CAN master ticks in whole milliseconds; another period would beat
      // against the control loop.
      if (backendName == "can" && std::abs(dt * 1000.0 - std::round(dt * 1000.0)) > 1e-9)
        throw BadArgument(
            "bad value for --dt: with --backend can the period is a whole number of milliseconds");
    }
  } catch (const BadArgument& e) {
    std::cerr << "vgt-sim jog: " << e.what() << "\n";
    return 2;
  }

  std::unique_ptr<Manipulator> m;
  try {
    m = loadManipulator(configName);
  } catch (const std::exception& e) {
    std::cerr << "vgt-sim jog: bad value for --config: " << e.what() << "\n";
    return 2;
  }
  // --model paper reproduces the paper (Table 1 chain, undamped pseudoinverse, open-loop
  // integration); --model exact is the console's default controller.
  ControllerSettings settings =
      modelName == "paper" ? ControllerSettings::paper() : ControllerSettings{};
  settings.limits.mode = limitsName == "stop"    ? LimitMode::Stop
                         : limitsName == "scale" ? LimitMode::Scale
                                                 : LimitMode::Sns;
  settings.nullspace = nullspace;
  ObstacleSet obstacleSet;
  if (!obstaclesPath.empty()) {
    try {
      obstacleSet = loadObstacleSet(obstaclesPath);
      settings.obstacles = obstacleSet.obstacles;
    } catch (const std::exception& e) {
      std::cerr << "vgt-sim jog: bad value for --obstacles: " << e.what() << "\n";
      return 2;
    }
  }

  Twist command;
  for (int k = 0; k < 6; ++k)
    command[k] =
        k < 3 ? rate[static_cast<std::size_t>(k)] : degToRad(rate[static_cast<std::size_t>(k)]);
  // --until-stop without --duration still ends: after ten simulated minutes (jogSteps).
  if (realtime) {
    RuntimeRun run;
    run.backend = backendName;
    run.options.configDescription = configName;
    // The CAN backend's own settings (core/can/src/can_registration.cpp).
    if (!canPlugin.empty()) run.options.parameters["plugin"] = canPlugin;
    if (!canInterface.empty()) run.options.parameters["interface"] = canInterface;
    if (canBitrate > 0) run.options.parameters["bitrate"] = std::to_string(canBitrate);
    run.options.period = dt;
    run.csvPath = csvPath;
    run.dt = dt;
    run.untilStop = untilStop;
    run.haveDuration = haveDuration;
    run.maxSteps = maxSteps;
    run.command = command;
    run.frame.kind = frameName == "tool" ? ControlFrame::Kind::Tool : ControlFrame::Kind::Base;
    run.modelName = modelName;
    run.limitsName = limitsName;
    run.frameName = frameName;
    return runThroughRuntime(run, *m, settings);
  }

  std::unique_ptr<ResolvedRateController> ctl;
  try {
    ctl = std::make_unique<ResolvedRateController>(*m, settings);
    KinematicsStatus st = KinematicsStatus::Ok;
    if (!realStart.empty())
      st = ctl->resetFromReal(toCore(realStart, m->realDof(), realAngle, *m, "--real"));
    else if (!virtualStart.empty())
      st = ctl->reset(toCore(virtualStart, m->virtualDof(), virtualAngle, *m, "--virtual"));
    if (st != KinematicsStatus::Ok) {
      std::cerr << "vgt-sim jog: bad value for " << (realStart.empty() ? "--virtual" : "--real")
                << ": " << toString(st) << "\n";
      return 2;
    }
    const std::string startOption = !realStart.empty()      ? "--real"
                                    : !virtualStart.empty() ? "--virtual"
                                                            : "--config";
    checkJogStart(*m, ctl->state().phi, ctl->state().real, startOption, obstacleSet);
  } catch (const BadArgument& e) {
    std::cerr << "vgt-sim jog: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "vgt-sim jog: " << e.what() << "\n";
    return 1;
  }

  // The recording becomes the file only when the run is over (vgt::AtomicFile): an
  // interrupted run leaves any earlier recording of that name as it was.
  std::unique_ptr<AtomicFile> csvFile;
  std::ostringstream csv;
  csv.precision(10);
  const auto flushCsv = [&](bool force) {
    if (!csvFile || (!force && csv.tellp() < (1 << 16))) return true;
    const bool ok = csvFile->write(csv.str());
    csv.str({});
    return ok;
  };
  const auto& vn = m->virtualNames();
  const auto& rn = m->realNames();
  auto csvRow = [&](double t, const StepResult& r) {
    csv << t;
    for (int i = 0; i < m->virtualDof(); ++i)
      csv << ',' << (m->virtualIsAngle(i) ? radToDeg(r.phi[i]) : r.phi[i]);
    for (int i = 0; i < m->realDof(); ++i)
      csv << ',' << (m->realIsAngle(i) ? radToDeg(r.real[i]) : r.real[i]);
    csv << ',' << r.pose.translation().x() << ',' << r.pose.translation().y() << ','
        << r.pose.translation().z() << '\n';
    flushCsv(false);
  };
  if (!csvPath.empty()) {
    csvFile = std::make_unique<AtomicFile>(csvPath);
    if (!csvFile->ok()) {
      std::cerr << "vgt-sim jog: bad value for --csv: " << csvFile->error() << "\n";
      return 2;
    }
    // Columns: t, phi.<virtual joint>, L.<real joint>, P.x/y/z; angles in degrees.
    csv << "t";
    for (const auto& n : vn) csv << ",phi." << n;
    for (const auto& n : rn) csv << ",L." << n;
    csv << ",P.x,P.y,P.z\n";
  }

  const ControlFrame frame = frameName == "tool" ? ControlFrame::tool() : ControlFrame::base();
  double t = 0.0, travel = 0.0;
  if (csvFile) csvRow(t, ctl->state());
  std::string stopReason = haveDuration ? "duration" : "timeout";
  std::string limit;
  // Over the whole run: how close the truss came to an obstacle.
  double minObstacleDistance = settings.obstacles.empty() ? 0.0 : ctl->obstacleDistance();
  for (long k = 0; k < maxSteps; ++k) {
    const Eigen::Vector3d before = ctl->state().pose.translation();
    const StepResult& r = ctl->stepCartesian(command, frame, dt);
    const bool stop = r.status.code != StepCode::Ok;
    // t_end is the time of the last step that moved: a blocked step takes no time.
    if (r.moved || !stop) {
      t += dt;
      travel += (r.pose.translation() - before).norm();
      if (csvFile) csvRow(t, r);
    }
    if (stop) limit = ctl->limitLabel(r);
    if (!settings.obstacles.empty())
      minObstacleDistance = std::min(minObstacleDistance, ctl->obstacleDistance());
    if (stop && untilStop) {
      stopReason = toString(r.status.code);
      break;
    }
  }
  if (csvFile && !(flushCsv(true) && csvFile->commit())) {
    std::cerr << "vgt-sim jog: --csv: " << csvFile->error() << "\n";
    return 1;
  }
  const StepResult& r = ctl->state();
  nlohmann::json out;
  out["config"] = m->name();
  out["model"] = modelName;
  out["limits"] = limitsName;
  out["frame"] = frameName;
  out["dt"] = dt;
  out["t_end"] = t;
  out["stop_reason"] = stopReason;
  out["limit"] = limit.empty() ? nlohmann::json(nullptr) : nlohmann::json(limit);
  out["travel"] = travel;
  out["virtual"] = jointsJson(r.phi, vn, virtualAngle, *m);
  out["real"] = jointsJson(r.real, rn, realAngle, *m);
  out["pose"] = poseJson(r.pose);
  out["sigma_min"] = r.sigmaMin;
  if (!settings.obstacles.empty()) {
    out["obstacle_distance"] = ctl->obstacleDistance();
    out["obstacle_distance_min"] = minObstacleDistance;
  }
  std::cout << out.dump(2) << "\n";
  return 0;
}

}  // namespace vgt::cli
