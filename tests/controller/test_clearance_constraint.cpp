// The hard minimum clearance of every limit mode: jogs of {P} into a sphere, a box and a
// capsule placed in the path of a truss member, checked at every step against distances
// computed here (independent_distance.hpp) on the real truss members.
#include "independent_distance.hpp"
#include "vgt/config.hpp"
#include "vgt/controller/clearance.hpp"
#include "vgt/controller/resolved_rate_controller.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

using namespace vgt;

namespace {

const Manipulator& sers() {
  static const std::unique_ptr<Manipulator> m = loadManipulator("sers-8dof");
  return *m;
}

enum class Shape { Sphere, Box, Capsule };

// An obstacle as the test knows it, and the same one for the product.
struct Placed {
  Shape shape = Shape::Sphere;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  Eigen::Vector3d half = Eigen::Vector3d::Ones();
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  double radius = 1.0;

  double distance(const Eigen::Vector3d& p, const Eigen::Vector3d& q) const {
    switch (shape) {
      case Shape::Sphere:
        return independent::segmentMinimum(p, q, [&](const Eigen::Vector3d& x) {
          return independent::pointSphere(x, centre, radius);
        });
      case Shape::Box:
        return independent::segmentMinimum(p, q, [&](const Eigen::Vector3d& x) {
          return independent::pointBox(x, centre, axes, half);
        });
      case Shape::Capsule:
        break;
    }
    return independent::segmentMinimum(
        p, q, [&](const Eigen::Vector3d& x) { return independent::pointCapsule(x, a, b, radius); });
  }
  Obstacle product() const {
    switch (shape) {
      case Shape::Sphere:
        return SphereObstacle{centre, radius};
      case Shape::Box: {
        BoxObstacle box;
        box.pose.linear() = axes;
        box.pose.translation() = centre;
        box.halfExtents = half;
        return box;
      }
      case Shape::Capsule:
        break;
    }
    return CapsuleObstacle{a, b, radius};
  }
};

struct Nearest {
  double distance = std::numeric_limits<double>::infinity();
  int member = -1;
  int obstacle = -1;
};

// The nearest member-obstacle pair of the truss at phi, by the test's own distances.
Nearest nearest(const JointVector& phi, const std::vector<Placed>& cell) {
  const TrussGeometry g = sers().geometry(phi);
  Nearest n;
  for (std::size_t k = 0; k < g.members.size(); ++k) {
    const Eigen::Vector3d& p = g.nodes[static_cast<std::size_t>(g.members[k].a)];
    const Eigen::Vector3d& q = g.nodes[static_cast<std::size_t>(g.members[k].b)];
    for (std::size_t o = 0; o < cell.size(); ++o) {
      const double d = cell[o].distance(p, q);
      if (d < n.distance) n = {d, static_cast<int>(k), static_cast<int>(o)};
    }
  }
  return n;
}

double memberDistance(const JointVector& phi, int member, const Placed& obstacle) {
  const TrussGeometry g = sers().geometry(phi);
  const TrussMember& m = g.members[static_cast<std::size_t>(member)];
  return obstacle.distance(g.nodes[static_cast<std::size_t>(m.a)],
                           g.nodes[static_cast<std::size_t>(m.b)]);
}

Eigen::Vector3d midpoint(const JointVector& phi, int member) {
  const TrussGeometry g = sers().geometry(phi);
  const TrussMember& m = g.members[static_cast<std::size_t>(member)];
  return 0.5 * (g.nodes[static_cast<std::size_t>(m.a)] + g.nodes[static_cast<std::size_t>(m.b)]);
}

constexpr double kDt = 0.01;
const Twist kJog = (Twist() << 0, 0, 3, 0, 0, 0).finished();  // {P} up at 3 in/s

// The start of every run: one second of that jog from the description's start, where theta2
// is off its minimum, so that {P} may go down as well as up.
const JointVector& startPhi() {
  static const JointVector phi = [] {
    ResolvedRateController c(sers());
    for (int k = 0; k < 100; ++k) c.stepCartesian(kJog, ControlFrame::base(), kDt);
    return c.state().phi;
  }();
  return phi;
}

// The jog from startPhi() with no obstacles: the first-module batten that moves farthest, and
// its midpoint at every step. The obstacles are put where it passes.
struct Path {
  int member = -1;
  std::vector<Eigen::Vector3d> mid;
  Eigen::Vector3d direction(std::size_t k) const {
    return (mid[std::min(k + 1, mid.size() - 1)] - mid[k - 1]).normalized();
  }
};
const Path& firstModulePath() {
  static const Path path = [] {
    ResolvedRateController c(sers());
    c.reset(startPhi());
    std::vector<JointVector> phis{startPhi()};
    for (int k = 0; k < 600; ++k)
      phis.push_back(c.stepCartesian(kJog, ControlFrame::base(), kDt).phi);
    const TrussGeometry g = sers().geometry(startPhi());
    Path p;
    double farthest = 0.0;
    for (std::size_t k = 0; k < g.members.size(); ++k) {
      if (g.members[k].kind != MemberKind::Actuator) continue;
      const std::string nm = sers().realNames()[static_cast<std::size_t>(g.members[k].realIndex)];
      if (nm.size() != 3 || nm[2] != '1') continue;  // L11, L21, L31: module 1
      const double move =
          (midpoint(phis.back(), static_cast<int>(k)) - midpoint(phis[0], static_cast<int>(k)))
              .norm();
      if (move > farthest) {
        farthest = move;
        p.member = static_cast<int>(k);
      }
    }
    for (const JointVector& phi : phis) p.mid.push_back(midpoint(phi, p.member));
    return p;
  }();
  return path;
}

// An obstacle of the shape centred where the batten's midpoint passes at step k.
Placed atThePath(Shape shape, std::size_t k) {
  const Path& p = firstModulePath();
  const Eigen::Vector3d c = p.mid[k];
  const Eigen::Vector3d dir = p.direction(k);
  Placed o;
  o.shape = shape;
  switch (shape) {
    case Shape::Sphere:
      o.radius = 1.5;
      o.centre = c;
      break;
    case Shape::Box: {
      o.half = Eigen::Vector3d(1.0, 4.0, 1.5);
      // The box's x axis along the path, turned 20 degrees about it.
      const Eigen::Vector3d y = dir.unitOrthogonal();
      o.axes.col(0) = dir;
      o.axes.col(1) = Eigen::AngleAxisd(0.35, dir) * y;
      o.axes.col(2) = o.axes.col(0).cross(o.axes.col(1));
      o.centre = c;
      break;
    }
    case Shape::Capsule: {
      o.radius = 1.0;
      // Across the path, along y_B projected off it.
      const Eigen::Vector3d across =
          (Eigen::Vector3d::UnitY() - Eigen::Vector3d::UnitY().dot(dir) * dir).normalized();
      o.a = c - 5.0 * across;
      o.b = c + 5.0 * across;
      break;
    }
  }
  return o;
}

// The first such obstacle along the path that the whole truss starts at least `gap` beyond
// the clearance from (the test's own distances).
Placed inThePath(Shape shape, double gap) {
  for (std::size_t k = 1; k + 1 < firstModulePath().mid.size(); ++k) {
    Placed o = atThePath(shape, k);
    if (nearest(startPhi(), {o}).distance >= kDefaultClearance + gap) return o;
  }
  ADD_FAILURE() << "no place on the path";
  return atThePath(shape, 1);
}

// A far sphere first, so that the obstacle index is checked too.
std::vector<Placed> cellWith(const Placed& o) {
  Placed far;
  far.centre = Eigen::Vector3d(-200.0, -200.0, 300.0);
  far.radius = 5.0;
  return {far, o};
}

ControllerSettings settingsFor(LimitMode mode, const std::vector<Placed>& cell) {
  ControllerSettings s;
  s.limits.mode = mode;
  for (const Placed& o : cell) s.obstacles.push_back(o.product());
  return s;
}

struct JogRun {
  double rise = 0.0;  // z of {P} gained
  StepResult last;
  int steps = 0;
};

// The jog for up to `seconds`, stopping at the first ended step (the console's behaviour for
// stop and scale); every step's configuration is checked against the clearance.
JogRun jogInto(LimitMode mode, const std::vector<Placed>& cell, double seconds, const char* what) {
  ResolvedRateController c(sers(), settingsFor(mode, cell));
  EXPECT_EQ(c.reset(startPhi()), KinematicsStatus::Ok);
  const double z0 = c.state().pose.translation().z();
  JogRun run;
  const int steps = static_cast<int>(seconds / kDt);
  for (int k = 0; k < steps; ++k) {
    const StepResult& r = c.stepCartesian(kJog, ControlFrame::base(), kDt);
    run.last = r;
    run.steps = k + 1;
    const Nearest n = nearest(r.phi, cell);
    // The tolerance: the test's own distances agree with the exact ones to 1e-9 in; the
    // product's box distance to about the same.
    EXPECT_GE(n.distance, kDefaultClearance - 1e-6)
        << what << " step " << k << ": member " << n.member << " obstacle " << n.obstacle;
    // The step's reported nearest pair is the test's.
    EXPECT_NEAR(r.clearance.distance, n.distance, 1e-6) << what << " step " << k;
    if (r.status.ended()) break;
  }
  run.rise = c.state().pose.translation().z() - z0;
  return run;
}

const char* name(Shape s) {
  return s == Shape::Sphere ? "sphere" : s == Shape::Box ? "box" : "capsule";
}

}  // namespace

