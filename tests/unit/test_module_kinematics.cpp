// Module kinematics: the Sec. 4.1 numbers, round trips between virtual
// and real joints across the workspace of every built-in config, the module IK Jacobian, and a
// clean failure for lengths that cannot be assembled.

#include "kinematics_test_support.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace {

using namespace vgt;
using namespace vgt::test;

TEST(ModuleKinematics, Sec41StartGivesThePapersVirtualJoints) {
  auto m = loadManipulator("sers-8dof");
  const JointVector real = toJoint({0, deg(1), 45, 45, 45, 34.62, 34.62, 34.62});
  JointVector phi;
  ASSERT_EQ(m->realToVirtual(real, phi), KinematicsStatus::Ok);
  // Sec. 4.1 prints Phi = {0, 1, 0, 0, 26.64, 0, 0, 20.72} to two decimals.
  EXPECT_NEAR(phi[0], 0.0, 1e-15);
  EXPECT_NEAR(phi[1], deg(1), 1e-15);
  for (int i : {2, 3, 5, 6}) EXPECT_NEAR(phi[i], 0.0, 1e-12) << i;
  EXPECT_NEAR(phi[4], 26.64, 0.005);
  EXPECT_NEAR(phi[7], 20.72, 0.005);
  // The spec's figures to three decimals, and its closed form to 1e-9.
  EXPECT_NEAR(phi[4], 26.644, 0.0005);
  EXPECT_NEAR(phi[7], 20.720, 0.0005);
  const DoubleOctahedralParams m1{36.0, 4.75, 34.0, 39.0, 55.5}, m2{27.7, 3.70, 26.3, 29.5, 39.3};
  EXPECT_NEAR(phi[4], specStraightR(m1, 45.0), 1e-9);
  EXPECT_NEAR(phi[7], specStraightR(m2, 34.62), 1e-9);
}

TEST(ModuleKinematics, StraightModulesFollowTheSpecFormula) {
  auto m = loadManipulator("sers-8dof");
  for (int element : {3, 5}) {
    const DoubleOctahedralModule& dm = moduleAt(*m, element);
    const auto& p = dm.params();
    for (int k = 0; k <= 10; ++k) {
      const double batten = p.Lmin + (p.Lmax - p.Lmin) * k / 10.0;
      const double real[3] = {batten, batten, batten};
      double phi[3] = {1, 1, 1};
      ASSERT_EQ(dm.forwardKinematics(real, phi, nullptr), KinematicsStatus::Ok) << batten;
      EXPECT_NEAR(phi[0], 0.0, 1e-12);
      EXPECT_NEAR(phi[1], 0.0, 1e-12);
      EXPECT_NEAR(phi[2], specStraightR(p, batten), 1e-9)
          << "module " << dm.moduleNumber() << ", batten " << batten;
      EXPECT_NEAR(dm.straightExtension(batten), specStraightR(p, batten), 1e-12);
      // And back: the straight module's IK gives three equal battens.
      double back[3];
      const double straight[3] = {0.0, 0.0, specStraightR(p, batten)};
      ASSERT_EQ(dm.inverseKinematics(straight, back, nullptr), KinematicsStatus::Ok);
      for (double b : back) EXPECT_NEAR(b, batten, 1e-9);
    }
  }
}

struct RoundTripCase {
  const char* config;
  int samples;
};

class RoundTrip : public ::testing::TestWithParam<RoundTripCase> {};

TEST_P(RoundTrip, RealToVirtualToReal) {
  auto m = loadManipulator(GetParam().config);
  std::mt19937 rng(1234);
  double worst = 0.0;
  for (int n = 0; n < GetParam().samples; ++n) {
    const JointVector real = sampleReal(*m, rng);
    JointVector phi, back;
    const KinematicsResult r = m->realToVirtual(real, phi);
    ASSERT_EQ(r, KinematicsStatus::Ok)
        << "element " << r.element << ", real = " << real.transpose();
    ASSERT_TRUE(phi.allFinite());
    ASSERT_EQ(m->virtualToReal(phi, back), KinematicsStatus::Ok);
    worst = std::max(worst, (back - real).cwiseAbs().maxCoeff());
    ASSERT_LT((back - real).cwiseAbs().maxCoeff(), 1e-9) << "real = " << real.transpose();
  }
  RecordProperty("worst_real_error_in", std::to_string(worst));
}

