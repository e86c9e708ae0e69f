#include "vgt/controller/clearance.hpp"

namespace vgt {

Clearance trussClearance(const TrussGeometry& truss, const std::vector<Obstacle>& obstacles,
                         std::vector<double>* perMember) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  Clearance nearest;
  if (perMember) perMember->assign(truss.members.size(), inf);
  for (std::size_t k = 0; k < truss.members.size(); ++k) {
    const TrussMember& mem = truss.members[k];
    const Eigen::Vector3d& a = truss.nodes[static_cast<std::size_t>(mem.a)];
    const Eigen::Vector3d& b = truss.nodes[static_cast<std::size_t>(mem.b)];
    for (std::size_t o = 0; o < obstacles.size(); ++o) {
      const double d = distanceToObstacle(obstacles[o], a, b);
      if (perMember && d < (*perMember)[k]) (*perMember)[k] = d;
      if (d < nearest.distance) {
        nearest.distance = d;
        nearest.member = static_cast<int>(k);
        nearest.obstacle = static_cast<int>(o);
      }
    }
  }
  return nearest;
}

Clearance trussClearance(const Manipulator& m, const JointVector& phi,
                         const std::vector<Obstacle>& obstacles) {
  if (obstacles.empty()) return {};
  return trussClearance(m.geometry(phi), obstacles);
}

std::string memberName(const Manipulator& m, const TrussGeometry& truss, int member) {
  if (member < 0 || static_cast<std::size_t>(member) >= truss.members.size()) return "no member";
  const TrussMember& mem = truss.members[static_cast<std::size_t>(member)];
  // Node indices local to the element, as its own truss() numbers them.
  int firstNode = 0;
  bool seen = false;
  for (const TrussMember& other : truss.members)
    if (other.element == mem.element) {
      const int low = std::min(other.a, other.b);
      firstNode = seen ? std::min(firstNode, low) : low;
      seen = true;
    }
  std::string owner = "member";
  if (mem.element >= 0 && static_cast<std::size_t>(mem.element) < m.elements().size()) {
    int module = 0;
    for (int e = 0; e <= mem.element; ++e) {
      const ChainElement& el = *m.elements()[static_cast<std::size_t>(e)];
      if (el.realCount() > 1) ++module;  // a truss module: several actuators
    }
    const ChainElement& el = *m.elements()[static_cast<std::size_t>(mem.element)];
    owner = el.realCount() > 1 ? "module " + std::to_string(module) : el.name();
  }
  if (mem.kind == MemberKind::Actuator && mem.realIndex >= 0 &&
      static_cast<std::size_t>(mem.realIndex) < m.realNames().size())
    return owner + " batten " + m.realNames()[static_cast<std::size_t>(mem.realIndex)];
  const std::string nodes =
      std::to_string(mem.a - firstNode) + "-" + std::to_string(mem.b - firstNode);
  if (mem.kind == MemberKind::Node) return owner + " node member " + nodes;
  return owner + (owner == "member" ? " " : " rigid member ") + nodes;
}

}  // namespace vgt