TEST(ClearanceConstraint, TheObstacleStartsClearAndWouldBeHitWithoutTheClearance) {
  // The set-up itself: the first-module batten starts 1 in beyond the clearance and a jog
  // with no clearance at all drives some member through the clearance.
  for (Shape shape : {Shape::Sphere, Shape::Box, Shape::Capsule}) {
    const std::vector<Placed> cell = cellWith(inThePath(shape, 1.0));
    const double start = nearest(startPhi(), cell).distance;
    EXPECT_GE(start, kDefaultClearance + 1.0) << name(shape);
    EXPECT_LT(start, kDefaultClearance + 1.2) << name(shape);
    ControllerSettings s = settingsFor(LimitMode::Stop, cell);
    s.clearance = -std::numeric_limits<double>::infinity();
    ResolvedRateController c(sers(), s);
    ASSERT_EQ(c.reset(startPhi()), KinematicsStatus::Ok);
    double least = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 400; ++k) {
      c.stepCartesian(kJog, ControlFrame::base(), kDt);
      least = std::min(least, nearest(c.state().phi, cell).distance);
    }
    EXPECT_LT(least, kDefaultClearance - 1.0) << name(shape);
  }
}

TEST(ClearanceConstraint, StopStopsBeforeTheClearanceNamingTheMemberAndObstacle) {
  for (Shape shape : {Shape::Sphere, Shape::Box, Shape::Capsule}) {
    const std::vector<Placed> cell = cellWith(inThePath(shape, 1.0));
    const JogRun run = jogInto(LimitMode::Stop, cell, 4.0, name(shape));
    ASSERT_EQ(run.last.status.code, StepCode::Clearance) << name(shape);
    EXPECT_FALSE(run.last.moved);
    EXPECT_EQ(run.last.status.obstacle, 1) << name(shape);
    // The member named is the one nearest the obstacle where it stopped, within one step's
    // approach of the clearance.
    const Nearest n = nearest(run.last.phi, cell);
    const double named = memberDistance(run.last.phi, run.last.status.member, cell[1]);
    EXPECT_LT(named - n.distance, 0.05) << name(shape) << " member " << run.last.status.member;
    EXPECT_LT(named, kDefaultClearance + 0.1) << name(shape);
    EXPECT_GT(run.rise, 0.5) << name(shape) << ": it moved towards the obstacle first";
  }
}

