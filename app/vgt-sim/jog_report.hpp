#pragma once
// The JSON that `vgt-sim jog` prints, the part both runs share: the run's settings, how it
// ended and where the manipulator is. Joints by name, in degrees and inches; the pose of {P}
// in {B} as x, y, z (in) and roll, pitch, yaw (deg).
#include "jog_options.hpp"

#include "vgt/controller/resolved_rate_controller.hpp"
#include "vgt/manipulator.hpp"

#include "vgt/controller/clearance.hpp"
#include "vgt/controller/obstacle_file.hpp"

#include <nlohmann/json.hpp>

#include <string>

namespace vgt::cli {

// How a jog ended, measured the same way by both runs.
struct JogOutcome {
  long movedSteps = 0;     // steps that moved; t_end = movedSteps * dt
  std::string stopReason;  // duration, timeout, fault or the StepCode of the stop
  std::string limit;       // the limit that stopped it (the controller's label), or empty
  double travel = 0.0;     // path length of {P}, in
};

nlohmann::json poseJson(const Pose& pose);

// The clearance part of a run with obstacles: "clearance" (the setting), "smallest_clearance"
// (distance, member and obstacle by name) and "clearance_stop" (the pair a Clearance step
// named, or null).
void addClearanceReport(nlohmann::json& out, const Manipulator& m, const JointVector& phi,
                        const ObstacleSet& cell, double clearance, const Clearance& smallest,
                        const StepStatus& clearanceStop);

// `last`: the controller's state at the end.
nlohmann::json jogReport(const JogOptions& o, const Manipulator& m, const JogOutcome& outcome,
                         const StepResult& last);

}  // namespace vgt::cli
