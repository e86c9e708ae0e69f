#pragma once
// `vgt-sim jog` through vgt::Runtime (--backend can, or --realtime): the runtime's control
// thread at the period --dt, a backend made by name, the deadman held as an operator holds
// the button. jog.cpp parses the options and runs the virtual-time jog.
#include "vgt/controller/controller.hpp"
#include "vgt/manipulator.hpp"
#include "vgt/runtime/backend_registry.hpp"
#include "vgt/runtime/control_law.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace vgt::cli {

// What a run through the runtime needs besides the controller's settings.
struct RuntimeRun {
  std::string backend, csvPath;
  BackendOptions options;  // the description, the period, the backend's own parameters
  double dt = 0.01;
  bool untilStop = false, haveDuration = false;
  long maxSteps = 0;
  Twist command = Twist::Zero();
  ControlFrame frame;
  std::string modelName, limitsName, frameName;
};

// Runs the jog; prints its JSON on stdout. The exit code: 0, 1 when the backend fails, 2 for a
// bad --csv.
int runThroughRuntime(const RuntimeRun& run, const Manipulator& m,
                      const ControllerSettings& settings);

// The JSON of joints by name (degrees for angles) and of a pose (x, y, z, roll, pitch, yaw),
// as both runs print them.
inline bool virtualAngle(const Manipulator& m, int i) {
  return m.virtualIsAngle(i);
}
inline bool realAngle(const Manipulator& m, int i) {
  return m.realIsAngle(i);
}
inline nlohmann::json jointsJson(const JointVector& v, const std::vector<std::string>& names,
                                 bool (*isAngle)(const Manipulator&, int), const Manipulator& m) {
  nlohmann::json j = nlohmann::json::object();
  for (int i = 0; i < v.size(); ++i)
    j[names[static_cast<std::size_t>(i)]] = isAngle(m, i) ? radToDeg(v[i]) : v[i];
  return j;
}

inline nlohmann::json poseJson(const Pose& p) {
  // Roll-pitch-yaw as in the config format: R = RotZ(yaw) RotY(pitch) RotX(roll).
  const Eigen::Matrix3d r = p.linear();
  const double pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  const double roll = std::atan2(r(2, 1), r(2, 2));
  const double yaw = std::atan2(r(1, 0), r(0, 0));
  return {{"x", p.translation().x()}, {"y", p.translation().y()}, {"z", p.translation().z()},
          {"roll", radToDeg(roll)},   {"pitch", radToDeg(pitch)}, {"yaw", radToDeg(yaw)}};
}

}  // namespace vgt::cli
