#pragma once
// The null-space objectives, Eq. 3's z: the sum of the enabled terms of NullspaceSettings,
// (a) self-motion, (b) joint-limit avoidance through dL/dPhi, (c) manipulability and
// (d) obstacle avoidance. The controller projects z with z - J+ (J z).

#include "controller/controller_data.hpp"

namespace vgt::detail {

// z at the present Phi (data.result), for the present task (data.J, data.jacobian()).
void nullspaceGradient(StepContext& c, JointVector& z);

// log sqrt(det(J J^T)) of the task Jacobian at phi; -infinity where J J^T is singular.
double logManipulability(StepContext& c, const JointVector& phi);

}  // namespace vgt::detail
