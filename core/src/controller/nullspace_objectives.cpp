#include "controller/nullspace_objectives.hpp"

#include <cmath>
#include <limits>

namespace vgt::detail {

namespace {

// Central differences of a scalar measure of Phi, added to z with weight `gain`.
template <class Measure>
void addDifferenceGradient(ControllerData& d, int n, double gain, Measure&& measure,
                           JointVector& z) {
  constexpr double h = 1e-6;
  d.phiTrial = d.result.phi;
  for (int i = 0; i < n; ++i) {
    const double keep = d.phiTrial[i];
    d.phiTrial[i] = keep + h;
    const double up = measure(d.phiTrial);
    d.phiTrial[i] = keep - h;
    const double down = measure(d.phiTrial);
    d.phiTrial[i] = keep;
    if (std::isfinite(up) && std::isfinite(down)) z[i] += gain * (up - down) / (2.0 * h);
  }
}

}  // namespace

double logManipulability(StepContext& c, const JointVector& phi) {
  ControllerData& d = c.data;
  Pose pose;
  d.chain->evaluate(phi, pose, d.jacobianTmp);
  c.model.selectTaskRows(pose, d.jacobianTmp, d.Jtmp);
  SmallMatrix a;
  gram(d.Jtmp, a);
  SmallCholesky chol;
  if (!chol.compute(a)) return -std::numeric_limits<double>::infinity();
  double logDet = 0.0;  // log sqrt(det) = sum log L_ii
  for (int i = 0; i < c.model.m; ++i) logDet += std::log(chol.diagonal(i));
  return logDet;
}

void nullspaceGradient(StepContext& c, JointVector& z) {
  const NullspaceSettings& ns = c.settings.nullspace;
  const ControllerModel& model = c.model;
  ControllerData& d = c.data;
  z.setZero(model.n);
  if (ns.ones != 0.0) z.array() += ns.ones;  // Eq. 8
  if (ns.limits != 0.0) {
    // H = 1/2 sum ((L_i - mid_i) / half_i)^2 on the real joints; dH/dPhi = (dL/dPhi)^T dH/dL.
    // z = -k grad H moves every joint towards the middle of its real range.
    d.work.resize(model.nReal);
    for (int i = 0; i < model.nReal; ++i)
      d.work[i] = (d.result.real[i] - model.realMid[i]) * model.realCentring[i];
    d.jacobian().applyTransposed(d.work, d.work2);
    z.noalias() -= ns.limits * d.work2;
  }
  if (ns.manipulability != 0.0) {
    // Gradient of log w, w = sqrt(det(J J^T)), by central differences of the analytic
    // Jacobian: it includes the frame rotation of Eq. 4 and the dropped rows exactly, which the
    // trace formula for geometric Jacobians does not.
    addDifferenceGradient(
        d, model.n, ns.manipulability,
        [&](const JointVector& phi) { return logManipulability(c, phi); }, z);
  }
  if (ns.obstacles != 0.0 && !c.settings.obstacles.empty()) {
    // H = 1/2 sum over members and obstacles of (influence - d)^2 inside the influence
    // distance. Skip the differences when nothing is within reach (the common case). They
    // look only at the obstacles near the truss at Phi: the others contribute nothing at
    // Phi +- h either (see ObstacleObjective::measure).
    const double rho = ns.obstacleInfluence;
    const double h0 = d.obstacles.measure(d.result.phi, rho, nullptr, ObstacleScan::Mark);
    if (h0 > 0.0) {
      addDifferenceGradient(
          d, model.n, -ns.obstacles,
          [&](const JointVector& phi) {
            return d.obstacles.measure(phi, rho, nullptr, ObstacleScan::Marked);
          },
          z);
    }
  }
}

}  // namespace vgt::detail
