#pragma once
// The minimum clearance in the runtime's final check (docs/safety.md): a commanded L whose
// truss has a member closer to an obstacle than the clearance, and closer than that member
// was at the previous command, is not sent. Moving a member away from an obstacle it is
// already too close to stays possible, as for a joint outside its limits.
//
// Built and configured outside the loop (it allocates there); admits(), accept() and
// rebase() run in the loop and allocate nothing. The runtime swaps a newly configured guard
// in between cycles (Runtime::setCell).

#include "vgt/controller/clearance.hpp"
#include "vgt/controller/obstacle_file.hpp"
#include "vgt/manipulator.hpp"

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace vgt {

namespace detail {
class ObstacleObjective;
}

class ClearanceGuard {
 public:
  ClearanceGuard(const Manipulator& manipulator, const ObstacleSet& cell, double clearance);
  ~ClearanceGuard();
  ClearanceGuard(const ClearanceGuard&) = delete;
  ClearanceGuard& operator=(const ClearanceGuard&) = delete;

  double clearance() const { return clearance_; }
  std::size_t obstacleCount() const { return cell_.obstacles.size(); }

  // Whether command `real` keeps the clearance; false with the reason in `why` ("command
  // refused: module 1 batten L21 would be 1.873 in from 'pipe' (clearance 2.000 in)").
  bool admits(const JointVector& real, char* why, std::size_t n);
  // The command admits() checked last was sent: its distances are the reference now.
  void accept();
  // The reference from `real` (the hold position at arm, the last command at a swap).
  void rebase(const JointVector& real);
  // The nearest pair at the last command checked.
  const Clearance& nearest() const { return nearest_; }

 private:
  // Each member's distance at `real` into `into`; false when the truss cannot be assembled.
  bool measure(const JointVector& real, std::vector<double>& into, std::vector<int>& obstacle);

  const Manipulator& manipulator_;
  ObstacleSet cell_;
  double clearance_;
  std::unique_ptr<detail::ObstacleObjective> truss_;
  std::vector<std::string> memberNames_;
  std::vector<double> reference_, trial_;
  std::vector<int> referenceObstacle_, trialObstacle_;
  JointVector phi_, guess_;
  bool haveReference_ = false;
  Clearance nearest_, trialNearest_;
};

}  // namespace vgt
