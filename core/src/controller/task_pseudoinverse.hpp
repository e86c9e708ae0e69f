#pragma once
// The damped pseudoinverse of a task Jacobian J (m x n, m <= 6): the extreme singular values
// of J, warm-started along the motion, the adaptive damping, and the two Cholesky factors the
// solution needs. Fixed-size storage: nothing allocates.

#include "controller/task_spectrum.hpp"
#include "vgt/controller/settings.hpp"
#include "vgt/types.hpp"

namespace vgt::detail {

// lambda for sigma_min: 0 above the threshold (and always for DampingMode::Paper), then
// rising to maxDamping at sigma_min = 0 (Maciejewski/Nakamura).
double dampingFor(const DampingSettings& d, double sigmaMin);

class TaskPseudoinverse {
 public:
  // A = J J^T and its extreme eigenvalues; with `exactFactor` also its Cholesky factor now
  // (the manipulability needs it), else when factorize() first wants it. J is kept by
  // reference until the next analyse().
  void analyse(const TaskJacobian& j, bool exactFactor);
  void invalidate() { spectrum_.invalidate(); }

  double sigmaMin() const { return std::sqrt(spectrum_.lambdaMin()); }
  double sigmaMax() const { return std::sqrt(spectrum_.lambdaMax()); }
  double lambdaMin() const { return spectrum_.lambdaMin(); }
  double lambdaMax() const { return spectrum_.lambdaMax(); }
  // sqrt(det(J J^T)) = prod L_ii; 0 when J J^T has no factor (singular to round-off).
  double manipulability() const;

  // Prepares the solves for damping lambda; false when the factor of the particular solution
  // does not exist (J J^T singular and lambda = 0).
  bool factorize(double lambda);
  // out = J+ x, damped: J^T (J J^T + lambda^2 I)^-1 x.
  void apply(const TaskVector& x, JointVector& out) const;
  // out = J+ x with the undamped inverse where it exists, so that z - J+ (J z) is an exact
  // null-space motion; the damped one near an exact singularity.
  void applyNullspace(const TaskVector& x, JointVector& out) const;

 private:
  const TaskJacobian* j_ = nullptr;
  SmallMatrix a_;         // J J^T
  SmallCholesky exact_;   // its factor (!ok() when singular to round-off)
  SmallCholesky damped_;  // of J J^T + lambda^2 I
  ExtremeEigenvalues spectrum_;
  bool exactFactored_ = false;
  bool dampedOnly_ = false;     // lambda > 0 at the last factorize()
  bool exactNullspace_ = true;  // the exact factor is usable for the null space
};

}  // namespace vgt::detail
