// Virtual serial kinematics: the SERS chain is Table 1 as printed, and the
// analytic Jacobian of every built-in chain, in {B} and in {P} (Eq. 4), agrees with central
// finite differences of the forward kinematics.

#include "kinematics_test_support.hpp"

#include <gtest/gtest.h>

namespace {

using namespace vgt;
using namespace vgt::test;

// Table 1, rows 1-10, with the design values H1 = 64, H2 = 60 of Sec. 4.1. Phi is ordered as
// Eq. 7: (theta1, theta2, alpha1, beta1, r1, alpha2, beta2, r2). `tau1`, `tau2` are extra
// rotations about x after rows 6 and 10's RotX(90), zero for the table as printed.
Eigen::Matrix4d table1(const JointVector& phi, double tau1 = 0.0, double tau2 = 0.0) {
  const double H1 = 64.0, H2 = 60.0;
  const double th1 = phi[0], th2 = phi[1], a1 = phi[2], b1 = phi[3], r1 = phi[4];
  const double a2 = phi[5], b2 = phi[6], r2 = phi[7];
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  t *= dhRow(0, 0, 0, th1);                           // 1
  t *= dhRow(deg(90), 0, 0, th2);                     // 2
  t *= dhRow(0, H1 + r1, 0, 0);                       // 3
  t *= dhRow(0, 0, 0, a1);                            // 4
  t *= dhRow(deg(-90), 0, 0, b1);                     // 5
  t *= rotX(deg(90)) * rotX(tau1) * transX(H2 + r1);  // 6: alpha_5 = 90, a_5 = H2 + r1
  t *= dhRow(0, r2, 0, 0);                            // 7
  t *= dhRow(0, 0, 0, a2);                            // 8
  t *= dhRow(deg(-90), 0, 0, b2);                     // 9
  t *= rotX(deg(90)) * rotX(tau2) * transX(r2);       // 10
  return t;
}

JointVector randomSersVirtual(std::mt19937& rng) {
  return toJoint({uniform(rng, -kPi, kPi), uniform(rng, deg(1), deg(90)), uniform(rng, -0.7, 0.7),
                  uniform(rng, -0.7, 0.7), uniform(rng, 20.0, 30.0), uniform(rng, -0.7, 0.7),
                  uniform(rng, -0.7, 0.7), uniform(rng, 15.0, 24.0)});
}

TEST(VirtualChain, SersJointOrderIsThatOfTheSpec) {
  auto m = loadManipulator("sers-8dof");
  const std::vector<std::string> virt = {"theta1", "theta2", "alpha1", "beta1",
                                         "r1",     "alpha2", "beta2",  "r2"};
  const std::vector<std::string> real = {"theta1", "theta2", "L11", "L21",
                                         "L31",    "L12",    "L22", "L32"};
  EXPECT_EQ(m->virtualNames(), virt);
  EXPECT_EQ(m->realNames(), real);
}

TEST(VirtualChain, SersPaperModelIsTable1) {
  auto m = loadManipulator("sers-8dof");
  const VirtualChain& chain = m->chain(VirtualModel::Paper);
  std::mt19937 rng(20260101);
  for (int n = 0; n < 500; ++n) {
    const JointVector phi = randomSersVirtual(rng);
    const Eigen::Matrix4d want = table1(phi);
    const Eigen::Matrix4d got = matrixOf(chain.forward(phi));
    ASSERT_LT(positionError(want, got), 1e-10) << "phi = " << phi.transpose();
    ASSERT_LT(rotationError(want, got), 1e-12) << "phi = " << phi.transpose();
    ASSERT_LT((want.row(3) - got.row(3)).norm(), 1e-15);
  }
}

TEST(VirtualChain, SersStartPoseIsTable1AtTheSec41Start) {
  // At Phi = (0, 1 deg, 0, 0, r1, 0, 0, r2) the truss is straight and {P} lies on the pitched
  // axis at H1 + 2 r1 + H2 + 2 r2 from the base, whatever the model.
  auto m = loadManipulator("sers-8dof");
  const JointVector phi = toJoint({0, deg(1), 0, 0, 26.64, 0, 0, 20.72});
  const double reach = 64 + 2 * 26.64 + 60 + 2 * 20.72;
  for (auto model : {VirtualModel::Paper, VirtualModel::Exact}) {
    const Pose p = m->chain(model).forward(phi);
    EXPECT_NEAR(p.translation().x(), reach * std::cos(deg(1)), 1e-9);
    EXPECT_NEAR(p.translation().y(), 0.0, 1e-9);
    EXPECT_NEAR(p.translation().z(), reach * std::sin(deg(1)), 1e-9);
  }
}

TEST(VirtualChain, SersExactModelIsTable1WithTheDependentTwist) {
  // The spec's exact model: each module's gimbal followed by RotX(tau), tau = 2 atan(tan(a/2)
  // tan(b/2)), about the truss axis.
  auto m = loadManipulator("sers-8dof");
  const VirtualChain& chain = m->chain(VirtualModel::Exact);
  std::mt19937 rng(20260102);
  for (int n = 0; n < 500; ++n) {
    const JointVector phi = randomSersVirtual(rng);
    const double tau1 = 2.0 * std::atan(std::tan(phi[2] / 2) * std::tan(phi[3] / 2));
    const double tau2 = 2.0 * std::atan(std::tan(phi[5] / 2) * std::tan(phi[6] / 2));
    const Eigen::Matrix4d want = table1(phi, tau1, tau2);
    const Eigen::Matrix4d got = matrixOf(chain.forward(phi));
    ASSERT_LT(positionError(want, got), 1e-10) << "phi = " << phi.transpose();
    ASSERT_LT(rotationError(want, got), 1e-12) << "phi = " << phi.transpose();
  }
}

// Every kind of serial element in one chain: static links as a D-H row and as xyz/rpy, a
// revolute joint with a D-H offset d, a prismatic joint and a tool offset, none of which the
// built-in configs exercise.
const char* kMixedChain = R"({
  "format": "vgt-manipulator", "version": 1, "name": "mixed",
  "chain": [
    {"type": "static", "name": "s1", "dh": {"alpha": 30, "a": 5, "theta": 40, "d": 7}},
    {"type": "static", "name": "s2", "xyz": [1, 2, 3], "rpy": [10, 20, 30]},
    {"type": "revolute", "name": "q1", "dh": {"alpha": -90, "a": 2, "theta": 15, "d": 4}, "limits": {"min": -90, "max": 90}},
    {"type": "prismatic", "name": "q2", "dh": {"alpha": 45, "a": 1, "theta": 10, "d": 2}, "limits": {"min": 0, "max": 10}},
    {"type": "revolute", "name": "q3", "dh": {"alpha": 60, "a": 3}, "limits": {"min": -90, "max": 90}}
  ],
  "tool": {"xyz": [0.5, -1, 2], "rpy": [-20, 35, 50], "controlled": ["vx", "vy", "vz"]}
})";

