#include "vgt/can/target_guard.hpp"

#include "vgt/can/canopen.hpp"

#include <cmath>
#include <cstdlib>

namespace vgt::can {

namespace {
std::string show(const AxisConfig& a, std::int32_t counts) {
  const double v = a.fromCounts(counts);
  char b[64];
  std::snprintf(b, sizeof b, "%.4f %s", a.angle ? v * 180.0 / 3.14159265358979323846 : v,
                a.angle ? "deg" : "in");
  return b;
}
}  // namespace

void TargetGuard::configure(const std::vector<AxisConfig>& axes, double periodSeconds) {
  axes_.assign(axes.size(), Axis{});
  for (std::size_t k = 0; k < axes.size(); ++k) {
    Axis& x = axes_[k];
    const AxisConfig& a = axes[k];
    x.config = &a;
    const auto r = a.countLimits();
    x.limLo = x.lo = r.lo;
    x.limHi = x.hi = r.hi;
    // Speed limit * period in counts, plus the one count of quantization.
    const double step = std::floor(a.maxVelocity * periodSeconds * a.countsPerUnit);
    x.maxStep = static_cast<std::int32_t>(std::min(step, 1.0e9)) + 1;
  }
}

Result<> TargetGuard::admit(std::size_t k, std::uint16_t controlword, std::int32_t counts) {
  Axis& x = axes_[k];
  const AxisConfig& a = *x.config;
  if (counts < x.lo || counts > x.hi)
    return fail("target " + show(a, counts) + " is outside " +
                (recovering(k) ? "the recovery range [" : "the limits [") + show(a, x.lo) + ", " +
                show(a, x.hi) + "]");
  if (x.haveLast && std::llabs(static_cast<long long>(counts) - x.last) > x.maxStep)
    return fail("target step " + show(a, counts) + " from " + show(a, x.last) +
                " exceeds the speed limit (at most " + std::to_string(x.maxStep) +
                " counts per SYNC)");
  x.last = counts;
  x.haveLast = true;
  x.lastControlword = controlword;
  // Recovery: the envelope follows the target inwards and never widens again.
  x.lo = counts < x.limLo ? counts : x.limLo;
  x.hi = counts > x.limHi ? counts : x.limHi;
  return {};
}

Result<> TargetGuard::rebase(std::size_t k, std::int32_t counts, bool recovery) {
  Axis& x = axes_[k];
  const AxisConfig& a = *x.config;
  if (x.haveLast && x.lastControlword == cw::kEnableOperation)
    return fail("cannot take a new target reference while the drive may follow its target");
  const bool inside = counts >= x.limLo && counts <= x.limHi;
  if (!inside && !recovery)
    return fail("position " + show(a, counts) + " is outside the limits [" + show(a, x.limLo) +
                ", " + show(a, x.limHi) + "]");
  x.lo = std::min(x.limLo, counts);
  x.hi = std::max(x.limHi, counts);
  x.last = counts;
  x.haveLast = true;
  x.lastControlword = 0;
  return {};
}

}  // namespace vgt::can
