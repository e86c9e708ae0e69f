#include "controller/task_pseudoinverse.hpp"

#include <algorithm>
#include <cmath>

namespace vgt::detail {

double dampingFor(const DampingSettings& d, double sigmaMin) {
  if (d.mode == DampingMode::Paper || sigmaMin >= d.sigmaThreshold) return 0.0;
  const double ratio = sigmaMin / d.sigmaThreshold;
  return d.maxDamping * std::sqrt(std::max(0.0, 1.0 - ratio * ratio));
}

void TaskPseudoinverse::analyse(const TaskJacobian& j, bool exactFactor) {
  j_ = &j;
  gram(j, a_);
  exactFactored_ = exactFactor;
  if (exactFactor) exact_.compute(a_);
  spectrum_.update(a_);
}

double TaskPseudoinverse::manipulability() const {
  return exactFactored_ && exact_.ok() ? exact_.sqrtDeterminant() : 0.0;
}

bool TaskPseudoinverse::factorize(double lambda) {
  // Two factors: J J^T + lambda^2 I for the particular solution (bounded near singularities)
  // and J J^T itself for the homogeneous one, because only the undamped J+ makes
  // z - J+ (J z) an exact null-space motion ({P} stays put). Near an exact singularity J J^T
  // has no usable Cholesky factor and the damped one is used for both.
  if (!exactFactored_) {
    exact_.compute(a_);
    exactFactored_ = true;
  }
  dampedOnly_ = lambda > 0.0;
  exactNullspace_ = true;
  if (dampedOnly_) {
    bool usable = exact_.ok();
    for (int i = 0; usable && i < exact_.size(); ++i) usable = exact_.diagonal(i) > 1e-9;
    exactNullspace_ = usable;
    return damped_.compute(a_, lambda * lambda);
  }
  return exact_.ok();
}

void TaskPseudoinverse::apply(const TaskVector& x, JointVector& out) const {
  TaskVector y;
  (dampedOnly_ ? damped_ : exact_).solve(x, y);
  taskTransposeTimes(*j_, y, out);
}

void TaskPseudoinverse::applyNullspace(const TaskVector& x, JointVector& out) const {
  TaskVector y;
  (dampedOnly_ && !exactNullspace_ ? damped_ : exact_).solve(x, y);
  taskTransposeTimes(*j_, y, out);
}

}  // namespace vgt::detail
