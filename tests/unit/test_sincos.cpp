// vgt::sinCos against the C library: the control step's chain pass and module IK use it in
// place of std::sin / std::cos (core/include/vgt/sincos.hpp).
#include "sincos.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

namespace {

// Two units in the last place of values in [0.5, 1) (one ulp there is eps / 2): the result may
// differ from the correctly rounded value by that much in absolute terms.
constexpr double kTwoUlpAtOne = std::numeric_limits<double>::epsilon();

TEST(SinCos, MatchesTheLibraryOverJointRangesAndBeyond) {
  std::mt19937_64 rng(20261213);
  for (double range : {1e-6, 0.5, std::numbers::pi, 10.0, 1000.0, 9.9e4}) {
    std::uniform_real_distribution<double> u(-range, range);
    double worst = 0.0;
    for (int i = 0; i < 200000; ++i) {
      const double x = u(rng);
      double s = 0.0, c = 0.0;
      vgt::sinCos(x, s, c);
      worst = std::max({worst, std::abs(s - std::sin(x)), std::abs(c - std::cos(x))});
      ASSERT_LE(s * s + c * c, 1.0 + 4 * kTwoUlpAtOne) << x;
    }
    EXPECT_LE(worst, kTwoUlpAtOne) << "range " << range;
  }
}

TEST(SinCos, QuadrantBoundariesAndSmallAngles) {
  for (int k = -8; k <= 8; ++k)
    for (double eps : {-1e-9, 0.0, 1e-9}) {
      const double x = k * std::numbers::pi / 4.0 + eps;
      double s = 0.0, c = 0.0;
      vgt::sinCos(x, s, c);
      EXPECT_NEAR(s, std::sin(x), kTwoUlpAtOne) << x;
      EXPECT_NEAR(c, std::cos(x), kTwoUlpAtOne) << x;
    }
  // Small angles keep their relative accuracy: below 1e-8, sin x = x and cos x = 1 in double.
  for (double x : {1e-300, 1e-20, 1e-10, -3e-9}) {
    double s = 0.0, c = 0.0;
    vgt::sinCos(x, s, c);
    EXPECT_EQ(s, x);
    EXPECT_EQ(c, 1.0);
  }
}

TEST(SinCos, HugeAndNonFiniteArgumentsGoToTheLibrary) {
  for (double x : {1e5, -3.7e7, 1e300}) {
    double s = 0.0, c = 0.0;
    vgt::sinCos(x, s, c);
    EXPECT_EQ(s, std::sin(x));
    EXPECT_EQ(c, std::cos(x));
  }
  double s = 0.0, c = 0.0;
  vgt::sinCos(std::numeric_limits<double>::quiet_NaN(), s, c);
  EXPECT_TRUE(std::isnan(s) && std::isnan(c));
  vgt::sinCos(std::numeric_limits<double>::infinity(), s, c);
  EXPECT_TRUE(std::isnan(s) && std::isnan(c));
}

}  // namespace