Eigen::Matrix4d mixedChain(const JointVector& q) {
  const Eigen::Matrix4d s2 = [] {
    Eigen::Matrix4d t = rotZ(deg(30)) * rotY(deg(20)) * rotX(deg(10));
    t.block<3, 1>(0, 3) = Eigen::Vector3d(1, 2, 3);
    return t;
  }();
  Eigen::Matrix4d tool = rotZ(deg(50)) * rotY(deg(35)) * rotX(deg(-20));
  tool.block<3, 1>(0, 3) = Eigen::Vector3d(0.5, -1, 2);
  return dhRow(deg(30), 5, 7, deg(40)) * s2 * dhRow(deg(-90), 2, 4, deg(15) + q[0]) *
         dhRow(deg(45), 1, 2 + q[1], deg(10)) * dhRow(deg(60), 3, 0, q[2]) * tool;
}

TEST(VirtualChain, SerialJointsStaticLinksAndToolFollowModifiedDh) {
  auto m = parseManipulator(kMixedChain, "mixed chain");
  ASSERT_EQ(m->virtualDof(), 3);
  std::mt19937 rng(20260103);
  for (auto model : {VirtualModel::Paper, VirtualModel::Exact}) {
    const VirtualChain& chain = m->chain(model);
    for (int n = 0; n < 200; ++n) {
      const JointVector q =
          toJoint({uniform(rng, -1.5, 1.5), uniform(rng, 0, 10), uniform(rng, -1.5, 1.5)});
      const Eigen::Matrix4d want = mixedChain(q), got = matrixOf(chain.forward(q));
      ASSERT_LT(positionError(want, got), 1e-12) << q.transpose();
      ASSERT_LT(rotationError(want, got), 1e-12) << q.transpose();
    }
  }
}

// Central differences of forward(): the linear rows are dp/dq, the angular rows vee(dR/dq R^T)
// in {B} or vee(R^T dR/dq) in {P}. h = 1e-6 keeps both truncation (h^2) and rounding (eps/h)
// errors near 1e-9 of the chain's size.
Jacobian finiteDifferenceJacobian(const VirtualChain& chain, const JointVector& phi, bool inP) {
  const double h = 1e-6;
  Jacobian j(6, chain.dof());
  const Pose p0 = chain.forward(phi);
  const Eigen::Matrix3d R = p0.linear();
  for (int i = 0; i < chain.dof(); ++i) {
    JointVector plus = phi, minus = phi;
    plus[i] += h;
    minus[i] -= h;
    const Pose pp = chain.forward(plus), pm = chain.forward(minus);
    const Eigen::Vector3d dp = (pp.translation() - pm.translation()) / (2 * h);
    const Eigen::Matrix3d dR = (pp.linear() - pm.linear()) / (2 * h);
    if (inP) {
      j.col(i) << R.transpose() * dp, vee(R.transpose() * dR);
    } else {
      j.col(i) << dp, vee(dR * R.transpose());
    }
  }
  return j;
}

