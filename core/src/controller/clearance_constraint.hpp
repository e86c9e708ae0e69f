#pragma once
// The hard minimum clearance between the real truss members and the obstacles
// (ControllerSettings::clearance) as an inequality on the step: d_m(Phi + dt dPhi) >= clearance
// for every member m that is not already closer, and no member that is closer comes closer.
// The exact check of the commit is the last word in every limit mode; the rows built here
// (d_m and its gradient dd_m/dPhi by forward differences) let scale slow down in the band
// above the clearance and sns saturate the constraint in the null space.
//
// Per-member distances come from ObstacleObjective::clearance (the same distance code as the
// objective), into buffers sized with the controller: nothing here allocates.

#include "vgt/controller/clearance.hpp"
#include "vgt/types.hpp"

#include <array>
#include <vector>

namespace vgt::detail {

struct StepContext;
struct ControllerData;
class ObstacleObjective;

// Members within the band whose rows a step builds at most: the nearest first. Members that
// Phi does not move (a fixed base section) cannot come closer and get no row.
inline constexpr int kMaxClearanceRows = 12;
// Where the first-order predictions of scale and sns aim: this far above the clearance, so
// that the curvature of d(Phi) over one step does not take the exact check below it.
inline constexpr double kClearanceAim = 1e-3;  // in

struct ClearanceRow {
  int member = -1;
  int obstacle = -1;
  double distance = 0.0;  // d_m at the present Phi
  double lo = 0.0;        // the lowest admissible rate dd_m/dt this step
  JointVector gradient;   // dd_m/dPhi
};

struct ClearanceWorkspace {
  explicit ClearanceWorkspace(std::size_t members)
      : current(members),
        trial(members),
        currentObstacle(members),
        trialObstacle(members),
        candidate(members) {}
  // Each member's distance to its nearest obstacle, and which, at the present Phi and at the
  // trial Phi of the commit.
  std::vector<double> current, trial;
  std::vector<int> currentObstacle, trialObstacle;
  std::vector<int> candidate;  // members within the band this step
  Clearance nearestTrial;
  std::array<ClearanceRow, kMaxClearanceRows> rows;
  int rowCount = 0;
  // sns: which rows are held at their bound, and the orthonormal basis of their directions
  // within the actuators' projector.
  std::array<char, kMaxClearanceRows> active{}, inBasis{};
  std::array<JointVector, kMaxClearanceRows> basis;
  JointVector probe;  // Phi of a finite difference
};

// The present Phi's per-member distances and result.clearance (after reset and setSettings).
void measureClearance(ControllerData& d, const ControllerSettings& settings);
// After the commit accepted the trial: its distances become the present ones.
void acceptClearance(ControllerData& d);
// Whether the trial Phi of the commit keeps the clearance (measuring it for acceptClearance);
// false with result.status = Clearance, member and obstacle when it does not.
bool trialKeepsClearance(ControllerData& d, const ControllerSettings& settings);
// The rows of the members within `band` of the clearance at the present Phi, with their
// gradients and rate bounds for a step of dt. Their count.
int buildClearanceRows(StepContext& c, double band, double dt);
// Scale: slow down inside the band above the clearance (LimitSettings::clearanceBand) and
// shorten the step to end on it. False when the step cannot move (status Clearance).
bool scaleForClearance(StepContext& c, double dt, double& scale);

}  // namespace vgt::detail
