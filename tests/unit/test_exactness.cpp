// Exactness: the `exact` virtual model puts {P} where the real truss puts
// it, checked against the independent 18-constraint truss solver; the real node geometry has
// the design member lengths; and the `paper` model's worst error over the SERS workspace is
// measured and reported.

#include "kinematics_test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace {

using namespace vgt;
using namespace vgt::test;

// Top plate of one module in its base frame, from the truss solver's nodes alone.
bool solvedTop(const DoubleOctahedralModule& dm, const double* battens, Eigen::Matrix4d& top,
               DoubleOctahedralNodes* nodesOut = nullptr) {
  DoubleOctahedralNodes nodes;
  if (!solveTrussNodes(dm, battens, nodes)) return false;
  top = topPlateFromNodes(nodes.top).matrix();
  if (nodesOut) *nodesOut = nodes;
  return true;
}

// {P} of the real SERS (Fig. 6 / Table 1 geometry, Sec. 4.1 sizes): base joints theta1 about
// z_B, theta2 about the axis pitched by RotX(90), H1 = 64 to module 1's base plate, module 1,
// the static section H2 = 60, module 2; the tool is {P} itself.
bool realSers8Pose(const Manipulator& m, const JointVector& real, Eigen::Matrix4d& pose) {
  Eigen::Matrix4d top1, top2;
  if (!solvedTop(moduleAt(m, 3), real.data() + 2, top1) ||
      !solvedTop(moduleAt(m, 5), real.data() + 5, top2))
    return false;
  pose = rotZ(real[0]) * rotX(deg(90)) * rotZ(real[1]) * transX(64.0) * top1 * transX(60.0) * top2;
  return true;
}

// The hardware (Sec. 4.2): {B} on module 1's base plate.
bool realSers6Pose(const Manipulator& m, const JointVector& real, Eigen::Matrix4d& pose) {
  Eigen::Matrix4d top1, top2;
  if (!solvedTop(moduleAt(m, 0), real.data() + 0, top1) ||
      !solvedTop(moduleAt(m, 2), real.data() + 3, top2))
    return false;
  pose = top1 * transX(60.0) * top2;
  return true;
}

// Ten modules, each top plate bolted to the next base plate.
bool realHyperPose(const Manipulator& m, const JointVector& real, Eigen::Matrix4d& pose) {
  pose = Eigen::Matrix4d::Identity();
  for (int k = 0; k < 10; ++k) {
    Eigen::Matrix4d top;
    if (!solvedTop(moduleAt(m, k), real.data() + 3 * k, top)) return false;
    pose = pose * top;
  }
  return true;
}

TEST(Exactness, TopPlateConventionMatchesTheBaseFrame) {
  // topPlateFromNodes of the base triangle itself must be the module frame (x along the axis,
  // B_1 on +z), or composing top plates with the static links would be meaningless.
  auto m = loadManipulator("sers-8dof");
  const Pose base = topPlateFromNodes(moduleAt(*m, 3).baseNodes());
  EXPECT_LT(positionError(base.matrix(), Eigen::Matrix4d::Identity()), 1e-12);
  EXPECT_LT(rotationError(base.matrix(), Eigen::Matrix4d::Identity()), 1e-12);
  EXPECT_TRUE(m->tool().isApprox(Pose::Identity(), 0.0));
}

using RealPoseFn = bool (*)(const Manipulator&, const JointVector&, Eigen::Matrix4d&);

void checkExactAgainstTruss(const char* config, RealPoseFn realPose, int samples,
                            std::uint32_t seed) {
  SCOPED_TRACE(config);
  auto m = loadManipulator(config);
  ASSERT_TRUE(m->tool().isApprox(Pose::Identity(), 0.0));
  std::mt19937 rng(seed);
  double worstPos = 0.0, worstRot = 0.0;
  for (int n = 0; n < samples; ++n) {
    const JointVector real = sampleReal(*m, rng);
    Eigen::Matrix4d truth;
    ASSERT_TRUE(realPose(*m, real, truth)) << "truss solver failed at " << real.transpose();
    JointVector phi;
    ASSERT_EQ(m->realToVirtual(real, phi), KinematicsStatus::Ok);
    const Eigen::Matrix4d exact = m->chain(VirtualModel::Exact).forward(phi).matrix();
    worstPos = std::max(worstPos, positionError(truth, exact));
    worstRot = std::max(worstRot, rotationError(truth, exact));
    ASSERT_LT(positionError(truth, exact), 1e-9) << "real = " << real.transpose();
    ASSERT_LT(rotationError(truth, exact), 1e-9) << "real = " << real.transpose();
  }
  std::ostringstream s;
  s << worstPos << " in, " << worstRot << " rad";
  ::testing::Test::RecordProperty("exact_model_worst_error", s.str());
}