TEST_P(RoundTrip, VirtualToRealToVirtual) {
  auto m = loadManipulator(GetParam().config);
  std::mt19937 rng(5678);
  const JointVector neutral = m->neutralVirtual();
  for (int n = 0; n < GetParam().samples; ++n) {
    const JointVector phi = sampleVirtualInsideLimits(*m, rng);
    JointVector real, back, backGuessed;
    ASSERT_EQ(m->virtualToReal(phi, real), KinematicsStatus::Ok);
    ASSERT_TRUE(insideLimits(*m, real));
    // Module FK with no guess (the straight module) and with an explicit one.
    ASSERT_EQ(m->realToVirtual(real, back), KinematicsStatus::Ok) << "phi = " << phi.transpose();
    ASSERT_LT((back - phi).cwiseAbs().maxCoeff(), 1e-9) << "phi = " << phi.transpose();
    ASSERT_EQ(m->realToVirtual(real, backGuessed, &neutral), KinematicsStatus::Ok);
    ASSERT_LT((backGuessed - phi).cwiseAbs().maxCoeff(), 1e-9) << "phi = " << phi.transpose();
  }
}

INSTANTIATE_TEST_SUITE_P(BuiltIns, RoundTrip,
                         ::testing::Values(RoundTripCase{"sers-8dof", 150},
                                           RoundTripCase{"sers-6dof", 120},
                                           RoundTripCase{"planar-12dof", 300},
                                           RoundTripCase{"hyper-30dof", 15}),
                         [](const ::testing::TestParamInfo<RoundTripCase>& p) {
                           std::string s = p.param.config;
                           for (char& c : s)
                             if (c == '-') c = '_';
                           return s;
                         });

TEST(ModuleKinematics, BattensAtTheCornersOfTheLimitsAssemble) {
  // The extremes of the SERS workspace: every batten at L_MIN or L_MAX.
  auto m = loadManipulator("sers-6dof");
  for (int corner = 0; corner < 64; ++corner) {
    JointVector real(6);
    for (int k = 0; k < 6; ++k) real[k] = (corner >> k) & 1 ? m->realMax()[k] : m->realMin()[k];
    JointVector phi, back;
    ASSERT_EQ(m->realToVirtual(real, phi), KinematicsStatus::Ok) << real.transpose();
    ASSERT_EQ(m->virtualToReal(phi, back), KinematicsStatus::Ok);
    EXPECT_LT((back - real).cwiseAbs().maxCoeff(), 1e-9) << real.transpose();
  }
}

// dL/dPhi by central differences of the element's own IK.
Eigen::Matrix3d finiteDifferenceModuleJacobian(const ChainElement& el, const double* phi) {
  const double h = 1e-6;
  Eigen::Matrix3d j;
  for (int i = 0; i < 3; ++i) {
    double plus[3] = {phi[0], phi[1], phi[2]}, minus[3] = {phi[0], phi[1], phi[2]};
    plus[i] += h;
    minus[i] -= h;
    Eigen::Vector3d lp, lm;
    EXPECT_EQ(el.inverseKinematics(plus, lp.data(), nullptr), KinematicsStatus::Ok);
    EXPECT_EQ(el.inverseKinematics(minus, lm.data(), nullptr), KinematicsStatus::Ok);
    j.col(i) = (lp - lm) / (2 * h);
  }
  return j;
}

