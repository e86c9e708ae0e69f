#include "jog_options.hpp"

#include "cli.hpp"
#include "jog_checks.hpp"

#include "vgt/runtime/backend_registry.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

namespace vgt::cli {

const char* const kJogUsage =
    "usage: vgt-sim jog [--config NAME|FILE] [--frame base|tool] [--rate vx,vy,vz,wx,wy,wz]\n"
    "                   (--until-stop | --duration T) [--limits stop|scale|sns] [--model "
    "paper|exact]\n"
    "                   [--dt S] [--csv FILE] [--mcap FILE] [--real v,...|--virtual v,...]\n"
    "                   [--nullspace none|ones:K|limits:K|manip:K|obstacles:K[,...]] [--obstacles "
    "FILE]\n"
    "                   [--backend sim|can] [--realtime]\n"
    "                   [--can-plugin NAME] [--can-interface NAME] [--can-bitrate B]\n"
    "rates in in/s and deg/s, at most 12 in/s and 30 deg/s; joints in degrees and inches, inside "
    "their limits\n"
    "--dt in [0.0001, 1] s (default 0.01), --duration in (0, 3600] s; a run takes at most 1000000 "
    "steps\n"
    "--obstacles FILE: spheres, boxes and capsules in {B} (docs/config-format.md) for the\n"
    "obstacles objective (default: the cell the description names, if any); the output then\n"
    "has the smallest member-obstacle distance.\n"
    "--clearance IN: the hard minimum member-obstacle distance (default 2, at least 0); a jog\n"
    "that would go closer stops with stop_reason \"clearance\" naming the member and obstacle.\n"
    "--csv FILE: one row per step, t[s], phi.<joint>[unit], L.<joint>[unit], P.x[in], P.y[in],\n"
    "P.z[in] (units deg or in), the same columns for every run.\n"
    "--mcap FILE: the session recording (docs/recording.md), as the console writes it: every\n"
    "cycle, event and command; runs through the runtime's control thread (as --realtime).\n"
    "FILE must not exist. `vgt-sim export FILE --csv DIR` writes one CSV per channel.\n"
    "--backend sim (default) runs in virtual time, the controller alone. --backend can, or\n"
    "--realtime, runs through the runtime's control thread at the period --dt (1 to 100 ms),\n"
    "with the deadman held, and reads the real joints back from the actuators; it starts where\n"
    "they are (no --real/--virtual).\n"
    "CAN: start vgt-drive-sim first with the same --config and interface (docs/can-interface.md).";

namespace {

void parseNullspace(const std::string& text, NullspaceSettings& ns) {
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item == "none") continue;
    const auto colon = item.find(':');
    if (colon == std::string::npos)
      throw UsageError("bad value for --nullspace: '" + item + "' (expected NAME:K)");
    const std::string name = item.substr(0, colon);
    const std::vector<double> k = parseList(item.substr(colon + 1), "--nullspace " + name);
    if (k.size() != 1)
      throw UsageError("bad value for --nullspace " + name + ": expected one number, found '" +
                       item.substr(colon + 1) + "'");
    checkNullspaceGain(name, k[0]);
    if (name == "ones")
      ns.ones = k[0];
    else if (name == "limits")
      ns.limits = k[0];
    else if (name == "manip")
      ns.manipulability = k[0];
    else if (name == "obstacles")
      ns.obstacles = k[0];
    else
      throw UsageError("bad value for --nullspace: unknown objective '" + name + "'");
  }
}

std::string oneOf(const Options& opts, const std::string& name, const std::string& fallback,
                  const std::vector<std::string>& allowed, const std::string& spelled) {
  std::string v = opts.get(name, fallback);
  if (std::find(allowed.begin(), allowed.end(), v) == allowed.end())
    throw UsageError("bad value for --" + name + ": '" + v + "' (" + spelled + ")");
  return v;
}

void checkBackend(const JogOptions& o) {
  const std::vector<std::string> names = backendNames();
  if (std::find(names.begin(), names.end(), o.backend) != names.end()) return;
  // "can" lives in the Qt-based vgt::can library, registered by programs built with it.
  if (o.backend == "can")
    throw UsageError(
        "bad value for --backend: this build of vgt-sim has no CAN support (it was built "
        "without Qt, VGT_BUILD_GUI=OFF); rebuild with VGT_BUILD_GUI=ON");
  std::string list;
  for (const auto& n : names) list += " " + n;
  throw UsageError("bad value for --backend: unknown backend '" + o.backend +
                   "' (available:" + list + ")");
}