TEST(Exactness, Sers8ExactModelIsTheRealTruss) {
  checkExactAgainstTruss("sers-8dof", realSers8Pose, 100, 501);
}
TEST(Exactness, Sers6ExactModelIsTheRealTruss) {
  checkExactAgainstTruss("sers-6dof", realSers6Pose, 60, 502);
}
TEST(Exactness, Hyper30ExactModelIsTheRealTruss) {
  checkExactAgainstTruss("hyper-30dof", realHyperPose, 6, 503);
}

TEST(Exactness, TwistSignAgreesWithTheTrussSolver) {
  // Read the gimbal angles and the twist off the solved top plate: its normal is
  // RotZ(alpha) RotY(beta) x = (ca cb, sa cb, -sb), and what is left of the rotation after
  // the gimbal is a pure RotX(tau). The spec says tau = +2 atan(tan(alpha/2) tan(beta/2)).
  auto m = loadManipulator("sers-8dof");
  const int kTwistSamples = 80;
  std::mt19937 rng(504);
  int informative = 0;
  for (int element : {3, 5}) {
    const DoubleOctahedralModule& dm = moduleAt(*m, element);
    const auto& p = dm.params();
    for (int n = 0; n < kTwistSamples; ++n) {
      const double battens[3] = {uniform(rng, p.Lmin, p.Lmax), uniform(rng, p.Lmin, p.Lmax),
                                 uniform(rng, p.Lmin, p.Lmax)};
      Eigen::Matrix4d top;
      ASSERT_TRUE(solvedTop(dm, battens, top));
      const Eigen::Vector3d a = top.block<3, 1>(0, 0);
      const double alpha = std::atan2(a.y(), a.x()), beta = -std::asin(a.z());
      const Eigen::Matrix4d rest = (rotZ(alpha) * rotY(beta)).transpose() * top;
      ASSERT_NEAR(rest(0, 0), 1.0, 1e-12);  // a rotation about x only
      const double tauTruss = std::atan2(rest(2, 1), rest(1, 1));
      const double tauSpec = 2.0 * std::atan(std::tan(alpha / 2) * std::tan(beta / 2));
      EXPECT_NEAR(tauTruss, tauSpec, 1e-9)
          << "battens " << battens[0] << ", " << battens[1] << ", " << battens[2];
      if (std::abs(tauSpec) > 1e-3) ++informative;
      // The gimbal point is the top centroid's half-way point along the bisector: centroid =
      // r (x + a), which also gives r.
      const Eigen::Vector3d c = top.block<3, 1>(0, 3);
      const double r = c.norm() / (Eigen::Vector3d::UnitX() + a).norm();
      EXPECT_LT((c - r * (Eigen::Vector3d::UnitX() + a)).norm(), 1e-9);
      // The module FK finds the same virtual joints.
      double phi[3];
      ASSERT_EQ(dm.forwardKinematics(battens, phi, nullptr), KinematicsStatus::Ok);
      EXPECT_NEAR(phi[0], alpha, 1e-9);
      EXPECT_NEAR(phi[1], beta, 1e-9);
      EXPECT_NEAR(phi[2], r, 1e-9);
    }
  }
  // Enough samples with a twist well away from zero that a wrong sign could not pass.
  EXPECT_GT(informative, kTwistSamples);
}

