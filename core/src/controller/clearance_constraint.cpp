#include "controller/clearance_constraint.hpp"

#include "controller/controller_data.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace vgt::detail {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A member already closer than the clearance may move as long as it does not come closer;
// a decrease by no more than rounding is not one.
constexpr double kRoundingSlack = 1e-9;  // in

// Forward-difference step in Phi (in or rad): large enough that the box distance's
// golden-section tolerance does not swamp the quotient, small against the truss's curvature.
constexpr double kDifferenceStep = 1e-5;

// Members farther than this may carry a lower bound of their distance: the check needs them
// exact only below the clearance, the rows only inside the band.
double exactBelow(const ControllerSettings& s) {
  return s.clearance + std::max(s.limits.clearanceBand, 0.0);
}

}  // namespace

void measureClearance(ControllerData& d, const ControllerSettings& s) {
  ClearanceWorkspace& w = d.clearance;
  if (s.obstacles.empty()) {
    std::fill(w.current.begin(), w.current.end(), kInf);
    std::fill(w.currentObstacle.begin(), w.currentObstacle.end(), -1);
    d.result.clearance = Clearance{};
    return;
  }
  d.obstacles.clearance(d.result.phi, exactBelow(s), w.current.data(), w.currentObstacle.data(),
                        d.result.clearance);
}

void acceptClearance(ControllerData& d) {
  ClearanceWorkspace& w = d.clearance;
  std::swap(w.current, w.trial);  // swaps the buffers, not their contents: no allocation
  std::swap(w.currentObstacle, w.trialObstacle);
  d.result.clearance = w.nearestTrial;
}

bool trialKeepsClearance(ControllerData& d, const ControllerSettings& s) {
  ClearanceWorkspace& w = d.clearance;
  if (s.obstacles.empty()) {
    std::fill(w.trial.begin(), w.trial.end(), kInf);
    std::fill(w.trialObstacle.begin(), w.trialObstacle.end(), -1);
    w.nearestTrial = Clearance{};
    return true;
  }
  const int count = d.obstacles.clearance(d.phiTrial, exactBelow(s), w.trial.data(),
                                          w.trialObstacle.data(), w.nearestTrial);
  int worst = -1;
  for (int m = 0; m < count; ++m) {
    const auto k = static_cast<std::size_t>(m);
    if (w.trial[k] < s.clearance && w.trial[k] < w.current[k] - kRoundingSlack &&
        (worst < 0 || w.trial[k] < w.trial[static_cast<std::size_t>(worst)]))
      worst = m;
  }
  if (worst < 0) return true;
  StepStatus& st = d.result.status;
  st.code = StepCode::Clearance;
  st.member = worst;
  st.obstacle = w.trialObstacle[static_cast<std::size_t>(worst)];
  return false;
}

