#pragma once
// The ranges of `vgt-sim jog`'s options, checked before anything runs: a run is bounded in
// steps and time, its rates lie within the speed limits, and it starts inside the joint
// limits, clear of the obstacles. Each check throws UsageError naming the option.
#include "cli.hpp"

#include "vgt/controller/obstacle_file.hpp"
#include "vgt/manipulator.hpp"

#include <vector>

namespace vgt::cli {

// The control period of a virtual-time run, s. Below 0.1 ms the ten simulated minutes of
// --until-stop would be millions of steps; above 1 s the integration is meaningless.
inline constexpr double kMinJogDt = 1e-4;
inline constexpr double kMaxJogDt = 1.0;
inline constexpr double kMaxJogDuration = 3600.0;  // s
// --until-stop without --duration ends after this much control time at the latest.
inline constexpr double kUntilStopTime = 600.0;  // s
// No run takes more steps than this (about 10 s of host time for the controller).
inline constexpr long kMaxJogSteps = 1'000'000;

// The number of steps of a run (at least one), or UsageError for --dt and --duration.
long jogSteps(double dt, bool haveDuration, double duration);

// --rate (in/s and deg/s) against the default Cartesian speed limits (vgt::MotionLimits):
// the linear part's norm and the angular part's norm.
void checkJogRate(const std::vector<double>& rate);

// A null-space gain of --nullspace: in [0, kMaxNullspaceGain].
inline constexpr double kMaxNullspaceGain = 1000.0;
void checkNullspaceGain(const std::string& name, double k);

// The start configuration: every real joint within its limits (the real joints of --virtual
// through the module inverse kinematics), and no obstacle holding a truss member.
void checkJogStart(const Manipulator& m, const JointVector& phi, const JointVector& real,
                   const std::string& option, const ObstacleSet& obstacles);

}  // namespace vgt::cli