TEST(Exactness, ClosedFormNodesEqualTheTrussSolversNodes) {
  auto m = loadManipulator("sers-8dof");
  std::mt19937 rng(505);
  for (int element : {3, 5}) {
    const DoubleOctahedralModule& dm = moduleAt(*m, element);
    const auto& p = dm.params();
    for (int n = 0; n < 40; ++n) {
      const double battens[3] = {uniform(rng, p.Lmin, p.Lmax), uniform(rng, p.Lmin, p.Lmax),
                                 uniform(rng, p.Lmin, p.Lmax)};
      DoubleOctahedralNodes solved, closed;
      ASSERT_TRUE(solveTrussNodes(dm, battens, solved));
      double phi[3];
      ASSERT_EQ(dm.forwardKinematics(battens, phi, nullptr), KinematicsStatus::Ok);
      ASSERT_TRUE(dm.nodes(phi, closed));
      for (int j = 0; j < 3; ++j) {
        EXPECT_LT((solved.base[j] - closed.base[j]).norm(), 1e-9);
        EXPECT_LT((solved.lower[j] - closed.lower[j]).norm(), 1e-9);
        EXPECT_LT((solved.mid[j] - closed.mid[j]).norm(), 1e-9);
        EXPECT_LT((solved.upper[j] - closed.upper[j]).norm(), 1e-9);
        EXPECT_LT((solved.top[j] - closed.top[j]).norm(), 1e-9);
      }
    }
  }
}

TEST(NodeGeometry, ModuleNodesHaveTheDesignMemberLengths) {
  auto m = loadManipulator("sers-8dof");
  std::mt19937 rng(506);
  for (int element : {3, 5}) {
    const DoubleOctahedralModule& dm = moduleAt(*m, element);
    const auto& p = dm.params();
    const double rb = p.L0 / std::sqrt(3.0);
    for (int n = 0; n < 60; ++n) {
      const double battens[3] = {uniform(rng, p.Lmin, p.Lmax), uniform(rng, p.Lmin, p.Lmax),
                                 uniform(rng, p.Lmin, p.Lmax)};
      double phi[3];
      ASSERT_EQ(dm.forwardKinematics(battens, phi, nullptr), KinematicsStatus::Ok);
      DoubleOctahedralNodes nd;
      ASSERT_TRUE(dm.nodes(phi, nd));
      // The mid-plane: through the gimbal point r x, normal bisecting x and the top axis.
      const Eigen::Vector3d topAxis(std::cos(phi[0]) * std::cos(phi[1]),
                                    std::sin(phi[0]) * std::cos(phi[1]), -std::sin(phi[1]));
      const Eigen::Vector3d normal = (Eigen::Vector3d::UnitX() + topAxis).normalized();
      const Eigen::Vector3d gimbal(phi[2], 0, 0);
      for (int k = 0; k < 3; ++k) {
        const int next = (k + 1) % 3, prev = (k + 2) % 3;
        // B_k at radius L0/sqrt(3), azimuth 90 + 120 k deg from +y towards +z, in x = 0.
        const double az = deg(90.0 + 120.0 * k);
        EXPECT_LT((nd.base[k] - Eigen::Vector3d(0, rb * std::cos(az), rb * std::sin(az))).norm(),
                  1e-12);
        // The 21 members: base and top sides, lower and upper longerons, battens.
        EXPECT_NEAR((nd.base[next] - nd.base[k]).norm(), p.L0, 1e-9);
        EXPECT_NEAR((nd.top[next] - nd.top[k]).norm(), p.L0, 1e-9);
        EXPECT_NEAR((nd.lower[k] - nd.base[k]).norm(), p.L, 1e-9);
        EXPECT_NEAR((nd.lower[k] - nd.base[next]).norm(), p.L, 1e-9);
        EXPECT_NEAR((nd.upper[k] - nd.top[k]).norm(), p.L, 1e-9);
        EXPECT_NEAR((nd.upper[k] - nd.top[next]).norm(), p.L, 1e-9);
        EXPECT_NEAR((nd.mid[k] - nd.mid[prev]).norm(), battens[k], 1e-9) << "batten L" << k + 1;
        // Node offset S: the longerons meet S/2 either side of the mid-plane, along its normal;
        // the battens meet in the mid-plane.
        EXPECT_LT((nd.lower[k] - (nd.mid[k] - 0.5 * p.S * normal)).norm(), 1e-9);
        EXPECT_LT((nd.upper[k] - (nd.mid[k] + 0.5 * p.S * normal)).norm(), 1e-9);
        EXPECT_NEAR((nd.mid[k] - gimbal).dot(normal), 0.0, 1e-9);
        // The top triangle mirrors the base through the mid-plane.
        const Eigen::Vector3d mirrored =
            nd.base[k] - 2.0 * (nd.base[k] - gimbal).dot(normal) * normal;
        EXPECT_LT((nd.top[k] - mirrored).norm(), 1e-9);
        // Assembly mode: mid nodes outward, on the side of their chord away from the axis.
        const Eigen::Vector3d chordMid = 0.5 * (nd.base[k] + nd.base[next]);
        const Eigen::Vector3d radial(0, chordMid.y(), chordMid.z());
        EXPECT_GT(Eigen::Vector3d(0, nd.mid[k].y(), nd.mid[k].z()).dot(radial),
                  radial.squaredNorm() * 0.5);
      }
    }
  }
}

