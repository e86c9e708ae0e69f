// The clearance readout's helpers: the nearest member-obstacle pair of the real truss, each
// member's distance, and the names a person reads, checked against distances computed here
// from the members' end points.
#include "vgt/config.hpp"
#include "vgt/controller/clearance.hpp"
#include "vgt/controller/resolved_rate_controller.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

using namespace vgt;

namespace {

const Manipulator& sers() {
  static const std::unique_ptr<Manipulator> m = loadManipulator("sers-8dof");
  return *m;
}

// The controller's start configuration (the paper's Sec. 4.1 start).
JointVector start() {
  const ResolvedRateController c(sers());
  return c.state().phi;
}

}  // namespace

TEST(Clearance, NearestPairIsTheSmallestSphereDistanceOverAllMembers) {
  const TrussGeometry g = sers().geometry(start());
  ASSERT_FALSE(g.members.empty());
  // A sphere centred on the middle of the last batten, radius 1: that member touches it at
  // depth 1 (its distance is -1), and no other member can be closer than that.
  int batten = -1;
  for (std::size_t k = 0; k < g.members.size(); ++k)
    if (g.members[k].kind == MemberKind::Actuator) batten = static_cast<int>(k);
  ASSERT_GE(batten, 0);
  const TrussMember& mem = g.members[static_cast<std::size_t>(batten)];
  const Eigen::Vector3d mid =
      0.5 * (g.nodes[static_cast<std::size_t>(mem.a)] + g.nodes[static_cast<std::size_t>(mem.b)]);
  const Eigen::Vector3d far(1000, 1000, 1000);
  std::vector<Obstacle> cell{SphereObstacle{far, 1.0}, SphereObstacle{mid, 1.0}};
  std::vector<double> per;
  const Clearance c = trussClearance(g, cell, &per);
  ASSERT_TRUE(c.valid());
  EXPECT_EQ(c.obstacle, 1);
  EXPECT_NEAR(c.distance, -1.0, 1e-9);
  ASSERT_EQ(per.size(), g.members.size());
  // Each member's distance, by hand: the closest point of the segment to the centre.
  for (std::size_t k = 0; k < g.members.size(); ++k) {
    const Eigen::Vector3d a = g.nodes[static_cast<std::size_t>(g.members[k].a)];
    const Eigen::Vector3d b = g.nodes[static_cast<std::size_t>(g.members[k].b)];
    double best = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& centre : {far, mid}) {
      const double t = std::clamp((centre - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
      best = std::min(best, (a + t * (b - a) - centre).norm() - 1.0);
    }
    EXPECT_NEAR(per[k], best, 1e-9) << k;
    EXPECT_GE(per[k], c.distance);
  }
  EXPECT_EQ(memberName(sers(), g, c.member).rfind("module 2 batten L", 0), 0U)
      << memberName(sers(), g, c.member);
}

TEST(Clearance, NamesEveryMemberByItsModuleAndNoObstacleIsNoPair) {
  const TrussGeometry g = sers().geometry(start());
  int battens1 = 0, battens2 = 0;
  for (std::size_t k = 0; k < g.members.size(); ++k) {
    const std::string n = memberName(sers(), g, static_cast<int>(k));
    EXPECT_FALSE(n.empty());
    if (n.rfind("module 1 batten L", 0) == 0) ++battens1;
    if (n.rfind("module 2 batten L", 0) == 0) ++battens2;
  }
  EXPECT_EQ(battens1, 3);  // three battens move each module
  EXPECT_EQ(battens2, 3);
  EXPECT_EQ(memberName(sers(), g, -1), "no member");
  const Clearance none = trussClearance(g, {});
  EXPECT_FALSE(none.valid());
  EXPECT_TRUE(std::isinf(none.distance));
}