int buildClearanceRows(StepContext& c, double band, double dt) {
  ControllerData& d = c.data;
  ClearanceWorkspace& w = d.clearance;
  const ControllerSettings& s = c.settings;
  w.rowCount = 0;
  w.active.fill(0);
  w.inBasis.fill(0);
  if (s.obstacles.empty()) return 0;
  // The members within the band, each ranked by how many members within the band are nearer
  // the same obstacle: every obstacle's nearest members first, so that members resting in
  // one obstacle cannot crowd another obstacle's out of the rows. Nearest first within a rank.
  int candidates = 0;
  for (std::size_t m = 0; m < w.current.size(); ++m)
    if (w.current[m] < s.clearance + band && w.currentObstacle[m] >= 0)
      w.candidate[static_cast<std::size_t>(candidates++)] = static_cast<int>(m);
  for (int i = 0; i < candidates; ++i) {
    const auto mi = static_cast<std::size_t>(w.candidate[static_cast<std::size_t>(i)]);
    int rank = 0;
    for (int j = 0; j < candidates; ++j) {
      const auto mj = static_cast<std::size_t>(w.candidate[static_cast<std::size_t>(j)]);
      if (w.currentObstacle[mj] == w.currentObstacle[mi] &&
          (w.current[mj] < w.current[mi] || (w.current[mj] == w.current[mi] && mj < mi)))
        ++rank;
    }
    const double key = rank * 1e6 + w.current[mi];
    int at = w.rowCount;
    while (at > 0 && w.rows[static_cast<std::size_t>(at - 1)].lo > key) --at;
    if (at >= kMaxClearanceRows) continue;
    const int last = std::min(w.rowCount, kMaxClearanceRows - 1);
    for (int k = last; k > at; --k)
      w.rows[static_cast<std::size_t>(k)] = w.rows[static_cast<std::size_t>(k - 1)];
    ClearanceRow& row = w.rows[static_cast<std::size_t>(at)];
    row.member = static_cast<int>(mi);
    row.obstacle = w.currentObstacle[mi];
    row.distance = w.current[mi];
    row.lo = key;  // the sort key until the bound is set below
    w.rowCount = std::min(w.rowCount + 1, kMaxClearanceRows);
  }
  const int n = c.model.n;
  for (int r = 0; r < w.rowCount; ++r) {
    ClearanceRow& row = w.rows[static_cast<std::size_t>(r)];
    row.gradient.setZero(n);
    // Aim a little above the clearance; a member already inside may stay, not come closer.
    row.lo = row.distance >= s.clearance ? (s.clearance + kClearanceAim - row.distance) / dt : 0.0;
  }
  for (int j = 0; j < n && w.rowCount > 0; ++j) {
    w.probe = d.result.phi;
    w.probe[j] += kDifferenceStep;
    if (d.obstacles.members(w.probe) < 0) continue;  // no gradient across the edge of assembly
    for (int r = 0; r < w.rowCount; ++r) {
      ClearanceRow& row = w.rows[static_cast<std::size_t>(r)];
      row.gradient[j] =
          (d.obstacles.pairDistance(row.member, row.obstacle) - row.distance) / kDifferenceStep;
    }
  }
  // Rows that Phi does not move cannot be violated: dropped, so that the sns loop and the
  // scale factors see only the members that can come closer.
  int kept = 0;
  for (int r = 0; r < w.rowCount; ++r) {
    if (!(w.rows[static_cast<std::size_t>(r)].gradient.squaredNorm() > 1e-18)) continue;
    if (kept != r) w.rows[static_cast<std::size_t>(kept)] = w.rows[static_cast<std::size_t>(r)];
    ++kept;
  }
  w.rowCount = kept;
  return w.rowCount;
}

bool scaleForClearance(StepContext& c, double dt, double& scale) {
  ControllerData& d = c.data;
  const ControllerSettings& s = c.settings;
  const double band = s.limits.clearanceBand;
  const int rows = buildClearanceRows(c, std::max(band, 0.0), dt);
  if (rows == 0) return true;
  ClearanceWorkspace& w = d.clearance;
  // Slow down while a member approaches inside the band, as next to a joint limit.
  double slow = 1.0;
  for (int r = 0; r < rows; ++r) {
    const ClearanceRow& row = w.rows[static_cast<std::size_t>(r)];
    const double gap = row.distance - s.clearance;
    if (row.gradient.dot(d.dPhi) < 0.0 && band > 0.0 && gap < band)
      slow = std::min(slow, std::max(s.limits.minScale, std::max(gap, 0.0) / band));
  }
  d.dPhi *= slow;
  d.dReal *= slow;
  scale *= slow;
  // Then end the step on the clearance (first order; the commit checks the exact distance).
  double f = 1.0;
  int stopper = -1;
  for (int r = 0; r < rows; ++r) {
    const ClearanceRow& row = w.rows[static_cast<std::size_t>(r)];
    const double rate = row.gradient.dot(d.dPhi);
    if (rate >= 0.0) continue;
    const double gap = row.distance - s.clearance - kClearanceAim;
    const double fr = gap <= 0.0 ? 0.0 : std::min(1.0, gap / (-rate * dt));
    if (fr < f) {
      f = fr;
      stopper = r;
    }
  }
  if (stopper < 0) return true;
  const ClearanceRow& row = w.rows[static_cast<std::size_t>(stopper)];
  StepStatus& st = d.result.status;
  st.code = StepCode::Clearance;
  st.member = row.member;
  st.obstacle = row.obstacle;
  if (f * std::abs(row.gradient.dot(d.dPhi)) * dt < 1e-12) return false;  // on it: stop
  d.dPhi *= f;
  d.dReal *= f;
  scale *= f;
  return true;
}

}  // namespace vgt::detail