TEST(NodeGeometry, StraightMidNodesSitBetweenTheirBaseNodes) {
  // When straight, M_k is at the azimuth of B_k + 60 deg (spec), radius batten/sqrt(3).
  auto m = loadManipulator("sers-8dof");
  const DoubleOctahedralModule& dm = moduleAt(*m, 3);
  const double battens[3] = {45, 45, 45};
  double phi[3];
  ASSERT_EQ(dm.forwardKinematics(battens, phi, nullptr), KinematicsStatus::Ok);
  DoubleOctahedralNodes nd;
  ASSERT_TRUE(dm.nodes(phi, nd));
  for (int k = 0; k < 3; ++k) {
    const double az = deg(90.0 + 120.0 * k + 60.0), rm = 45.0 / std::sqrt(3.0);
    const Eigen::Vector3d want(phi[2], rm * std::cos(az), rm * std::sin(az));
    EXPECT_LT((nd.mid[k] - want).norm(), 1e-9) << k;
  }
}

TEST(NodeGeometry, ManipulatorGeometryHasEveryMemberAtItsDesignLength) {
  // Per module: 6 plate sides of L0, 12 longerons of L, 3 battens at their real lengths and 6
  // node offsets of S/2; the static links add H1 and H2. Every SERS design length differs,
  // so counting members at each length checks the whole truss.
  auto m = loadManipulator("sers-8dof");
  std::mt19937 rng(507);
  for (int n = 0; n < 15; ++n) {
    const JointVector real = sampleReal(*m, rng);
    JointVector phi;
    ASSERT_EQ(m->realToVirtual(real, phi), KinematicsStatus::Ok);
    const TrussGeometry g = m->geometry(phi);
    struct Want {
      double length;
      MemberKind kind;
      int count;
    };
    const Want want[] = {{36.0, MemberKind::Rigid, 6},    {34.0, MemberKind::Rigid, 12},
                         {4.75 / 2, MemberKind::Node, 6}, {27.7, MemberKind::Rigid, 6},
                         {26.3, MemberKind::Rigid, 12},   {3.70 / 2, MemberKind::Node, 6},
                         {64.0, MemberKind::Rigid, 1},    {60.0, MemberKind::Rigid, 1}};
    int counted = 0;
    for (const auto& w : want) {
      int c = 0;
      for (const auto& mb : g.members)
        if (mb.kind == w.kind && std::abs((g.nodes[static_cast<std::size_t>(mb.a)] -
                                           g.nodes[static_cast<std::size_t>(mb.b)])
                                              .norm() -
                                          w.length) < 1e-9)
          ++c;
      EXPECT_EQ(c, w.count) << "members of length " << w.length;
      counted += c;
    }
    std::vector<int> battenSeen(static_cast<std::size_t>(m->realDof()), 0);
    for (const auto& mb : g.members) {
      if (mb.kind != MemberKind::Actuator) continue;
      ++counted;
      ASSERT_GE(mb.realIndex, 2);
      ASSERT_LT(mb.realIndex, m->realDof());
      ++battenSeen[static_cast<std::size_t>(mb.realIndex)];
      EXPECT_NEAR(
          (g.nodes[static_cast<std::size_t>(mb.a)] - g.nodes[static_cast<std::size_t>(mb.b)])
              .norm(),
          real[mb.realIndex], 1e-9)
          << m->realNames()[static_cast<std::size_t>(mb.realIndex)];
    }
    for (int i = 2; i < m->realDof(); ++i)
      EXPECT_EQ(battenSeen[static_cast<std::size_t>(i)], 1) << i;
    // Nothing else.
    EXPECT_EQ(counted, static_cast<int>(g.members.size()));
    // Module 2's top plate is {P}: its centroid is the tool point.
    const Eigen::Vector3d p = m->chain(VirtualModel::Exact).forward(phi).translation();
    int atP = 0;
    for (const auto& node : g.nodes)
      if (std::abs((node - p).norm() - 27.7 / std::sqrt(3.0)) < 1e-9) ++atP;
    EXPECT_GE(atP, 3);
  }
}