// A backend that is not the built-in simulation moves real (or emulated) actuators: that can
// only happen at the pace of the clock on the wall, from where the actuators are.
void checkRealtime(const JogOptions& o) {
  if (!o.realStart.empty() || !o.virtualStart.empty())
    throw UsageError(std::string("bad value for ") +
                     (o.realStart.empty() ? "--virtual" : "--real") +
                     ": a run through a backend starts where the actuators are (for "
                     "vgt-drive-sim: its --start)");
  if (o.dt < 0.001 || o.dt > 0.1)
    throw UsageError("bad value for --dt: a real-time run needs 0.001 to 0.1 s");
  // The SYNC timer of the CAN master ticks in whole milliseconds; another period would beat
  // against the control loop.
  if (o.backend == "can" && std::abs(o.dt * 1000.0 - std::round(o.dt * 1000.0)) > 1e-9)
    throw UsageError(
        "bad value for --dt: with --backend can the period is a whole number of milliseconds");
}

}  // namespace

JogOptions parseJogOptions(int argc, char** argv) {
  JogOptions o;
  for (int a = 1; a < argc; ++a)
    if (std::strcmp(argv[a], "-h") == 0 || std::strcmp(argv[a], "--help") == 0) {
      o.help = true;
      return o;
    }
  const Options opts(argc, argv,
                     {"config", "frame", "rate", "duration", "limits", "model", "dt", "csv", "mcap",
                      "real", "virtual", "nullspace", "obstacles", "clearance", "backend",
                      "can-plugin", "can-interface", "can-bitrate"},
                     {"until-stop", "realtime"});
  o.config = opts.get("config", o.config);
  o.frame = oneOf(opts, "frame", o.frame, {"base", "tool"}, "base or tool");
  if (opts.has("rate")) {
    o.rate = opts.list("rate");
    if (o.rate.size() != 6)
      throw UsageError("bad value for --rate: expected 6 values vx,vy,vz,wx,wy,wz");
    checkJogRate(o.rate);
  }
  o.untilStop = opts.has("until-stop");
  o.haveDuration = opts.has("duration");
  o.duration = opts.number("duration", 0.0);
  o.limits = oneOf(opts, "limits", o.limits, {"stop", "scale", "sns"}, "stop, scale or sns");
  o.model = oneOf(opts, "model", o.model, {"paper", "exact"}, "paper or exact");
  o.dt = opts.number("dt", o.dt);
  o.csvPath = opts.get("csv");
  o.mcapPath = opts.get("mcap");
  if (opts.has("mcap") && o.mcapPath.empty())
    throw UsageError("bad value for --mcap: expected the path of a new file");
  if (opts.has("real")) o.realStart = opts.list("real");
  if (opts.has("virtual")) o.virtualStart = opts.list("virtual");
  if (opts.has("nullspace")) parseNullspace(opts.get("nullspace"), o.nullspace);
  o.obstaclesPath = opts.get("obstacles");
  o.clearance = opts.number("clearance", o.clearance);
  if (!(o.clearance >= 0.0 && o.clearance <= 1000.0))
    throw UsageError("bad value for --clearance: expected inches in [0, 1000]");
  o.backend = opts.get("backend", o.backend);
  o.realtime = opts.has("realtime");
  o.canPlugin = opts.get("can-plugin");
  o.canInterface = opts.get("can-interface");
  if (opts.has("can-bitrate")) {
    const double b = opts.number("can-bitrate", 0.0);
    if (b != std::floor(b) || b < 10000 || b > 1000000)
      throw UsageError(
          "bad value for --can-bitrate: expected a whole number of bit/s in [10000, 1000000]");
    o.canBitrate = static_cast<int>(b);
  }

  if (!o.untilStop && !o.haveDuration) throw UsageError("missing --until-stop or --duration");
  o.maxSteps = jogSteps(o.dt, o.haveDuration, o.duration);
  if (!o.realStart.empty() && !o.virtualStart.empty())
    throw UsageError("bad value for --virtual: give --real or --virtual, not both");
  checkBackend(o);
  for (const char* can : {"can-plugin", "can-interface", "can-bitrate"})
    if (opts.has(can) && o.backend != "can")
      throw UsageError(std::string("bad value for --") + can + ": only with --backend can");
  if (o.backend != "sim" || !o.mcapPath.empty()) o.realtime = true;
  if (o.realtime) checkRealtime(o);
  return o;
}

}  // namespace vgt::cli
