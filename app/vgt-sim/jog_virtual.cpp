#include "jog_virtual.hpp"

#include "cli.hpp"
#include "jog_checks.hpp"
#include "jog_report.hpp"
#include "jog_trace.hpp"

#include "vgt/controller/resolved_rate_controller.hpp"

#include <algorithm>
#include <iostream>
#include <memory>
#include <optional>

namespace vgt::cli {

namespace {

// The controller at the start of the run, or UsageError naming the option that gave it.
std::unique_ptr<ResolvedRateController> startController(const JogOptions& o, const Manipulator& m,
                                                        const ControllerSettings& settings,
                                                        const ObstacleSet& obstacles) {
  auto ctl = std::make_unique<ResolvedRateController>(m, settings);
  KinematicsStatus st = KinematicsStatus::Ok;
  if (!o.realStart.empty())
    st = ctl->resetFromReal(realFromDisplay(m, o.realStart, "--real"));
  else if (!o.virtualStart.empty())
    st = ctl->reset(virtualFromDisplay(m, o.virtualStart, "--virtual"));
  const std::string option = !o.realStart.empty()      ? "--real"
                             : !o.virtualStart.empty() ? "--virtual"
                                                       : "--config";
  if (st != KinematicsStatus::Ok)
    throw UsageError("bad value for " + option + ": " + std::string(toString(st)));
  checkJogStart(m, ctl->state().phi, ctl->state().real, option, obstacles);
  return ctl;
}

}  // namespace

int runVirtualTime(const JogOptions& o, const Manipulator& m, const ControllerSettings& settings,
                   const ObstacleSet& obstacles, const Twist& command) {
  std::unique_ptr<ResolvedRateController> ctl;
  try {
    ctl = startController(o, m, settings, obstacles);
  } catch (const UsageError& e) {
    std::cerr << "vgt-sim jog: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "vgt-sim jog: " << e.what() << "\n";
    return 1;
  }
  std::optional<JogTrace> trace;
  if (!o.csvPath.empty()) {
    trace.emplace(m, o.csvPath);
    if (!trace->ok()) {
      std::cerr << "vgt-sim jog: bad value for --csv: " << trace->error() << "\n";
      return 2;
    }
    const StepResult& s = ctl->state();
    trace->row(0.0, s.phi, s.real, s.pose.translation());
  }

  const ControlFrame frame = o.frame == "tool" ? ControlFrame::tool() : ControlFrame::base();
  JogOutcome outcome;
  // --until-stop without --duration still ends: after ten simulated minutes (jogSteps).
  outcome.stopReason = o.haveDuration ? "duration" : "timeout";
  const bool watchObstacles = !settings.obstacles.empty();
  // Over the whole run: how close the truss came to an obstacle, and which pair.
  Clearance smallest = ctl->state().clearance;
  StepStatus clearanceStop;
  for (long k = 0; k < o.maxSteps; ++k) {
    const Eigen::Vector3d before = ctl->state().pose.translation();
    const StepResult& r = ctl->stepCartesian(command, frame, o.dt);
    const bool stop = r.status.code != StepCode::Ok;
    // t_end is the time of the last step that moved: a blocked step takes no time.
    if (r.moved || !stop) {
      ++outcome.movedSteps;
      outcome.travel += (r.pose.translation() - before).norm();
      if (trace)
        trace->row(static_cast<double>(outcome.movedSteps) * o.dt, r.phi, r.real,
                   r.pose.translation());
    }
    if (stop) outcome.limit = ctl->limitLabel(r);
    if (r.status.code == StepCode::Clearance) clearanceStop = r.status;
    if (r.clearance.distance < smallest.distance) smallest = r.clearance;
    if (stop && o.untilStop) {
      outcome.stopReason = toString(r.status.code);
      break;
    }
  }
  if (trace && !trace->commit()) {
    std::cerr << "vgt-sim jog: --csv: " << trace->error() << "\n";
    return 1;
  }
  nlohmann::json out = jogReport(o, m, outcome, ctl->state());
  if (watchObstacles) {
    out["obstacle_distance"] = ctl->state().clearance.distance;
    out["obstacle_distance_min"] = smallest.distance;
    addClearanceReport(out, m, ctl->state().phi, obstacles, settings.clearance, smallest,
                       clearanceStop);
  }
  std::cout << out.dump(2) << "\n";
  return 0;
}

}  // namespace vgt::cli