TEST(NodeGeometry, PlanarGeometryHasEveryMemberAtItsLength) {
  // Per planar module: base and moving members of L0 = 10, and three actuators at their real
  // lengths; consecutive modules share no member, so there are 4 x 5 members.
  auto m = loadManipulator("planar-12dof");
  std::mt19937 rng(508);
  for (int n = 0; n < 50; ++n) {
    const JointVector real = sampleReal(*m, rng);
    JointVector phi;
    ASSERT_EQ(m->realToVirtual(real, phi), KinematicsStatus::Ok);
    const TrussGeometry g = m->geometry(phi);
    ASSERT_EQ(g.members.size(), 20u);
    std::vector<int> seen(12, 0);
    for (const auto& mb : g.members) {
      const double len =
          (g.nodes[static_cast<std::size_t>(mb.a)] - g.nodes[static_cast<std::size_t>(mb.b)])
              .norm();
      if (mb.kind == MemberKind::Actuator) {
        ASSERT_GE(mb.realIndex, 0);
        ASSERT_LT(mb.realIndex, 12);
        ++seen[static_cast<std::size_t>(mb.realIndex)];
        EXPECT_NEAR(len, real[mb.realIndex], 1e-9);
      } else {
        EXPECT_NEAR(len, 10.0, 1e-9);
      }
      // The whole truss stays in the plane z = 0 of {B}.
      EXPECT_NEAR(g.nodes[static_cast<std::size_t>(mb.a)].z(), 0.0, 1e-12);
    }
    for (int s : seen) EXPECT_EQ(s, 1);
    // The last moving member is centred on {P}.
    const Eigen::Vector3d p = m->chain(VirtualModel::Exact).forward(phi).translation();
    int atP = 0;
    for (const auto& node : g.nodes)
      if (std::abs((node - p).norm() - 5.0) < 1e-9) ++atP;
    EXPECT_GE(atP, 2);
  }
}

// ---------------------------------------------------------------------------------------------
// The paper model's error over the SERS workspace.

struct Discrepancy {
  double position = 0.0;               // in
  double rotation = 0.0;               // rad
  JointVector atPosition, atRotation;  // virtual joints
};

// Paper vs exact {P} for the same virtual joints (the module FK is common to both models). The
// exact model is the real truss (checked above against the truss solver to 1e-9), and is cheap
// enough for tens of thousands of samples.
void paperError(const Manipulator& m, const JointVector& phi, double& pos, double& rot) {
  const Eigen::Matrix4d paper = m.chain(VirtualModel::Paper).forward(phi).matrix();
  const Eigen::Matrix4d exact = m.chain(VirtualModel::Exact).forward(phi).matrix();
  pos = positionError(paper, exact);
  rot = rotationError(paper, exact);
}

void consider(const Manipulator& m, const JointVector& phi, Discrepancy& d) {
  double pos, rot;
  paperError(m, phi, pos, rot);
  if (pos > d.position) {
    d.position = pos;
    d.atPosition = phi;
  }
  if (rot > d.rotation) {
    d.rotation = rot;
    d.atRotation = phi;
  }
}

JointVector virtualOf(const Manipulator& m, const JointVector& real,
                      const JointVector* guess = nullptr) {
  JointVector phi;
  EXPECT_EQ(m.realToVirtual(real, phi, guess), KinematicsStatus::Ok) << real.transpose();
  return phi;
}

