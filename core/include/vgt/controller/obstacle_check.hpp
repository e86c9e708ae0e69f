#pragma once
// Obstacles that already hold the truss: at a given configuration, every obstacle whose
// surface a real truss member touches or enters. A jog that starts there cannot get out by
// the obstacle objective (its gradient is meant to keep members away, not to pull them out
// of a solid), so the programs that know the start configuration refuse it by name.
#include "vgt/controller/obstacle_file.hpp"
#include "vgt/manipulator.hpp"

#include <string>
#include <vector>

namespace vgt {

struct ObstacleContact {
  std::size_t obstacle;  // index into the set
  std::string obstacleName;
  std::string member;  // "L11" for an actuator, else "rigid member 4-9" (node indices)
  double distance;     // in; <= 0: touching or inside
};

// Every obstacle that a member of the truss at `phi` touches (distance <= 0), with the
// member deepest inside it; empty when the truss is clear. One entry per obstacle.
std::vector<ObstacleContact> obstaclesHoldingTruss(const Manipulator& m, const JointVector& phi,
                                                   const ObstacleSet& set);

// "obstacle 'tank' holds L11 at the start (0.42 in inside)" for the first contact, and how many
// more there are; empty when there is none.
std::string describeContacts(const std::vector<ObstacleContact>& contacts);

}  // namespace vgt
