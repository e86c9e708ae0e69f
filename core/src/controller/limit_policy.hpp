#pragma once
// What a step does about the real joint limits (LimitMode): one strategy object per mode,
// chosen once in setSettings. Each policy turns the task rate and the objectives into dPhi
// within the actuators' speeds and ranges, and says whether a crossing found by the exact
// check of the commit stops the step or is clamped onto the limit.

#include "controller/controller_data.hpp"

namespace vgt::detail {

class LimitPolicy {
 public:
  virtual ~LimitPolicy() = default;
  // A Cartesian step: dPhi from the task rate (data.xdot) and the objectives (data.z), with
  // data.dReal = dL/dPhi dPhi. `scale` receives the fraction of the task carried out. False
  // when the step is blocked (data.result.status says why).
  virtual bool solveTask(StepContext& c, double dt, double& scale) const = 0;
  // A joint-space motion (no task): shortens or stops data.dPhi, given data.dReal.
  virtual bool limitJointMotion(StepContext& c, double dt, double& scale) const = 0;
  // Whether a real limit that would be crossed stops the step (the paper) or is held.
  virtual bool stopsAtLimit() const = 0;
};

const LimitPolicy& limitPolicy(LimitMode mode);

// The largest beta in [0, 1] with lo <= base + beta dir <= hi for every entry; 0 when base
// itself is outside on an entry that dir would push further out.
double feasibleFraction(const JointVector& base, const JointVector& dir, const JointVector& lo,
                        const JointVector& hi);

// Sns (sns_policy.cpp).
bool snsSolve(StepContext& c, double dt, double& scale);

}  // namespace vgt::detail
