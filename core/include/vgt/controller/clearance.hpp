#pragma once
// The clearance of the real truss to the cell: the smallest distance between a truss member
// and an obstacle, which member and which obstacle, and how a person names them. For
// readouts, colours and checks outside the control step (these functions allocate through
// Manipulator::geometry); the step keeps its own allocation-free measure.

#include "vgt/controller/settings.hpp"
#include "vgt/manipulator.hpp"

#include <limits>
#include <string>
#include <vector>

namespace vgt {

struct Clearance {
  double distance = std::numeric_limits<double>::infinity();  // in; negative: inside
  int member = -1;    // index into the TrussGeometry's members; -1: no obstacle or no truss
  int obstacle = -1;  // index into the obstacles
  bool valid() const { return member >= 0 && obstacle >= 0; }
};

// The nearest member-obstacle pair of `truss`. `perMember`, when given, receives each
// member's distance to its nearest obstacle (infinity without obstacles), index for index.
Clearance trussClearance(const TrussGeometry& truss, const std::vector<Obstacle>& obstacles,
                         std::vector<double>* perMember = nullptr);

// The same at virtual joints `phi` of `m` (an unassemblable configuration has no members:
// the result is not valid).
Clearance trussClearance(const Manipulator& m, const JointVector& phi,
                         const std::vector<Obstacle>& obstacles);

// "module 2 batten L22", "module 1 rigid member 3-7", "H1 member 0-1": the member as the
// operator finds it on the machine (modules counted from 1 along the chain, node indices of
// the element's own truss).
std::string memberName(const Manipulator& m, const TrussGeometry& truss, int member);

}  // namespace vgt
