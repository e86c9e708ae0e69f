// `vgt-sim jog`: Cartesian jog of a manipulator through the resolved-rate controller, in
// simulated time, until a stop or for a duration. Lengths in inches, angles in degrees on the
// command line, in the JSON and in the CSV (the core works in radians).
#include "jog.hpp"

#include "vgt/config.hpp"
#include "vgt/controller/controller.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace vgt::cli {

namespace {

struct BadArgument : std::runtime_error {
  using std::runtime_error::runtime_error;
};

constexpr const char* kUsage =
    "usage: vgt-sim jog [--config NAME|FILE] [--frame base|tool] [--rate vx,vy,vz,wx,wy,wz]\n"
    "                   (--until-stop | --duration T) [--limits stop|scale|sns] [--model paper|exact]\n"
    "                   [--dt S] [--csv FILE] [--real v,...|--virtual v,...]\n"
    "                   [--nullspace none|ones:K|limits:K|manip:K|obstacles:K[,...]]\n"
    "rates in in/s and deg/s; joints in degrees and inches";

double parseNumber(const std::string& option, const std::string& text) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    throw BadArgument("bad value for " + option + ": '" + text + "' is not a number");
  }
  if (used != text.size() || !std::isfinite(v)) throw BadArgument("bad value for " + option + ": '" + text + "' is not a number");
  return v;
}

std::vector<double> parseList(const std::string& option, const std::string& text) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(parseNumber(option, item));
  if (out.empty()) throw BadArgument("bad value for " + option + ": empty list");
  return out;
}

void parseNullspace(const std::string& text, NullspaceSettings& ns) {
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item == "none") continue;
    const auto colon = item.find(':');
    if (colon == std::string::npos) throw BadArgument("bad value for --nullspace: '" + item + "' (expected NAME:K)");
    const std::string name = item.substr(0, colon);
    const double k = parseNumber("--nullspace " + name, item.substr(colon + 1));
    if (name == "ones") ns.ones = k;
    else if (name == "limits") ns.limits = k;
    else if (name == "manip") ns.manipulability = k;
    else if (name == "obstacles") ns.obstacles = k;
    else throw BadArgument("bad value for --nullspace: unknown objective '" + name + "'");
  }
}

// Values typed by a person (degrees for angle joints) to the core's units.
JointVector toCore(const std::vector<double>& values, int n, bool (*isAngle)(const Manipulator&, int),
                   const Manipulator& m, const std::string& option) {
  if (static_cast<int>(values.size()) != n)
    throw BadArgument("bad value for " + option + ": expected " + std::to_string(n) + " values, got " +
                      std::to_string(values.size()));
  JointVector v(n);
  for (int i = 0; i < n; ++i) v[i] = isAngle(m, i) ? degToRad(values[static_cast<std::size_t>(i)]) : values[static_cast<std::size_t>(i)];
  return v;
}

bool virtualAngle(const Manipulator& m, int i) { return m.virtualIsAngle(i); }
bool realAngle(const Manipulator& m, int i) { return m.realIsAngle(i); }

nlohmann::json jointsJson(const JointVector& v, const std::vector<std::string>& names, bool (*isAngle)(const Manipulator&, int),
                          const Manipulator& m) {
  nlohmann::json j = nlohmann::json::object();
  for (int i = 0; i < v.size(); ++i) j[names[static_cast<std::size_t>(i)]] = isAngle(m, i) ? radToDeg(v[i]) : v[i];
  return j;
}

nlohmann::json poseJson(const Pose& p) {
  // Roll-pitch-yaw as in the config format: R = RotZ(yaw) RotY(pitch) RotX(roll).
  const Eigen::Matrix3d r = p.linear();
  const double pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  const double roll = std::atan2(r(2, 1), r(2, 2));
  const double yaw = std::atan2(r(1, 0), r(0, 0));
  return {{"x", p.translation().x()}, {"y", p.translation().y()}, {"z", p.translation().z()},
          {"roll", radToDeg(roll)},   {"pitch", radToDeg(pitch)},  {"yaw", radToDeg(yaw)}};
}

}  // namespace

