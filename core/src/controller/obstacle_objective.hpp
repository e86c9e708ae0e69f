#pragma once
// The obstacle objective's measure H = 1/2 sum over real truss members and obstacles of
// (influence - d)^2 inside the influence distance, and the smallest member-obstacle distance.
// The members come from the elements themselves (ChainElement::truss), the same ones the
// geometry draws. Buffers are sized by the constructor and configure(); measure() does not
// allocate.

#include "vgt/controller/clearance.hpp"
#include "vgt/controller/settings.hpp"
#include "vgt/manipulator.hpp"

#include <cstdint>
#include <vector>

namespace vgt::detail {

// Which obstacles measure() looks at: every one exactly (for the distance), or, in the step,
// only those whose bounding sphere comes within reach of a member (Mark: and remember which
// they are; Marked: only those remembered).
enum class ObstacleScan : std::uint8_t { Exact, Mark, Marked };

class ObstacleObjective {
 public:
  explicit ObstacleObjective(const Manipulator& manipulator);

  // The obstacles to measure against (kept by reference: the controller's settings).
  void configure(const std::vector<Obstacle>& obstacles);

  // H at phi for influence distance rho; infinity when the truss cannot be assembled there.
  // `minDistance` (may be null) receives the smallest distance of the obstacles looked at.
  double measure(const JointVector& phi, double rho, double* minDistance, ObstacleScan scan);

  // The hard clearance: each member's distance to its nearest obstacle and which one
  // (perMember/perObstacle, memberCapacity() entries; infinity and -1 without obstacles), and
  // the nearest pair, exact. A member's value is exact where it is below `exactBelow`; above,
  // it may be a lower bound (a bounding sphere, or for a box its separation along one of its
  // axes), which is all a check against a clearance below `exactBelow` needs. Returns the
  // member count, or -1 when the truss cannot be assembled at phi.
  int clearance(const JointVector& phi, double exactBelow, double* perMember, int* perObstacle,
                Clearance& nearest);

  // The members' end points in {B} at phi, kept for pairDistance(); their count, or -1.
  int members(const JointVector& phi);
  // The distance of member `member` (as the last members() built it) to obstacle `obstacle`.
  double pairDistance(int member, int obstacle) const;
  std::size_t memberCapacity() const { return segA_.size(); }

 private:
  const Manipulator& manipulator_;
  const std::vector<Obstacle>* obstacles_ = nullptr;
  std::vector<Pose> stepFrames_, elementFrames_;
  std::vector<Eigen::Vector3d> segA_, segB_;
  // Per obstacle: a bounding sphere (centre, radius), and whether it is near the truss this
  // step.
  std::vector<Eigen::Vector4d> bounds_;
  std::vector<Pose> boxInverse_;  // per obstacle: {B} to the box's axes (identity otherwise)
  std::vector<std::uint8_t> near_;
};

}  // namespace vgt::detail