void checkJacobians(const std::string& config, VirtualModel model, std::uint32_t seed,
                    int samples) {
  SCOPED_TRACE(config + (model == VirtualModel::Exact ? " exact" : " paper"));
  auto m =
      config == "mixed" ? parseManipulator(kMixedChain, "mixed chain") : loadManipulator(config);
  const VirtualChain& chain = m->chain(model);
  ASSERT_EQ(chain.dof(), m->virtualDof());
  std::mt19937 rng(seed);
  for (int n = 0; n < samples; ++n) {
    const JointVector phi = perturbedVirtual(*m, rng);
    Pose pose;
    Jacobian jb;
    chain.evaluate(phi, pose, jb);
    ASSERT_EQ(jb.cols(), m->virtualDof());
    // evaluate() and forward() must agree on the pose the Jacobian belongs to.
    ASSERT_LT(positionError(pose.matrix(), chain.forward(phi).matrix()), 1e-12);
    ASSERT_LT(rotationError(pose.matrix(), chain.forward(phi).matrix()), 1e-12);

    const Jacobian fdB = finiteDifferenceJacobian(chain, phi, false);
    const double scaleB = std::max(1.0, fdB.cwiseAbs().maxCoeff());
    ASSERT_LT((jb - fdB).cwiseAbs().maxCoeff(), 1e-6 * scaleB)
        << "in {B}, phi = " << phi.transpose() << "\nanalytic\n"
        << jb << "\nfinite differences\n"
        << fdB;

    // Eq. 4 with ^P_B R = (^B_P R)^T.
    Jacobian jp = jb;
    rotateJacobian(pose.linear().transpose(), jp);
    const Jacobian fdP = finiteDifferenceJacobian(chain, phi, true);
    const double scaleP = std::max(1.0, fdP.cwiseAbs().maxCoeff());
    ASSERT_LT((jp - fdP).cwiseAbs().maxCoeff(), 1e-6 * scaleP)
        << "in {P}, phi = " << phi.transpose() << "\nanalytic\n"
        << jp << "\nfinite differences\n"
        << fdP;

    // Eq. 4 applied to a rate command gives the same {P} twist as the rotated Jacobian.
    JointVector rate(m->virtualDof());
    for (int i = 0; i < rate.size(); ++i) rate[i] = uniform(rng, -1.0, 1.0);
    const Twist tb = jb * rate;
    const Twist tp = jp * rate;
    ASSERT_LT((rotateTwist(pose.linear().transpose(), tb) - tp).norm(),
              1e-9 * std::max(1.0, tp.norm()));
  }
}

TEST(VirtualChainJacobian, Sers8MatchesFiniteDifferences) {
  checkJacobians("sers-8dof", VirtualModel::Paper, 11, 60);
  checkJacobians("sers-8dof", VirtualModel::Exact, 12, 60);
}

TEST(VirtualChainJacobian, Sers6MatchesFiniteDifferences) {
  checkJacobians("sers-6dof", VirtualModel::Paper, 21, 60);
  checkJacobians("sers-6dof", VirtualModel::Exact, 22, 60);
}

TEST(VirtualChainJacobian, Planar12MatchesFiniteDifferences) {
  checkJacobians("planar-12dof", VirtualModel::Paper, 31, 60);
  checkJacobians("planar-12dof", VirtualModel::Exact, 32, 60);
}

TEST(VirtualChainJacobian, Hyper30MatchesFiniteDifferences) {
  checkJacobians("hyper-30dof", VirtualModel::Paper, 41, 8);
  checkJacobians("hyper-30dof", VirtualModel::Exact, 42, 8);
}

TEST(VirtualChainJacobian, MixedSerialChainMatchesFiniteDifferences) {
  // The tool offset moves the Jacobian's reference point off the last joint frame.
  checkJacobians("mixed", VirtualModel::Exact, 51, 60);
}

TEST(VirtualChainJacobian, CoupledRColumnIsTheSumOfBothTable1Columns) {
  // The paper's 6x10 -> 6x8 step: r1 drives rows 3 and 6 (both along x of their frames), so
  // its column is the sum of two prismatic columns. At the straight start both x axes are
  // the truss axis and r1's column is twice that axis.
  auto m = loadManipulator("sers-8dof");
  const JointVector phi = toJoint({0.3, deg(20), 0, 0, 26.64, 0, 0, 20.72});
  Pose pose;
  Jacobian j;
  m->chain(VirtualModel::Paper).evaluate(phi, pose, j);
  const Eigen::Vector3d axis = pose.linear().col(0);
  EXPECT_LT((j.col(4).head<3>() - 2.0 * axis).norm(), 1e-12);
  EXPECT_LT(j.col(4).tail<3>().norm(), 1e-12);
  EXPECT_LT((j.col(7).head<3>() - 2.0 * axis).norm(), 1e-12);
}

}  // namespace
