// The stop, scale and sns limit policies. Stop and scale solve the task by damped least squares
// and then scale the whole step; sns (sns_policy.cpp) saturates actuators in the null space.
#include "controller/limit_policy.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vgt::detail {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// dPhi = J+ x + (z - J+ (J z)), with the objectives at the lowest priority: the task is scaled
// to the actuator speed limits first, then as much of the homogeneous part is added as still
// fits. Leaves dReal = dL/dPhi dPhi.
bool solveDampedTask(StepContext& c) {
  const ControllerModel& model = c.model;
  ControllerData& d = c.data;
  StepResult& r = d.result;
  r.damping = dampingFor(c.settings.damping, r.sigmaMin);
  if (!d.pinv.factorize(r.damping)) {
    r.status.code = StepCode::Singular;
    return false;
  }
  const ModuleJacobian& jac = d.jacobian();
  d.pinv.apply(d.xdot, d.dPhi);
  if (d.z.squaredNorm() > 0.0) {
    // The homogeneous part without forming I - J+ J.
    TaskVector jz;
    taskTimes(d.J, d.z, jz);
    d.pinv.applyNullspace(jz, d.work2);
    d.basePart = d.z - d.work2;
    jac.apply(d.dPhi, d.aReal);
    jac.apply(d.basePart, d.bReal);
    double st = 1.0;
    for (int i = 0; i < model.nReal; ++i)
      if (std::abs(d.aReal[i]) > d.realSpeed[i])
        st = std::min(st, d.realSpeed[i] / std::abs(d.aReal[i]));
    d.aReal *= st;
    d.lo = -d.realSpeed;
    d.hi = d.realSpeed;
    const double beta = feasibleFraction(d.aReal, d.bReal, d.lo, d.hi);
    d.dPhi = st * d.dPhi + beta * d.basePart;
    d.dReal = d.aReal + beta * d.bReal;  // dL/dPhi is linear: no third product
  } else {
    jac.apply(d.dPhi, d.dReal);
  }
  return true;
}

// Speed limits: scale the whole step uniformly (direction kept). Returns the factor.
double speedScale(const ControllerModel& model, const ControllerData& d) {
  double s = 1.0;
  for (int i = 0; i < model.nReal; ++i)
    if (std::abs(d.dReal[i]) > d.realSpeed[i])
      s = std::min(s, d.realSpeed[i] / std::abs(d.dReal[i]));
  return s;
}

void applyScale(ControllerData& d, double s, double& scale) {
  d.dPhi *= s;
  d.dReal *= s;
  scale = s;
}

// The paper: only the speed limits scale the step; the commit stops before a crossing.
class StopPolicy final : public LimitPolicy {
 public:
  bool solveTask(StepContext& c, double dt, double& scale) const override {
    return solveDampedTask(c) && limitJointMotion(c, dt, scale);
  }
  bool limitJointMotion(StepContext& c, double, double& scale) const override {
    applyScale(c.data, speedScale(c.model, c.data), scale);
    return true;
  }
  bool stopsAtLimit() const override { return true; }
};

// Slow down inside the band next to a limit the joint moves towards, and shorten the step to
// end on the first limit (linear prediction; the commit corrects the curvature).
class ScalePolicy final : public LimitPolicy {
 public:
  bool solveTask(StepContext& c, double dt, double& scale) const override {
    return solveDampedTask(c) && limitJointMotion(c, dt, scale);
  }
  bool limitJointMotion(StepContext& c, double dt, double& scale) const override {
    const ControllerModel& model = c.model;
    ControllerData& d = c.data;
    const LimitSettings& ls = c.settings.limits;
    const JointVector& lmin = model.manipulator.realMin();
    const JointVector& lmax = model.manipulator.realMax();
    const JointVector& real = d.result.real;
    double s = speedScale(model, d);
    for (int i = 0; i < model.nReal; ++i) {
      const double band = ls.scaleMargin * (lmax[i] - lmin[i]);
      if (!(band > 0.0)) continue;
      double dist = kInf;
      if (d.dReal[i] > 0.0)
        dist = lmax[i] - real[i];
      else if (d.dReal[i] < 0.0)
        dist = real[i] - lmin[i];
      if (dist < band) s = std::min(s, std::max(ls.minScale, std::max(dist, 0.0) / band));
    }
    applyScale(d, s, scale);
    double f = 1.0;
    int joint = -1;
    bool atMax = false;
    for (int i = 0; i < model.nReal; ++i) {
      const double step = d.dReal[i] * dt;
      if (step > 0.0 && real[i] + step > lmax[i]) {
        const double fi = std::max(0.0, (lmax[i] - real[i]) / step);
        if (fi < f) {
          f = fi;
          joint = i;
          atMax = true;
        }
      } else if (step < 0.0 && real[i] + step < lmin[i]) {
        const double fi = std::max(0.0, (lmin[i] - real[i]) / step);
        if (fi < f) {
          f = fi;
          joint = i;
          atMax = false;
        }
      }
    }
    if (joint >= 0) {
      d.result.status.code = StepCode::JointLimit;
      d.result.status.joint = joint;
      d.result.status.atMax = atMax;
      if (f * std::abs(d.dReal[joint]) * dt < 1e-12) return false;  // already there: stop
      d.dPhi *= f;
      d.dReal *= f;
      scale *= f;
    }
    return scaleForClearance(c, dt, scale);
  }
  bool stopsAtLimit() const override { return false; }
};

// Saturation in the null space for the task; a joint-space motion has no task to reassign
// the motion to, so there it shortens the step as scale does.
class SnsPolicy final : public LimitPolicy {
 public:
  bool solveTask(StepContext& c, double dt, double& scale) const override {
    return snsSolve(c, dt, scale);
  }
  bool limitJointMotion(StepContext& c, double dt, double& scale) const override {
    return scale_.limitJointMotion(c, dt, scale);
  }
  bool stopsAtLimit() const override { return false; }

 private:
  ScalePolicy scale_;
};

}  // namespace

double feasibleFraction(const JointVector& base, const JointVector& dir, const JointVector& lo,
                        const JointVector& hi) {
  double beta = 1.0;
  for (int i = 0; i < base.size(); ++i) {
    const double b = base[i], d = dir[i];
    if (d > 0.0)
      beta = std::min(beta, std::max(0.0, (hi[i] - b) / d));
    else if (d < 0.0)
      beta = std::min(beta, std::max(0.0, (lo[i] - b) / d));
  }
  return beta;
}

const LimitPolicy& limitPolicy(LimitMode mode) {
  static const StopPolicy stop;
  static const ScalePolicy scale;
  static const SnsPolicy sns;
  switch (mode) {
    case LimitMode::Stop:
      return stop;
    case LimitMode::Scale:
      return scale;
    case LimitMode::Sns:
      break;
  }
  return sns;
}

}  // namespace vgt::detail