JointVector realOf(const Manipulator& m, const JointVector& phi) {
  JointVector real;
  EXPECT_EQ(m.virtualToReal(phi, real), KinematicsStatus::Ok) << phi.transpose();
  return real;
}

// Coordinate ascent on the battens (theta1, theta2 turn both models alike and cannot change
// the error), clamped to the limits. Each trial goes through the module FK, warm-started from
// the current point.
JointVector climb(const Manipulator& m, JointVector phi, bool rotation) {
  auto score = [&](const JointVector& p) {
    double pos, rot;
    paperError(m, p, pos, rot);
    return rotation ? rot : pos;
  };
  JointVector real = realOf(m, phi);
  double best = score(phi);
  for (double step = 2.0; step > 1e-3; step *= 0.5) {
    bool improved = true;
    while (improved) {
      improved = false;
      for (int i = 2; i < m.realDof(); ++i) {
        for (double sgn : {-1.0, 1.0}) {
          JointVector t = real;
          t[i] = std::clamp(t[i] + sgn * step, m.realMin()[i], m.realMax()[i]);
          if (t[i] == real[i]) continue;
          const JointVector q = virtualOf(m, t, &phi);
          const double s = score(q);
          if (s > best) {
            best = s;
            real = t;
            phi = q;
            improved = true;
          }
        }
      }
    }
  }
  return phi;
}

// The virtual joints a module reaches inside its batten limits lie in a box, found from a grid
// of batten lengths and padded; random workspace samples are drawn in it and kept when the
// closed-form module IK puts every batten inside [L_MIN, L_MAX] (the iterative module FK costs
// too much in a Debug build for tens of thousands of samples).
struct VirtualBox {
  double alpha = 0.0, beta = 0.0, rMin = 1e300, rMax = -1e300;
  bool holds(const double* q) const {
    return std::abs(q[0]) < alpha && std::abs(q[1]) < beta && q[2] > rMin && q[2] < rMax;
  }
};

VirtualBox boxOf(const DoubleOctahedralModule& dm) {
  const auto& p = dm.params();
  VirtualBox b;
  const int n = 4;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j)
      for (int k = 0; k <= n; ++k) {
        const double battens[3] = {p.Lmin + (p.Lmax - p.Lmin) * i / n,
                                   p.Lmin + (p.Lmax - p.Lmin) * j / n,
                                   p.Lmin + (p.Lmax - p.Lmin) * k / n};
        double q[3];
        EXPECT_EQ(dm.forwardKinematics(battens, q, nullptr), KinematicsStatus::Ok);
        b.alpha = std::max(b.alpha, std::abs(q[0]));
        b.beta = std::max(b.beta, std::abs(q[1]));
        b.rMin = std::min(b.rMin, q[2]);
        b.rMax = std::max(b.rMax, q[2]);
      }
  b.alpha += 0.1;
  b.beta += 0.1;
  b.rMin -= 1.0;
  b.rMax += 1.0;
  return b;
}

JointVector sampleSersInBoxes(const Manipulator& m, const VirtualBox (&box)[2], std::mt19937& rng) {
  JointVector phi(8);
  phi[0] = uniform(rng, m.realMin()[0], m.realMax()[0]);
  phi[1] = uniform(rng, m.realMin()[1], m.realMax()[1]);
  for (int module = 0; module < 2; ++module) {
    const DoubleOctahedralModule& dm = moduleAt(m, module == 0 ? 3 : 5);
    const auto& p = dm.params();
    const VirtualBox& b = box[module];
    double* q = phi.data() + (module == 0 ? 2 : 5);
    for (;;) {
      q[0] = uniform(rng, -b.alpha, b.alpha);
      q[1] = uniform(rng, -b.beta, b.beta);
      q[2] = uniform(rng, b.rMin, b.rMax);
      double real[3];
      if (dm.inverseKinematics(q, real, nullptr) != KinematicsStatus::Ok) continue;
      if (std::all_of(real, real + 3, [&](double l) { return l >= p.Lmin && l <= p.Lmax; })) break;
    }
  }
  return phi;
}