TEST(ModuleKinematics, ModuleIkJacobianMatchesFiniteDifferences) {
  std::mt19937 rng(777);
  for (const char* config : {"sers-8dof", "planar-12dof", "hyper-30dof"}) {
    SCOPED_TRACE(config);
    auto m = loadManipulator(config);
    for (int n = 0; n < 30; ++n) {
      const JointVector phi = sampleVirtualInsideLimits(*m, rng);
      for (std::size_t e = 0; e < m->elements().size(); ++e) {
        const ChainElement& el = *m->elements()[e];
        if (el.virtualCount() != 3) continue;
        const double* q = phi.data() + m->slice(static_cast<int>(e)).virtualOffset;
        Eigen::Vector3d real, realNoJac;
        Eigen::Matrix3d jac;
        ASSERT_EQ(el.inverseKinematics(q, real.data(), jac.data()), KinematicsStatus::Ok);
        ASSERT_EQ(el.inverseKinematics(q, realNoJac.data(), nullptr), KinematicsStatus::Ok);
        EXPECT_LT((real - realNoJac).cwiseAbs().maxCoeff(), 1e-12);
        const Eigen::Matrix3d fd = finiteDifferenceModuleJacobian(el, q);
        EXPECT_LT((jac - fd).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, fd.cwiseAbs().maxCoeff()))
            << el.name() << "\nanalytic\n"
            << jac << "\nfinite differences\n"
            << fd;
      }
    }
  }
}

