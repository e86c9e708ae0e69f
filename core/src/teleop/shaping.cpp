#include "vgt/teleop/shaping.hpp"

#include <algorithm>
#include <cmath>

namespace vgt::teleop {

namespace {

// Past the deadband the rate starts from zero, so a deflection that just leaves the deadband
// does not jump to the deadband's rate; full deflection still gives full rate.
double outsideDeadband(double x, double deadband) {
  const double a = std::abs(x);
  if (a <= deadband) return 0.0;
  return std::copysign((a - deadband) / (1.0 - deadband), x);
}

}  // namespace

Twist centred(const Twist& deflection, const ShapingSettings& s) {
  Twist c = deflection - s.neutral;
  for (int i = 0; i < 6; ++i) c[i] = std::isfinite(c[i]) ? std::clamp(c[i], -1.0, 1.0) : 0.0;
  return c;
}

bool atNeutral(const Twist& deflection, const ShapingSettings& s) {
  const Twist c = centred(deflection, s);
  for (int i = 0; i < 6; ++i)
    if (!std::isfinite(deflection[i]) || std::abs(c[i]) > s.deadband) return false;
  return true;
}

Twist shape(const Twist& deflection, const ShapingSettings& s) {
  Twist out = Twist::Zero();
  if (invalidReason(s)[0] != '\0') return out;
  const Twist c = centred(deflection, s);
  for (int i = 0; i < 6; ++i) {
    double r = outsideDeadband(c[i], s.deadband);
    if (s.sensitivity == Sensitivity::Cubic) r = r * r * r;
    const AxisShaping& a = s.axes[static_cast<std::size_t>(i)];
    r *= a.invert ? -a.gain : a.gain;
    out[i] = std::clamp(r, -1.0, 1.0);
  }
  switch (s.lock) {
    case Lock::None:
      break;
    case Lock::TranslationOnly:
      out.tail<3>().setZero();
      break;
    case Lock::RotationOnly:
      out.head<3>().setZero();
      break;
    case Lock::DominantAxis: {
      int best = 0;
      for (int i = 1; i < 6; ++i)
        if (std::abs(out[i]) > std::abs(out[best])) best = i;
      const double keep = out[best];
      out.setZero();
      out[best] = keep;
      break;
    }
    case Lock::SingleComponent: {
      const double keep = out[s.component];
      out.setZero();
      out[s.component] = keep;
      break;
    }
  }
  return out;
}

const char* invalidReason(const ShapingSettings& s) {
  if (!(s.deadband >= 0.0 && s.deadband < 1.0)) return "deadband must lie in [0, 1)";
  for (const AxisShaping& a : s.axes)
    if (!(a.gain >= 0.0 && a.gain <= 1.0)) return "axis gain must lie in [0, 1]";
  if (s.component < 0 || s.component > 5) return "locked component must be 0..5";
  if (!s.neutral.allFinite()) return "neutral must be finite";
  return "";
}

}  // namespace vgt::teleop