TEST(ClearanceConstraint, ScaleSlowsInTheBandAndStopsOnTheClearance) {
  for (Shape shape : {Shape::Sphere, Shape::Box, Shape::Capsule}) {
    const std::vector<Placed> cell = cellWith(inThePath(shape, 1.0));
    const JogRun run = jogInto(LimitMode::Scale, cell, 10.0, name(shape));
    ASSERT_EQ(run.last.status.code, StepCode::Clearance) << name(shape);
    EXPECT_EQ(run.last.status.obstacle, 1) << name(shape);
    // It ends on the clearance: within 0.01 in above it.
    const Nearest n = nearest(run.last.phi, cell);
    EXPECT_LT(n.distance, kDefaultClearance + 0.01) << name(shape);
    // Slowed: inside the 2 in band the task was scaled below one.
    EXPECT_LT(run.last.taskScale, 1.0) << name(shape);
  }
}

TEST(ClearanceConstraint, SnsCarriesTheTaskOnAlongTheObstacleFartherThanStop) {
  for (Shape shape : {Shape::Sphere, Shape::Box, Shape::Capsule}) {
    const std::vector<Placed> cell = cellWith(inThePath(shape, 1.0));
    const JogRun stop = jogInto(LimitMode::Stop, cell, 5.0, name(shape));
    const JogRun sns = jogInto(LimitMode::Sns, cell, 5.0, name(shape));
    EXPECT_GT(sns.rise, stop.rise + 1.0)
        << name(shape) << ": stop " << stop.rise << " sns " << sns.rise << " ("
        << toString(sns.last.status.code) << ")";
  }
}