TEST(ModuleKinematics, ManipulatorModuleJacobianIsBlockDiagonalAndMatchesFiniteDifferences) {
  auto m = loadManipulator("sers-8dof");
  std::mt19937 rng(778);
  for (int n = 0; n < 20; ++n) {
    const JointVector phi = sampleVirtualInsideLimits(*m, rng);
    JointVector real;
    ModuleJacobian jac;
    ASSERT_EQ(m->virtualToReal(phi, real, &jac), KinematicsStatus::Ok);
    Eigen::MatrixXd dense(m->realDof(), m->virtualDof()), fd(m->realDof(), m->virtualDof());
    const double h = 1e-6;
    for (int j = 0; j < m->virtualDof(); ++j) {
      JointVector plus = phi, minus = phi, rp, rm;
      plus[j] += h;
      minus[j] -= h;
      ASSERT_EQ(m->virtualToReal(plus, rp), KinematicsStatus::Ok);
      ASSERT_EQ(m->virtualToReal(minus, rm), KinematicsStatus::Ok);
      fd.col(j) = (rp - rm) / (2 * h);
      for (int i = 0; i < m->realDof(); ++i) dense(i, j) = jac.at(i, j);
    }
    // Real joint i depends only on its own element's virtual joints: theta1, theta2 are
    // themselves, battens of module 1 depend on (alpha1, beta1, r1) only.
    EXPECT_LT((dense - fd).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, fd.cwiseAbs().maxCoeff()));
    EXPECT_DOUBLE_EQ(dense(0, 0), 1.0);
    EXPECT_DOUBLE_EQ(dense(1, 1), 1.0);
    EXPECT_EQ(dense.block(2, 5, 3, 3).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ(dense.block(5, 2, 3, 3).cwiseAbs().maxCoeff(), 0.0);
    // apply() and applyTransposed() are the dense product and its transpose.
    JointVector v(m->virtualDof()), g(m->realDof()), out, outT;
    for (int i = 0; i < v.size(); ++i) v[i] = uniform(rng, -1, 1);
    for (int i = 0; i < g.size(); ++i) g[i] = uniform(rng, -1, 1);
    out.resize(m->realDof());
    outT.resize(m->virtualDof());
    jac.apply(v, out);
    jac.applyTransposed(g, outT);
    EXPECT_LT((out - dense * v).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((outT - dense.transpose() * g).cwiseAbs().maxCoeff(), 1e-12);
  }
}

// A failed module FK must say so, and must not leave NaN behind for a caller that ignores it.
void expectUnassemblable(const DoubleOctahedralModule& dm, std::array<double, 3> battens) {
  double phi[3] = {0.0, 0.0, 0.0};
  const KinematicsStatus st = dm.forwardKinematics(battens.data(), phi, nullptr);
  EXPECT_EQ(st, KinematicsStatus::Unassemblable) << "battens " << battens[0] << ", " << battens[1]
                                                 << ", " << battens[2] << ": " << toString(st);
  for (double q : phi) EXPECT_TRUE(std::isfinite(q));
}

TEST(ModuleKinematics, UnassemblableLengthsFailCleanly) {
  auto m = loadManipulator("sers-8dof");
  const DoubleOctahedralModule& m1 = moduleAt(*m, 3);
  // Battens that break the mid-plane triangle inequality (40 + 40 < 85, 39 + 39 < 100).
  expectUnassemblable(m1, {40, 40, 85});
  expectUnassemblable(m1, {39, 39, 100});
  expectUnassemblable(m1, {100, 39, 39});
  // Battens so long that the longerons (34) cannot reach the mid nodes from the base (the
  // spec's straight height^2 L^2 - (Rb^2 + Rm^2 - Rb Rm) is negative for equal battens of
  // about 68 and up).
  expectUnassemblable(m1, {70, 70, 70});
  expectUnassemblable(m1, {200, 200, 200});
  // Not lengths at all.
  expectUnassemblable(m1, {0, 0, 0});
  expectUnassemblable(m1, {-45, 45, 45});
  expectUnassemblable(m1, {std::nan(""), 45, 45});
  expectUnassemblable(m1, {45, std::numeric_limits<double>::infinity(), 45});

  // Through the manipulator: the failing element is named.
  JointVector real = toJoint({0, deg(10), 45, 45, 45, 34.62, 34.62, 200});
  JointVector phi;
  const KinematicsResult r = m->realToVirtual(real, phi);
  EXPECT_EQ(r, KinematicsStatus::Unassemblable);
  EXPECT_EQ(r.element, 5);
  EXPECT_EQ(m->elements()[5]->name(), "module2");
}

TEST(ModuleKinematics, UnreachableVirtualJointsFailCleanly) {
  auto m = loadManipulator("sers-8dof");
  const DoubleOctahedralModule& m1 = moduleAt(*m, 3);
  const double tooLong[3] = {0.0, 0.0,
                             80.0};  // the straight formula peaks near r = 31 (at Rm = Rb/2)
  const double folded[3] = {kPi, 0.0, 25.0};  // top axis back along the base: no mid-plane
  const double notANumber[3] = {std::nan(""), 0.0, 25.0};
  const double infinite[3] = {0.0, 0.0, std::numeric_limits<double>::infinity()};
  for (const double* q : {tooLong, folded, notANumber, infinite}) {
    double real[3] = {0, 0, 0}, jac[9] = {};
    EXPECT_EQ(m1.inverseKinematics(q, real, nullptr), KinematicsStatus::Unassemblable);
    EXPECT_EQ(m1.inverseKinematics(q, real, jac), KinematicsStatus::Unassemblable);
    DoubleOctahedralNodes nodes;
    EXPECT_FALSE(m1.nodes(q, nodes));
  }
  JointVector phi = toJoint({0, deg(10), 0, 0, 80.0, 0, 0, 20});
  JointVector real;
  const KinematicsResult r = m->virtualToReal(phi, real);
  EXPECT_EQ(r, KinematicsStatus::Unassemblable);
  EXPECT_EQ(r.element, 3);
}

TEST(PlanarModule, NodesPlaceAndTurnTheMovingMember) {
  // Fig. 3: base member A-B on the y axis, moving member C-D of the same length centred at
  // (d1, d2) and turned by theta; L1 = |AC|, L2 = |BD|, L3 = |AD|.
  auto m = loadManipulator("planar-12dof");
  const auto* pl = dynamic_cast<const PlanarTrussModule*>(m->elements()[0].get());
  ASSERT_NE(pl, nullptr);
  const double L0 = 10.0, h = L0 / 2;
  std::mt19937 rng(99);
  for (int n = 0; n < 200; ++n) {
    const double phi[3] = {uniform(rng, 8, 15), uniform(rng, -3, 3), uniform(rng, -0.6, 0.6)};
    const auto nd = pl->nodes(phi);
    const Eigen::Vector3d A(0, -h, 0), B(0, h, 0);
    const Eigen::Vector3d centre(phi[0], phi[1], 0), along(-std::sin(phi[2]), std::cos(phi[2]), 0);
    const Eigen::Vector3d C = centre - h * along, D = centre + h * along;
    EXPECT_LT((nd[0] - A).norm(), 1e-12);
    EXPECT_LT((nd[1] - B).norm(), 1e-12);
    EXPECT_LT((nd[2] - C).norm(), 1e-12);
    EXPECT_LT((nd[3] - D).norm(), 1e-12);
    double real[3];
    ASSERT_EQ(pl->inverseKinematics(phi, real, nullptr), KinematicsStatus::Ok);
    EXPECT_NEAR(real[0], (C - A).norm(), 1e-12);
    EXPECT_NEAR(real[1], (D - B).norm(), 1e-12);
    EXPECT_NEAR(real[2], (D - A).norm(), 1e-12);
  }
}

TEST(PlanarModule, ForwardAndInverseKinematicsRoundTrip) {
  auto m = loadManipulator("planar-12dof");
  const auto* pl = dynamic_cast<const PlanarTrussModule*>(m->elements()[0].get());
  ASSERT_NE(pl, nullptr);
  std::mt19937 rng(100);
  for (int n = 0; n < 500; ++n) {
    // Real -> virtual -> real, and the nodes of the result have the given member lengths (a
    // check of the FK that does not go through the IK).
    double real[3];
    samplePlanarReal(pl->params(), rng, real);
    double phi[3], back[3];
    ASSERT_EQ(pl->forwardKinematics(real, phi, nullptr), KinematicsStatus::Ok);
    const auto nd = pl->nodes(phi);
    EXPECT_NEAR((nd[2] - nd[0]).norm(), real[0], 1e-9);
    EXPECT_NEAR((nd[3] - nd[1]).norm(), real[1], 1e-9);
    EXPECT_NEAR((nd[3] - nd[0]).norm(), real[2], 1e-9);
    EXPECT_NEAR((nd[3] - nd[2]).norm(), 10.0, 1e-9);
    ASSERT_EQ(pl->inverseKinematics(phi, back, nullptr), KinematicsStatus::Ok);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(back[k], real[k], 1e-9);
    // Virtual -> real -> virtual.
    const double q[3] = {uniform(rng, 8, 15), uniform(rng, -3, 3), uniform(rng, -0.6, 0.6)};
    double r[3], q2[3];
    ASSERT_EQ(pl->inverseKinematics(q, r, nullptr), KinematicsStatus::Ok);
    ASSERT_EQ(pl->forwardKinematics(r, q2, nullptr), KinematicsStatus::Ok);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(q2[k], q[k], 1e-9);
  }
}

TEST(PlanarModule, UnassemblableLengthsFailCleanly) {
  auto m = loadManipulator("planar-12dof");
  const auto* pl = dynamic_cast<const PlanarTrussModule*>(m->elements()[0].get());
  ASSERT_NE(pl, nullptr);
  // Triangle A-B-D with |AB| = 10 cannot have L2 = 2, L3 = 30; A-C-D cannot have L1 = 2, L3 = 15.
  const double inf = std::numeric_limits<double>::infinity(), nan = std::nan("");
  for (auto real : {std::array<double, 3>{12, 2, 30}, std::array<double, 3>{2, 12, 15},
                    std::array<double, 3>{0, 12, 15}, std::array<double, 3>{12, 12, -1},
                    std::array<double, 3>{inf, 12, 15}, std::array<double, 3>{12, inf, 15},
                    std::array<double, 3>{12, 12, inf}, std::array<double, 3>{12, nan, 15}}) {
    double phi[3] = {0, 0, 0};
    EXPECT_EQ(pl->forwardKinematics(real.data(), phi, nullptr), KinematicsStatus::Unassemblable)
        << real[0] << ", " << real[1] << ", " << real[2];
    for (double q : phi) EXPECT_TRUE(std::isfinite(q));
  }
  // Virtual joints that are not numbers have no real lengths either.
  for (auto phi : {std::array<double, 3>{nan, 0, 0}, std::array<double, 3>{12, inf, 0},
                   std::array<double, 3>{12, 0, nan}}) {
    double real[3] = {0, 0, 0}, jac[9] = {};
    EXPECT_EQ(pl->inverseKinematics(phi.data(), real, nullptr), KinematicsStatus::Unassemblable);
    EXPECT_EQ(pl->inverseKinematics(phi.data(), real, jac), KinematicsStatus::Unassemblable);
  }
}

}  // namespace

