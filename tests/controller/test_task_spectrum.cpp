// The small task-space linear algebra of the controller (vgt/controller/task_spectrum.hpp),
// against Eigen's dense solvers as the independent reference.
#include "controller/task_spectrum.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <cstdio>
#include <random>

using namespace vgt;
using detail::ExtremeEigenvalues;
using detail::SmallCholesky;

namespace {

// Q diag(lambda) Q^T with Q a rotation by `angle` in the planes (0,1), (2,3) and (1,4) on top
// of a fixed random orthogonal basis: a smooth path of symmetric matrices whose eigenvectors
// turn as the angle grows.
TaskSquareMatrix spd(const Eigen::VectorXd& lambda, double angle, const Eigen::MatrixXd& q0) {
  const int m = static_cast<int>(lambda.size());
  Eigen::MatrixXd g = Eigen::MatrixXd::Identity(m, m);
  auto turn = [&](int p, int q, double a) {
    Eigen::MatrixXd r = Eigen::MatrixXd::Identity(m, m);
    r(p, p) = r(q, q) = std::cos(a);
    r(p, q) = -std::sin(a);
    r(q, p) = std::sin(a);
    g = g * r;
  };
  turn(0, 1, angle);
  if (m > 3) turn(2, 3, 0.7 * angle);
  if (m > 4) turn(1, 4, 1.3 * angle);
  const Eigen::MatrixXd q = q0 * g;
  return q * lambda.asDiagonal() * q.transpose();
}

Eigen::MatrixXd randomOrthogonal(int m, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::MatrixXd a(m, m);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) a(i, j) = n(rng);
  return Eigen::HouseholderQR<Eigen::MatrixXd>(a).householderQ();
}

}  // namespace

TEST(SmallCholesky, SolvesAndDeterminantMatchEigen) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int m = 1; m <= 6; ++m) {
    Eigen::MatrixXd j(m, 9);
    for (int r = 0; r < m; ++r)
      for (int c = 0; c < 9; ++c) j(r, c) = u(rng) * (r < 3 ? 30.0 : 1.0);
    TaskJacobian jt = j;
    TaskSquareMatrix a;
    detail::gram(jt, a);
    ASSERT_LT((Eigen::MatrixXd(a) - j * j.transpose()).norm(), 1e-12 * (j * j.transpose()).norm());
    for (double shift : {0.0, 0.25}) {
      SmallCholesky c;
      ASSERT_TRUE(c.compute(a, shift));
      const Eigen::MatrixXd as = Eigen::MatrixXd(a) + shift * Eigen::MatrixXd::Identity(m, m);
      const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(m, -1.0, 2.0);
      TaskVector x;
      c.solve(TaskVector(b), x);
      EXPECT_LT((as * Eigen::VectorXd(x) - b).norm(), 1e-10 * b.norm() * as.norm()) << "m " << m;
      EXPECT_NEAR(c.sqrtDeterminant(), std::sqrt(as.determinant()),
                  1e-9 * std::sqrt(as.determinant()));
    }
  }
  // Not positive definite: refused, and shift I - A factors exactly when shift > lambda_max.
  TaskSquareMatrix a = TaskSquareMatrix::Zero(3, 3);
  a.diagonal() << 4.0, 1.0, -1e-3;
  SmallCholesky c;
  EXPECT_FALSE(c.compute(a));
  EXPECT_FALSE(c.ok());
  EXPECT_TRUE(c.compute(a, 2e-3));
  EXPECT_FALSE(c.compute(a, 3.999, -1.0));
  EXPECT_TRUE(c.compute(a, 4.001, -1.0));
}

TEST(ExtremeEigenvalues, WarmStartTracksASmoothPathExactly) {
  // The spread of SERS's J J^T: three position directions of order 1e4, two rotations of
  // order 1 (in^2 against rad^2).
  std::mt19937 rng(11);
  const Eigen::MatrixXd q0 = randomOrthogonal(5, rng);
  ExtremeEigenvalues ev;
  int warm = 0, solves = 0;
  for (int k = 0; k < 400; ++k) {
    const double t = 0.004 * k;
    Eigen::VectorXd lambda(5);
    lambda << 6.4e4 + 900 * std::sin(t), 2.1e4, 9.0e3 - 300 * t, 0.9 + 0.2 * std::cos(3 * t),
        0.6 - 0.1 * t;
    const TaskSquareMatrix a = spd(lambda, 0.8 * t, q0);
    ev.update(a);
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ref{Eigen::MatrixXd(a)};
    const Eigen::VectorXd e = ref.eigenvalues();
    ASSERT_NEAR(ev.lambdaMin(), e[0], 1e-9 * e[0]) << "step " << k;
    ASSERT_NEAR(ev.lambdaMax(), e[4], 1e-12 * e[4]) << "step " << k;
    warm += ev.lastIterations() >= 0;
    if (ev.lastIterations() >= 0) solves += ev.lastIterations();
  }
  // The point of the class: along a motion it almost never needs the full decomposition.
  EXPECT_GT(warm, 390);
  // And the extrapolated warm start makes one inverse-iteration solve per extreme enough on
  // almost every step (without the extrapolation this path takes four a step).
  std::printf("solves per warm update: %.3f\n", static_cast<double>(solves) / warm);
  EXPECT_LT(static_cast<double>(solves) / warm, 2.2);
}

TEST(ExtremeEigenvalues, CrossingEigenvaluesAreNotMissed) {
  // The two smallest eigenvalues cross: the warm vector keeps following the one that becomes
  // the second smallest, and only the inertia certificate notices.
  std::mt19937 rng(3);
  const Eigen::MatrixXd q0 = randomOrthogonal(5, rng);
  ExtremeEigenvalues ev;
  for (int k = 0; k <= 200; ++k) {
    const double s = k / 200.0;
    Eigen::VectorXd lambda(5);
    // Fixed eigenvectors: only the values move, so the warm vector is an exact eigenvector
    // of the wrong eigenvalue after the crossing at s = 0.5.
    lambda << 5e3, 2e3 * (1 - s) + 1.0, 800.0, 0.5 + s, 1.5 - s;
    const TaskSquareMatrix a = spd(lambda, 0.0, q0);
    ev.update(a);
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ref{Eigen::MatrixXd(a)};
    ASSERT_NEAR(ev.lambdaMin(), ref.eigenvalues()[0], 1e-9 * ref.eigenvalues()[4]) << "s " << s;
    ASSERT_NEAR(ev.lambdaMax(), ref.eigenvalues()[4], 1e-9 * ref.eigenvalues()[4]) << "s " << s;
  }
}

TEST(ExtremeEigenvalues, SingularAndRandomMatrices) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ExtremeEigenvalues ev;
  for (int trial = 0; trial < 200; ++trial) {
    const int m = 2 + trial % 5;
    // Rank m - 1 on every third trial: lambda_min is 0 to round-off.
    const int cols = trial % 3 == 0 ? m - 1 : m + 3;
    Eigen::MatrixXd j(m, cols);
    for (int r = 0; r < m; ++r)
      for (int c = 0; c < cols; ++c) j(r, c) = u(rng);
    const Eigen::MatrixXd a = j * j.transpose();
    ev.update(TaskSquareMatrix(a));
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ref(a);
    const double lmax = ref.eigenvalues()[m - 1];
    EXPECT_NEAR(ev.lambdaMin(), std::max(ref.eigenvalues()[0], 0.0), 1e-12 * lmax)
        << "trial " << trial;
    EXPECT_NEAR(ev.lambdaMax(), lmax, 1e-12 * lmax) << "trial " << trial;
  }
}
