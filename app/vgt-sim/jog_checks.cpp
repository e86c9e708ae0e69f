#include "jog_checks.hpp"

#include "vgt/controller/obstacle_check.hpp"
#include "vgt/controller/settings.hpp"

#include <cmath>
#include <cstdio>

namespace vgt::cli {

namespace {
std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}
}  // namespace

long jogSteps(double dt, bool haveDuration, double duration) {
  if (!(dt >= kMinJogDt && dt <= kMaxJogDt))
    throw UsageError("bad value for --dt: must be in [" + fmt(kMinJogDt) + ", " + fmt(kMaxJogDt) +
                     "] s, found " + fmt(dt));
  if (!haveDuration)
    return std::min(static_cast<long>(std::ceil(kUntilStopTime / dt - 1e-9)), kMaxJogSteps);
  if (!(duration > 0.0 && duration <= kMaxJogDuration))
    throw UsageError("bad value for --duration: must be in (0, " + fmt(kMaxJogDuration) +
                     "] s, found " + fmt(duration));
  const double steps = std::ceil(duration / dt - 1e-9);
  if (steps > static_cast<double>(kMaxJogSteps))
    throw UsageError("bad value for --duration: " + fmt(duration) + " s at --dt " + fmt(dt) +
                     " is " + fmt(steps) + " steps, more than " + std::to_string(kMaxJogSteps) +
                     " (take a larger --dt)");
  return std::max(1L, static_cast<long>(steps));
}

void checkJogRate(const std::vector<double>& rate) {
  const MotionLimits limits;
  const double v = std::hypot(rate[0], rate[1], rate[2]), w = std::hypot(rate[3], rate[4], rate[5]);
  if (!(v <= limits.linearSpeed))
    throw UsageError("bad value for --rate: the linear rate " + fmt(v) +
                     " in/s exceeds the speed limit of " + fmt(limits.linearSpeed) + " in/s");
  if (!(w <= radToDeg(limits.angularSpeed) + 1e-9))
    throw UsageError("bad value for --rate: the angular rate " + fmt(w) +
                     " deg/s exceeds the speed limit of " + fmt(radToDeg(limits.angularSpeed)) +
                     " deg/s");
}

void checkNullspaceGain(const std::string& name, double k) {
  if (!(k >= 0.0 && k <= kMaxNullspaceGain))
    throw UsageError("bad value for --nullspace " + name + ": the gain must be in [0, " +
                     fmt(kMaxNullspaceGain) + "], found " + fmt(k));
}

void checkJogStart(const Manipulator& m, const JointVector& phi, const JointVector& real,
                   const std::string& option, const ObstacleSet& obstacles) {
  for (int k = 0; k < m.realDof(); ++k) {
    constexpr double eps = 1e-9;
    if (real[k] < m.realMin()[k] - eps || real[k] > m.realMax()[k] + eps) {
      const bool a = m.realIsAngle(k);
      auto u = [&](double x) { return fmt(a ? radToDeg(x) : x); };
      throw UsageError(
          "bad value for " + option + ": " + (option == "--virtual" ? "it needs " : "") +
          m.realNames()[static_cast<std::size_t>(k)] + " = " + u(real[k]) +
          ", outside its limits [" + u(m.realMin()[k]) + ", " + u(m.realMax()[k]) + "]");
    }
  }
  const std::string held = describeContacts(obstaclesHoldingTruss(m, phi, obstacles));
  if (!held.empty()) throw UsageError("bad value for --obstacles: " + held);
}

}  // namespace vgt::cli
