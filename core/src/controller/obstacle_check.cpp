#include "vgt/controller/obstacle_check.hpp"

#include <cstdio>

namespace vgt {

std::vector<ObstacleContact> obstaclesHoldingTruss(const Manipulator& m, const JointVector& phi,
                                                   const ObstacleSet& set) {
  std::vector<ObstacleContact> out;
  if (set.obstacles.empty()) return out;
  const TrussGeometry g = m.geometry(phi);
  for (std::size_t o = 0; o < set.obstacles.size(); ++o) {
    const TrussMember* deepest = nullptr;
    double dmin = 0.0;
    for (const TrussMember& mem : g.members) {
      const double d =
          distanceToObstacle(set.obstacles[o], g.nodes[static_cast<std::size_t>(mem.a)],
                             g.nodes[static_cast<std::size_t>(mem.b)]);
      if (d <= 0.0 && (!deepest || d < dmin)) {
        deepest = &mem;
        dmin = d;
      }
    }
    if (!deepest) continue;
    ObstacleContact c;
    c.obstacle = o;
    c.obstacleName = o < set.names.size() ? set.names[o] : "obstacle " + std::to_string(o + 1);
    c.member =
        deepest->kind == MemberKind::Actuator && deepest->realIndex >= 0
            ? m.realNames()[static_cast<std::size_t>(deepest->realIndex)]
            : std::string(deepest->kind == MemberKind::Node ? "node member " : "rigid member ") +
                  std::to_string(deepest->a) + "-" + std::to_string(deepest->b);
    c.distance = dmin;
    out.push_back(std::move(c));
  }
  return out;
}

std::string describeContacts(const std::vector<ObstacleContact>& contacts) {
  if (contacts.empty()) return {};
  const ObstacleContact& c = contacts.front();
  char depth[32];
  std::snprintf(depth, sizeof depth, "%.3g", -c.distance);
  std::string s = "obstacle '" + c.obstacleName + "' holds " + c.member + " at the start (" +
                  depth + " in inside)";
  if (contacts.size() > 1)
    s += ", and " + std::to_string(contacts.size() - 1) + " more obstacle(s) hold the truss";
  return s;
}

}  // namespace vgt
