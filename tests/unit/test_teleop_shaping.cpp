// Input shaping of a 6-axis device: the expected rates are worked out by hand from the
// definitions in shaping.hpp (deadband rescaled to start at zero, cubic = linear cubed,
// gain and sign per axis, locks), not read back from the code.
#include "vgt/teleop/shaping.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace vgt::teleop {
namespace {

Twist one(int c, double v) {
  Twist t = Twist::Zero();
  t[c] = v;
  return t;
}

TEST(TeleopShaping, DeadbandCommandsNothingAndRateStartsFromZeroAtItsEdge) {
  ShapingSettings s;
  s.deadband = 0.2;
  for (int c = 0; c < 6; ++c) {
    EXPECT_TRUE(shape(one(c, 0.19), s).isZero(0.0)) << c;
    EXPECT_TRUE(shape(one(c, -0.2), s).isZero(0.0)) << c;
    // 0.6 is 0.4 past the edge of a band 0.8 wide: half rate.
    EXPECT_NEAR(shape(one(c, 0.6), s)[c], 0.5, 1e-12) << c;
    EXPECT_NEAR(shape(one(c, -0.6), s)[c], -0.5, 1e-12) << c;
    EXPECT_NEAR(shape(one(c, 1.0), s)[c], 1.0, 1e-12) << c;
    // Just past the edge the rate is tiny, not the deadband's 0.2.
    EXPECT_LT(std::abs(shape(one(c, 0.2 + 1e-6), s)[c]), 1e-5) << c;
  }
}

TEST(TeleopShaping, CubicIsLinearCubedAndKeepsSign) {
  ShapingSettings lin, cub;
  lin.deadband = cub.deadband = 0.1;
  cub.sensitivity = Sensitivity::Cubic;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 200; ++k) {
    Twist d;
    for (int c = 0; c < 6; ++c) d[c] = u(rng);
    const Twist l = shape(d, lin), q = shape(d, cub);
    for (int c = 0; c < 6; ++c) EXPECT_NEAR(q[c], l[c] * l[c] * l[c], 1e-12);
  }
  // Half rate linear is an eighth cubic: 0.55 is half-way through a band 0.9 wide.
  EXPECT_NEAR(shape(one(2, 0.55), cub)[2], 0.125, 1e-12);
}

TEST(TeleopShaping, InversionAndGainPerAxis) {
  ShapingSettings s;
  s.deadband = 0.0;
  s.axes[1].invert = true;
  s.axes[4].gain = 0.25;
  const Twist d = (Twist() << 0.5, 0.5, 0.5, 0.5, 0.5, 0.5).finished();
  const Twist r = shape(d, s);
  EXPECT_NEAR(r[0], 0.5, 1e-12);
  EXPECT_NEAR(r[1], -0.5, 1e-12);
  EXPECT_NEAR(r[4], 0.125, 1e-12);
  EXPECT_NEAR(r[5], 0.5, 1e-12);
}

TEST(TeleopShaping, NeutralIsSubtractedAndResultClamped) {
  ShapingSettings s;
  s.deadband = 0.1;
  s.neutral = one(3, 0.3);  // a device that rests at 0.3 on rx
  EXPECT_TRUE(atNeutral(one(3, 0.35), s));
  EXPECT_TRUE(shape(one(3, 0.35), s).isZero(0.0));
  // 0.3 + 0.55 is half-way through the band past neutral.
  EXPECT_NEAR(shape(one(3, 0.85), s)[3], 0.5, 1e-12);
  // Below neutral by more than full travel: clamped to full rate.
  EXPECT_NEAR(shape(one(3, -1.0), s)[3], -1.0, 1e-12);
  EXPECT_FALSE(atNeutral(one(3, 0.0), s));  // 0.3 from neutral
}

TEST(TeleopShaping, LocksKeepOnlyWhatTheyAllow) {
  ShapingSettings s;
  s.deadband = 0.0;
  const Twist d = (Twist() << 0.1, -0.7, 0.3, 0.6, -0.2, 0.65).finished();
  s.lock = Lock::TranslationOnly;
  EXPECT_TRUE(shape(d, s).isApprox((Twist() << 0.1, -0.7, 0.3, 0, 0, 0).finished()));
  s.lock = Lock::RotationOnly;
  EXPECT_TRUE(shape(d, s).isApprox((Twist() << 0, 0, 0, 0.6, -0.2, 0.65).finished()));
  s.lock = Lock::DominantAxis;  // |-0.7| is the largest
  EXPECT_TRUE(shape(d, s).isApprox(one(1, -0.7)));
  s.lock = Lock::SingleComponent;
  for (int c = 0; c < 6; ++c) {
    s.component = c;
    EXPECT_TRUE(shape(d, s).isApprox(one(c, d[c]))) << c;
  }
}

TEST(TeleopShaping, DominantAxisComparesShapedRates) {
  // z is deflected further, but its gain of 0.5 makes its rate the smaller one.
  ShapingSettings s;
  s.deadband = 0.0;
  s.lock = Lock::DominantAxis;
  s.axes[2].gain = 0.5;
  const Twist d = (Twist() << 0.6, 0, 0.9, 0, 0, 0).finished();  // rates 0.6 and 0.45
  EXPECT_TRUE(shape(d, s).isApprox(one(0, 0.6)));
}

TEST(TeleopShaping, ResultNeverLeavesUnitRangeAndBadInputCommandsNothing) {
  ShapingSettings s;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  for (int k = 0; k < 200; ++k) {
    Twist d;
    for (int c = 0; c < 6; ++c) d[c] = u(rng);
    EXPECT_LE(shape(d, s).cwiseAbs().maxCoeff(), 1.0);
  }
  Twist nan = Twist::Constant(0.9);
  nan[2] = std::nan("");
  EXPECT_EQ(shape(nan, s)[2], 0.0);
  EXPECT_FALSE(atNeutral(nan, s));  // a broken reading is not a device at rest
  s.deadband = 1.0;
  EXPECT_STRNE(invalidReason(s), "");
  EXPECT_TRUE(shape(Twist::Constant(1.0), s).isZero(0.0));
  s.deadband = 0.1;
  s.axes[0].gain = 1.5;
  EXPECT_STRNE(invalidReason(s), "");
  s.axes[0].gain = 1.0;
  s.component = 6;
  EXPECT_STRNE(invalidReason(s), "");
  s.component = 0;
  EXPECT_STREQ(invalidReason(s), "");
}

}  // namespace
}  // namespace vgt::teleop