TEST(PaperModel, WorstDiscrepancyOverTheSersWorkspace) {
  auto m = loadManipulator("sers-8dof");
  Discrepancy d;
  std::mt19937 rng(2026);
  const VirtualBox box[2] = {boxOf(moduleAt(*m, 3)), boxOf(moduleAt(*m, 5))};
  auto inBoxes = [&](const JointVector& phi) {
    return box[0].holds(phi.data() + 2) && box[1].holds(phi.data() + 5);
  };
  const int samples = 20000, realSamples = 400;
  for (int n = 0; n < samples; ++n) consider(*m, sampleSersInBoxes(*m, box, rng), d);
  // A smaller uniform sample in real space, through the module FK, checks that the boxes hold
  // the whole workspace.
  for (int n = 0; n < realSamples; ++n) {
    const JointVector phi = virtualOf(*m, sampleReal(*m, rng));
    ASSERT_TRUE(inBoxes(phi)) << phi.transpose();
    consider(*m, phi, d);
  }
  const Discrepancy random = d;
  // Near the limits: every batten at L_MIN or L_MAX, then a local search from the worst so far.
  for (int corner = 0; corner < 64; ++corner) {
    JointVector real = toJoint({0, deg(1), 0, 0, 0, 0, 0, 0});
    for (int k = 0; k < 6; ++k)
      real[2 + k] = (corner >> k) & 1 ? m->realMax()[2 + k] : m->realMin()[2 + k];
    const JointVector phi = virtualOf(*m, real);
    ASSERT_TRUE(inBoxes(phi)) << phi.transpose();
    consider(*m, phi, d);
  }
  const JointVector startPos = d.atPosition, startRot = d.atRotation;
  consider(*m, climb(*m, startPos, false), d);
  consider(*m, climb(*m, startRot, true), d);

  // The worst configurations again, against the truss solver rather than the exact model.
  const JointVector worstPosReal = realOf(*m, d.atPosition),
                    worstRotReal = realOf(*m, d.atRotation);
  ASSERT_TRUE(insideLimits(*m, worstPosReal, 1e-9));
  ASSERT_TRUE(insideLimits(*m, worstRotReal, 1e-9));
  Eigen::Matrix4d truth;
  ASSERT_TRUE(realSers8Pose(*m, worstPosReal, truth));
  EXPECT_NEAR(positionError(truth, m->chain(VirtualModel::Paper).forward(d.atPosition).matrix()),
              d.position, 1e-9);
  ASSERT_TRUE(realSers8Pose(*m, worstRotReal, truth));
  EXPECT_NEAR(rotationError(truth, m->chain(VirtualModel::Paper).forward(d.atRotation).matrix()),
              d.rotation, 1e-9);

  auto show = [&](const JointVector& r) {
    std::ostringstream s;
    s << std::setprecision(6) << "theta1 " << radToDeg(r[0]) << " deg, theta2 " << radToDeg(r[1])
      << " deg, L = (";
    for (int k = 2; k < 8; ++k) s << r[k] << (k < 7 ? ", " : ")");
    return s.str();
  };
  std::ostringstream report;
  report << std::fixed << std::setprecision(4)
         << "paper model vs real truss over the SERS workspace (" << samples << " + " << realSamples
         << " random samples, 64 batten corners, local search):\n"
         << "  random sampling only: " << random.position << " in, " << radToDeg(random.rotation)
         << " deg\n"
         << "  worst position error: " << d.position << " in at " << show(worstPosReal) << "\n"
         << "  worst rotation error: " << radToDeg(d.rotation) << " deg at " << show(worstRotReal)
         << "\n";
  std::cout << report.str();
  RecordProperty("paper_worst_position_error_in", std::to_string(d.position));
  RecordProperty("paper_worst_rotation_error_deg", std::to_string(radToDeg(d.rotation)));
  RecordProperty("paper_worst_position_config", show(worstPosReal));
  RecordProperty("paper_worst_rotation_config", show(worstRotReal));

  // The spec: more than half an inch off in parts of the joint limits.
  EXPECT_GT(d.position, 0.5);
  // Both models agree on a straight truss, so the error is the twist's doing, not an offset.
  double pos, rot;
  paperError(*m, virtualOf(*m, *m->startReal), pos, rot);
  EXPECT_LT(pos, 1e-9);
  EXPECT_LT(rot, 1e-12);
}

}  // namespace