int runJog(int argc, char** argv) {
  std::string configName = "sers-8dof", frameName = "base", limitsName = "stop", modelName = "exact", csvPath;
  std::vector<double> rate(6, 0.0), realStart, virtualStart;
  bool untilStop = false, haveDuration = false;
  double duration = 0.0, dt = 0.01;
  NullspaceSettings nullspace;
  try {
    for (int a = 1; a < argc; ++a) {
      const std::string opt = argv[a];
      auto value = [&]() -> std::string {
        if (a + 1 >= argc) throw BadArgument("missing value for " + opt);
        return argv[++a];
      };
      if (opt == "--config") configName = value();
      else if (opt == "--frame") {
        frameName = value();
        if (frameName != "base" && frameName != "tool") throw BadArgument("bad value for --frame: '" + frameName + "' (base or tool)");
      } else if (opt == "--rate") {
        rate = parseList(opt, value());
        if (rate.size() != 6) throw BadArgument("bad value for --rate: expected 6 values vx,vy,vz,wx,wy,wz");
      } else if (opt == "--until-stop") untilStop = true;
      else if (opt == "--duration") {
        duration = parseNumber(opt, value());
        if (!(duration > 0.0)) throw BadArgument("bad value for --duration: must be positive");
        haveDuration = true;
      } else if (opt == "--limits") {
        limitsName = value();
        if (limitsName != "stop" && limitsName != "scale" && limitsName != "sns")
          throw BadArgument("bad value for --limits: '" + limitsName + "' (stop, scale or sns)");
      } else if (opt == "--model") {
        modelName = value();
        if (modelName != "paper" && modelName != "exact") throw BadArgument("bad value for --model: '" + modelName + "' (paper or exact)");
      } else if (opt == "--dt") {
        dt = parseNumber(opt, value());
        if (!(dt > 0.0) || dt > 1.0) throw BadArgument("bad value for --dt: must be in (0, 1] s");
      } else if (opt == "--csv") csvPath = value();
      else if (opt == "--real") realStart = parseList(opt, value());
      else if (opt == "--virtual") virtualStart = parseList(opt, value());
      else if (opt == "--nullspace") parseNullspace(value(), nullspace);
      else if (opt == "--help" || opt == "-h") {
        std::cout << kUsage << "\n";
        return 0;
      } else throw BadArgument("unknown option " + opt);
    }
    if (!untilStop && !haveDuration) throw BadArgument("missing --until-stop or --duration");
    if (!realStart.empty() && !virtualStart.empty()) throw BadArgument("bad value for --virtual: give --real or --virtual, not both");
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
  ControllerSettings settings = modelName == "paper" ? ControllerSettings::paper() : ControllerSettings{};
  settings.limits.mode = limitsName == "stop" ? LimitMode::Stop : limitsName == "scale" ? LimitMode::Scale : LimitMode::Sns;
  settings.nullspace = nullspace;
  std::unique_ptr<ResolvedRateController> ctl;
  try {
    ctl = std::make_unique<ResolvedRateController>(*m, settings);
    KinematicsStatus st = KinematicsStatus::Ok;
    if (!realStart.empty()) st = ctl->resetFromReal(toCore(realStart, m->realDof(), realAngle, *m, "--real"));
    else if (!virtualStart.empty()) st = ctl->reset(toCore(virtualStart, m->virtualDof(), virtualAngle, *m, "--virtual"));
    if (st != KinematicsStatus::Ok) {
      std::cerr << "vgt-sim jog: bad value for " << (realStart.empty() ? "--virtual" : "--real") << ": " << toString(st) << "\n";
      return 2;
    }
  } catch (const BadArgument& e) {
    std::cerr << "vgt-sim jog: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "vgt-sim jog: " << e.what() << "\n";
    return 1;
  }

  std::ofstream csv;
  const auto& vn = m->virtualNames();
  const auto& rn = m->realNames();
  auto csvRow = [&](double t, const StepResult& r) {
    csv << t;
    for (int i = 0; i < m->virtualDof(); ++i) csv << ',' << (m->virtualIsAngle(i) ? radToDeg(r.phi[i]) : r.phi[i]);
    for (int i = 0; i < m->realDof(); ++i) csv << ',' << (m->realIsAngle(i) ? radToDeg(r.real[i]) : r.real[i]);
    csv << ',' << r.pose.translation().x() << ',' << r.pose.translation().y() << ',' << r.pose.translation().z() << '\n';
  };
  if (!csvPath.empty()) {
    csv.open(csvPath);
    if (!csv) {
      std::cerr << "vgt-sim jog: bad value for --csv: cannot write '" << csvPath << "'\n";
      return 2;
    }
    csv.precision(10);
    // Columns: t, phi.<virtual joint>, L.<real joint>, P.x/y/z; angles in degrees.
    csv << "t";
    for (const auto& n : vn) csv << ",phi." << n;
    for (const auto& n : rn) csv << ",L." << n;
    csv << ",P.x,P.y,P.z\n";
  }

  Twist command;
  for (int k = 0; k < 6; ++k) command[k] = k < 3 ? rate[static_cast<std::size_t>(k)] : degToRad(rate[static_cast<std::size_t>(k)]);
  const ControlFrame frame = frameName == "tool" ? ControlFrame::tool() : ControlFrame::base();
  // --until-stop without --duration still ends: after ten simulated minutes.
  const double tMax = haveDuration ? duration : 600.0;
  const long maxSteps = static_cast<long>(std::ceil(tMax / dt - 1e-9));
  double t = 0.0, travel = 0.0;
  if (csv.is_open()) csvRow(t, ctl->state());
  std::string stopReason = haveDuration ? "duration" : "timeout";
  std::string limit;
  for (long k = 0; k < maxSteps; ++k) {
    const Eigen::Vector3d before = ctl->state().pose.translation();
    const StepResult& r = ctl->stepCartesian(command, frame, dt);
    const bool stop = r.stopReason != StopReason::None;
    // t_end is the time of the last step that moved: a blocked step takes no time.
    if (r.moved || !stop) {
      t += dt;
      travel += (r.pose.translation() - before).norm();
      if (csv.is_open()) csvRow(t, r);
    }
    if (stop) limit = ctl->limitLabel(r);
    if (stop && untilStop) {
      stopReason = toString(r.stopReason);
      break;
    }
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
  std::cout << out.dump(2) << "\n";
  return 0;
}

}  // namespace vgt::cli
