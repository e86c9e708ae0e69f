#include "vgt/runtime/clearance_guard.hpp"

#include "controller/obstacle_objective.hpp"

#include <cstdio>
#include <string>
#include <utility>

namespace vgt {

namespace {
// A decrease by no more than rounding is not one (as in the controller's exact check).
constexpr double kRoundingSlack = 1e-9;  // in
}  // namespace

ClearanceGuard::ClearanceGuard(const Manipulator& manipulator, const ObstacleSet& cell,
                               double clearance)
    : manipulator_(manipulator),
      cell_(cell),
      clearance_(clearance),
      truss_(std::make_unique<detail::ObstacleObjective>(manipulator)) {
  for (std::size_t k = cell_.names.size(); k < cell_.obstacles.size(); ++k)
    cell_.names.push_back("obstacle " + std::to_string(k + 1));
  truss_->configure(cell_.obstacles);
  const std::size_t members = truss_->memberCapacity();
  reference_.resize(members);
  trial_.resize(members);
  referenceObstacle_.resize(members);
  trialObstacle_.resize(members);
  // Member indices are the geometry's at every configuration: name them once, here.
  const JointVector phi = manipulator_.neutralVirtual();
  const TrussGeometry g = manipulator_.geometry(phi);
  for (std::size_t k = 0; k < members; ++k)
    memberNames_.push_back(memberName(manipulator_, g, static_cast<int>(k)));
  guess_ = phi;
}

ClearanceGuard::~ClearanceGuard() = default;

bool ClearanceGuard::measure(const JointVector& real, std::vector<double>& into,
                             std::vector<int>& obstacle) {
  if (!manipulator_.realToVirtual(real, phi_, &guess_).ok()) return false;
  return truss_->clearance(phi_, clearance_, into.data(), obstacle.data(), trialNearest_) >= 0;
}

void ClearanceGuard::rebase(const JointVector& real) {
  haveReference_ = measure(real, reference_, referenceObstacle_);
  if (haveReference_) {
    guess_ = phi_;
    nearest_ = trialNearest_;
  }
}

bool ClearanceGuard::admits(const JointVector& real, char* why, std::size_t n) {
  if (!measure(real, trial_, trialObstacle_)) {
    std::snprintf(why, n,
                  "command refused: the truss cannot be assembled there to check the "
                  "clearance");
    return false;
  }
  int worst = -1;
  for (std::size_t k = 0; k < trial_.size(); ++k) {
    const double before = haveReference_ ? reference_[k] : clearance_;
    if (trial_[k] < clearance_ && trial_[k] < before - kRoundingSlack &&
        (worst < 0 || trial_[k] < trial_[static_cast<std::size_t>(worst)]))
      worst = static_cast<int>(k);
  }
  if (worst < 0) return true;
  const auto w = static_cast<std::size_t>(worst);
  const int o = trialObstacle_[w];
  std::snprintf(why, n, "command refused: %s would be %.3f in from '%s' (clearance %.3f in)",
                w < memberNames_.size() ? memberNames_[w].c_str() : "a member", trial_[w],
                o >= 0 ? cell_.names[static_cast<std::size_t>(o)].c_str() : "?", clearance_);
  return false;
}

void ClearanceGuard::accept() {
  std::swap(reference_, trial_);  // the buffers, not their contents: no allocation
  std::swap(referenceObstacle_, trialObstacle_);
  haveReference_ = true;
  guess_ = phi_;
  nearest_ = trialNearest_;
}

}  // namespace vgt