namespace {

// Element frames into caller storage: the same frames as the allocating form, the first the
// base frame, the last the frame that the tool offset takes to the chain's own FK of {P}.
TEST(ModuleKinematics, ElementFramesIntoStorageEndAtTheChainsTool) {
  for (const char* config : {"sers-8dof", "planar-12dof", "hyper-30dof"}) {
    auto m = loadManipulator(config);
    std::mt19937 rng(4242);
    const VirtualChain& exact = m->chain(VirtualModel::Exact);
    std::vector<Pose> steps(static_cast<std::size_t>(exact.stepCount()));
    std::vector<Pose> frames(m->elements().size() + 1);
    for (int n = 0; n < 10; ++n) {
      JointVector real = sampleReal(*m, rng), phi;
      ASSERT_EQ(m->realToVirtual(real, phi), KinematicsStatus::Ok) << config;
      m->elementFrames(phi, steps.data(), frames.data());
      const std::vector<Pose> allocated = m->elementFrames(phi);
      ASSERT_EQ(allocated.size(), frames.size());
      for (std::size_t e = 0; e < frames.size(); ++e)
        EXPECT_TRUE(frames[e].isApprox(allocated[e], 0.0)) << config << " element " << e;
      EXPECT_TRUE(frames.front().isApprox(Pose::Identity(), 0.0));
      EXPECT_LT(positionError(matrixOf(frames.back() * m->tool()), matrixOf(exact.forward(phi))),
                1e-9)
          << config;
    }
  }
}

// The members an element reports are the members of the manipulator's geometry, in order, and
// every actuator member is as long as module IK says its real joint is.
TEST(ModuleKinematics, ElementTrussIsTheGeometryAndItsActuatorsHaveTheRealLengths) {
  for (const char* config : {"sers-8dof", "planar-12dof", "hyper-30dof"}) {
    auto m = loadManipulator(config);
    std::mt19937 rng(99);
    for (int n = 0; n < 10; ++n) {
      JointVector real = sampleReal(*m, rng), phi, back;
      ASSERT_EQ(m->realToVirtual(real, phi), KinematicsStatus::Ok) << config;
      ASSERT_EQ(m->virtualToReal(phi, back), KinematicsStatus::Ok);
      const TrussGeometry g = m->geometry(phi);
      const std::vector<Pose> frames = m->elementFrames(phi);
      std::size_t member = 0;
      int actuators = 0;
      for (std::size_t e = 0; e < m->elements().size(); ++e) {
        const ElementSlice& sl = m->slice(static_cast<int>(e));
        ElementTruss t;
        ASSERT_TRUE(m->elements()[e]->truss(phi.data() + sl.virtualOffset, frames[e], frames[e + 1],
                                            sl.realOffset, t));
        for (int k = 0; k < t.memberCount; ++k, ++member) {
          const TrussMember& tm = t.members[static_cast<std::size_t>(k)];
          ASSERT_LT(member, g.members.size());
          const TrussMember& gm = g.members[member];
          EXPECT_EQ(tm.kind, gm.kind);
          EXPECT_EQ(tm.realIndex, gm.realIndex);
          const Eigen::Vector3d a = t.nodes[static_cast<std::size_t>(tm.a)];
          const Eigen::Vector3d b = t.nodes[static_cast<std::size_t>(tm.b)];
          EXPECT_EQ((a - g.nodes[static_cast<std::size_t>(gm.a)]).norm(), 0.0);
          EXPECT_EQ((b - g.nodes[static_cast<std::size_t>(gm.b)]).norm(), 0.0);
          if (tm.kind == MemberKind::Actuator) {
            ++actuators;
            EXPECT_NEAR((b - a).norm(), back[tm.realIndex], 1e-9) << config << " " << tm.realIndex;
          }
        }
      }
      EXPECT_EQ(member, g.members.size()) << config;
      EXPECT_GT(actuators, 0) << config;
    }
  }
}

}  // namespace
