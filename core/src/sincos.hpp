#pragma once
// sin and cos of one angle together, for the control step's chain pass and module IK. glibc's
// sincos handles every double exactly rounded and costs about 20 ns here; the step takes ten
// of them, a tenth of its time. Joint angles are small, so a Cody-Waite reduction to
// [-pi/4, pi/4] and the Taylor series to degree 15 / 16 (truncation below 5e-17) give the same
// values to within 2 ulp (tests/unit/test_sincos.cpp) for a quarter of the cost. Angles
// beyond 1e5 rad, where two-part pi/2 is no longer exact enough, go to the library.

#include <cmath>

namespace vgt {

inline void sinCos(double x, double& s, double& c) {
  if (!(std::abs(x) < 1e5)) {  // also NaN and infinities
    s = std::sin(x);
    c = std::cos(x);
    return;
  }
  // pi/2 = kPio2Hi + kPio2Lo; kPio2Hi has 33 significant bits, so k * kPio2Hi is exact for
  // |k| < 2^20.
  constexpr double kTwoOverPi = 0.63661977236758134308;
  constexpr double kPio2Hi = 1.57079632673412561417e+00;
  constexpr double kPio2Lo = 6.07710050650619224932e-11;
  const double k = std::nearbyint(x * kTwoOverPi);
  const double r = (x - k * kPio2Hi) - k * kPio2Lo;
  const double r2 = r * r;
  // sin r = r (1 - r^2/3! + r^4/5! - ... - r^14/15!), cos r = 1 - r^2/2! + ... + r^16/16!.
  const double sr =
      r + r * r2 *
              (-1.0 / 6.0 +
               r2 * (1.0 / 120.0 +
                     r2 * (-1.0 / 5040.0 +
                           r2 * (1.0 / 362880.0 + r2 * (-1.0 / 39916800.0 +
                                                        r2 * (1.0 / 6227020800.0 +
                                                              r2 * (-1.0 / 1307674368000.0)))))));
  const double cr =
      1.0 + r2 * (-0.5 + r2 * (1.0 / 24.0 +
                               r2 * (-1.0 / 720.0 +
                                     r2 * (1.0 / 40320.0 +
                                           r2 * (-1.0 / 3628800.0 +
                                                 r2 * (1.0 / 479001600.0 +
                                                       r2 * (-1.0 / 87178291200.0 +
                                                             r2 * (1.0 / 20922789888000.0))))))));
  switch (static_cast<long>(k) & 3) {
    case 0:
      s = sr;
      c = cr;
      break;
    case 1:
      s = cr;
      c = -sr;
      break;
    case 2:
      s = -sr;
      c = -cr;
      break;
    default:
      s = -cr;
      c = sr;
      break;
  }
}

}  // namespace vgt