TEST(ClearanceConstraint, MovingAwayFromInsideTheClearanceIsAllowedComingCloserIsNot) {
  // The obstacle 1 in from the batten: inside the 2 in clearance from the start.
  for (LimitMode mode : {LimitMode::Stop, LimitMode::Scale, LimitMode::Sns}) {
    const std::vector<Placed> cell = cellWith(inThePath(Shape::Sphere, -1.0));
    ResolvedRateController c(sers(), settingsFor(mode, cell));
    ASSERT_EQ(c.reset(startPhi()), KinematicsStatus::Ok);
    const JointVector phi0 = c.state().phi;
    const double d0 = nearest(phi0, cell).distance;
    ASSERT_LT(d0, kDefaultClearance);
    // Towards it: refused, nothing closer.
    for (int k = 0; k < 20; ++k) {
      c.stepCartesian(kJog, ControlFrame::base(), kDt);
      EXPECT_GE(nearest(c.state().phi, cell).distance, d0 - 1e-6) << static_cast<int>(mode);
    }
    // Stop and scale end there; sns may carry the task on with the member held where it is,
    // and names the pair it holds.
    if (mode == LimitMode::Sns) {
      EXPECT_EQ(c.state().status.obstacle, 1);
      EXPECT_GE(c.state().status.member, 0);
    } else {
      EXPECT_EQ(c.state().status.code, StepCode::Clearance) << static_cast<int>(mode);
    }
    // Away from it: moves, and the distance grows.
    ASSERT_EQ(c.reset(phi0), KinematicsStatus::Ok);
    for (int k = 0; k < 20; ++k) {
      const StepResult& r = c.stepCartesian(-kJog, ControlFrame::base(), kDt);
      EXPECT_TRUE(r.moved) << static_cast<int>(mode) << " step " << k << " "
                           << toString(r.status.code) << " member " << r.status.member;
      EXPECT_NE(r.status.code, StepCode::Clearance) << static_cast<int>(mode);
    }
    // Scale moves slowly while other members inside the band come closer on the way.
    EXPECT_GT(nearest(c.state().phi, cell).distance, d0 + 0.01) << static_cast<int>(mode);
  }
}

TEST(ClearanceConstraint, RealAndVirtualJointJogsKeepTheClearance) {
  const std::vector<Placed> cell = cellWith(inThePath(Shape::Sphere, 0.5));
  for (LimitMode mode : {LimitMode::Stop, LimitMode::Scale, LimitMode::Sns}) {
    for (int joint = 0; joint < sers().virtualDof(); ++joint) {
      for (double rate : {-0.5, 0.5}) {
        ResolvedRateController c(sers(), settingsFor(mode, cell));
        ASSERT_EQ(c.reset(startPhi()), KinematicsStatus::Ok);
        for (int k = 0; k < 150; ++k) {
          c.stepVirtualJoint(joint, rate, kDt);
          EXPECT_GE(nearest(c.state().phi, cell).distance, kDefaultClearance - 1e-6)
              << "virtual " << joint << " at " << rate;
          if (c.state().status.ended()) break;
        }
      }
    }
    for (int joint = 0; joint < sers().realDof(); ++joint) {
      for (double rate : {-3.0, 3.0}) {
        ResolvedRateController c(sers(), settingsFor(mode, cell));
        ASSERT_EQ(c.reset(startPhi()), KinematicsStatus::Ok);
        for (int k = 0; k < 100; ++k) {
          c.stepRealJoint(joint, rate, kDt);
          EXPECT_GE(nearest(c.state().phi, cell).distance, kDefaultClearance - 1e-6)
              << "real " << joint << " at " << rate;
          if (c.state().status.code == StepCode::Clearance) break;
        }
      }
    }
  }
}

TEST(ClearanceConstraint, StepResultCarriesTheNearestPairAndNoneWithoutObstacles) {
  ResolvedRateController free(sers());
  EXPECT_FALSE(free.stepCartesian(kJog, ControlFrame::base(), kDt).clearance.valid());
  const std::vector<Placed> cell = cellWith(inThePath(Shape::Capsule, 1.0));
  ResolvedRateController c(sers(), settingsFor(LimitMode::Sns, cell));
  ASSERT_EQ(c.reset(startPhi()), KinematicsStatus::Ok);
  const Nearest n = nearest(c.state().phi, cell);
  EXPECT_EQ(c.state().clearance.member, n.member);
  EXPECT_EQ(c.state().clearance.obstacle, 1);
  EXPECT_NEAR(c.state().clearance.distance, n.distance, 1e-6);
  // The same pair as the readout's helper.
  const Clearance readout = trussClearance(sers(), c.state().phi, c.settings().obstacles);
  EXPECT_EQ(readout.member, c.state().clearance.member);
}
