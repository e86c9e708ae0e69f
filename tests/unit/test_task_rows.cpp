// Row selection for the controlled task components (Eq. 6) and the frame change of Eq. 4.
#include "vgt/config.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace vgt;

TEST(TaskRows, SersDropsRotationAboutXp) {
  const auto m = loadManipulator("sers-8dof");
  ASSERT_EQ(m->task().count(), 5);
  EXPECT_FALSE(m->task().controls(TaskComponent::Wx));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Jacobian j(6, 8);
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 8; ++c) j(r, c) = u(rng);
  TaskJacobian rows;
  selectTaskRows(j, m->task(), rows);
  ASSERT_EQ(rows.rows(), 5);
  ASSERT_EQ(rows.cols(), 8);
  // Rows vx, vy, vz, then wy, wz: the fourth row of the full Jacobian is the one removed.
  const int kept[5] = {0, 1, 2, 4, 5};
  for (int r = 0; r < 5; ++r) EXPECT_EQ((rows.row(r) - j.row(kept[r])).norm(), 0.0) << r;

  Twist t;
  t << 1, 2, 3, 4, 5, 6;
  TaskVector tv;
  selectTaskRows(t, m->task(), tv);
  ASSERT_EQ(tv.size(), 5);
  EXPECT_EQ(tv[3], 5.0);
}

TEST(TaskRows, RotatedJacobianPredictsTheTwistInTheNewFrame) {
  // Eq. 4: ^P J dPhi must be the twist of {P} expressed in {P}: compare with R^T (^B J dPhi).
  const auto m = loadManipulator("sers-8dof");
  const VirtualChain& ch = m->chain(VirtualModel::Exact);
  JointVector phi = m->neutralVirtual();
  phi[1] = 0.3;
  phi[2] = 0.1;
  phi[3] = -0.2;
  Pose pose;
  Jacobian jb;
  ch.evaluate(phi, pose, jb);
  Jacobian jp = jb;
  rotateJacobian(pose.linear().transpose(), jp);
  JointVector dphi(8);
  dphi << 0.1, -0.2, 0.05, 0.03, 0.4, -0.02, 0.07, -0.3;
  const Twist twB = jb * dphi;
  const Twist twP = jp * dphi;
  EXPECT_LT((twP.head<3>() - pose.linear().transpose() * twB.head<3>()).norm(), 1e-12);
  EXPECT_LT((twP.tail<3>() - pose.linear().transpose() * twB.tail<3>()).norm(), 1e-12);
  EXPECT_GT(twP.norm(), 1e-3);
}
