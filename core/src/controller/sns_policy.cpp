// Saturation in the null space (Flacco, Lee, De Luca 2012, Alg. 1), with the real joints as
// the saturating variables: the limits are boxes on dL = (dL/dPhi) dPhi, and since dL/dPhi
// is block diagonal the projector onto "saturated actuators held" is block diagonal too and
// costs O(n).
#include "controller/limit_policy.hpp"

#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <limits>

namespace vgt::detail {

namespace {

// v -= J+ (J v): the part of v that moves {P} taken out (the pseudoinverse's null-space
// projector applied in place). `scratch` is overwritten.
void removeTaskMotion(const TaskJacobian& j, const TaskPseudoinverse& pinv, JointVector& v,
                      JointVector& scratch) {
  TaskVector jv;
  taskTimes(j, v, jv);
  pinv.applyNullspace(jv, scratch);
  v -= scratch;
}

constexpr double kInf = std::numeric_limits<double>::infinity();

// The real rates that keep every actuator inside its range and speed limit this step. A
// joint that starts outside its range (possible only after reset()) may stay or go back.
void rateBounds(const ControllerModel& model, ControllerData& d, double dt) {
  const JointVector& lmin = model.manipulator.realMin();
  const JointVector& lmax = model.manipulator.realMax();
  d.lo.resize(model.nReal);
  d.hi.resize(model.nReal);
  for (int i = 0; i < model.nReal; ++i) {
    const double l = d.result.real[i], v = d.realSpeed[i];
    d.lo[i] = std::max(std::min((lmin[i] - l) / dt, 0.0), -v);
    d.hi[i] = std::min(std::max((lmax[i] - l) / dt, 0.0), v);
  }
}

// P_b = I - C_b+ C_b and dPhiN_b = C_b+ c_b for the saturated rows C_b of the module's
// dL/dPhi block: the block's virtual rates that hold its saturated actuators at their
// bound rates c_b and leave the remaining freedom to the task.
void updateProjector(ControllerData& d, int blockIndex) {
  SnsWorkspace& w = d.sns;
  const ModuleJacobian& jac = d.jacobian();
  const ModuleJacobian::Block& bl = jac.block(blockIndex);
  const double* md = jac.blockData(blockIndex);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3> c(0, bl.cols);
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1> bound(0);
  int k = 0;
  c.resize(3, bl.cols);
  bound.resize(3);
  for (int i = 0; i < bl.rows; ++i) {
    const int real = bl.realOffset + i;
    if (!w.saturated[static_cast<std::size_t>(real)]) continue;
    for (int j = 0; j < bl.cols; ++j) c(k, j) = md[j * bl.rows + i];
    bound[k] = w.saturatedRate[real];
    ++k;
  }
  c.conservativeResize(k, bl.cols);
  bound.conservativeResize(k);
  Eigen::JacobiSVD<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3>> svd(
      c, Eigen::ComputeFullV);
  const auto& sv = svd.singularValues();
  const auto& v = svd.matrixV();
  Eigen::Matrix3d p = Eigen::Matrix3d::Zero();
  p.topLeftCorner(bl.cols, bl.cols).setIdentity();
  Eigen::Matrix<double, 3, 1> dn = Eigen::Matrix<double, 3, 1>::Zero();
  // C+ c = V S^-1 U^T c, computed without U: each right singular vector v_r with sigma_r > 0
  // satisfies C v_r = sigma_r u_r, so u_r^T c = (C v_r)^T c / sigma_r.
  for (int r = 0; r < sv.size(); ++r) {
    if (sv[r] <= 1e-12 * std::max(1.0, sv[0])) continue;
    Eigen::Matrix<double, 3, 1> vr = Eigen::Matrix<double, 3, 1>::Zero();
    for (int j = 0; j < bl.cols; ++j) vr[j] = v(j, r);
    Eigen::Matrix<double, 3, 1> cv = Eigen::Matrix<double, 3, 1>::Zero();
    for (int i = 0; i < k; ++i)
      for (int j = 0; j < bl.cols; ++j) cv[i] += c(i, j) * vr[j];
    double ur = 0.0;
    for (int i = 0; i < k; ++i) ur += cv[i] * bound[i];
    ur /= sv[r];
    dn += (ur / sv[r]) * vr;
    p -= vr * vr.transpose();
  }
  w.projector[static_cast<std::size_t>(blockIndex)] = p;
  for (int j = 0; j < bl.cols; ++j) w.dPhiN[bl.virtualOffset + j] = dn[j];
  w.blockSaturated[static_cast<std::size_t>(blockIndex)] = 1;
}

// out = J P: J with the saturated blocks' columns projected.
void projectSaturated(const ControllerModel& model, const ControllerData& d, const TaskJacobian& j,
                      TaskJacobian& out) {
  out = j;
  const ModuleJacobian& jac = d.jacobian();
  for (int b = 0; b < model.blockCount; ++b) {
    if (!d.sns.blockSaturated[static_cast<std::size_t>(b)]) continue;
    const ModuleJacobian::Block& bl = jac.block(b);
    out.middleCols(bl.virtualOffset, bl.cols) =
        j.middleCols(bl.virtualOffset, bl.cols) *
        d.sns.projector[static_cast<std::size_t>(b)].topLeftCorner(bl.cols, bl.cols);
  }
}

// v = P_B v: the virtual rates that move no held actuator (the block projectors in place).
void holdActuators(const ControllerModel& model, const ControllerData& d, JointVector& v) {
  const ModuleJacobian& jac = d.jacobian();
  for (int b = 0; b < model.blockCount; ++b) {
    if (!d.sns.blockSaturated[static_cast<std::size_t>(b)]) continue;
    const ModuleJacobian::Block& bl = jac.block(b);
    v.segment(bl.virtualOffset, bl.cols) =
        d.sns.projector[static_cast<std::size_t>(b)].topLeftCorner(bl.cols, bl.cols) *
        v.segment(bl.virtualOffset, bl.cols);
  }
}

// v -= U U^T v: the held clearance rows' directions taken out as well.
void holdClearance(const ClearanceWorkspace& cw, JointVector& v) {
  for (int r = 0; r < cw.rowCount; ++r)
    if (cw.inBasis[static_cast<std::size_t>(r)])
      v -= cw.basis[static_cast<std::size_t>(r)].dot(v) * cw.basis[static_cast<std::size_t>(r)];
}

// The held clearance rows g_r^T dPhi = lo_r on top of the held actuators: an orthonormal basis
// u_r of the rows' directions within P_B (Gram-Schmidt), so that P = P_B - U U^T; then
// jw = J P_B - (J U) U^T and dPhiNc = dPhiN + sum u_r a_r with the a_r solving the rows (the
// system is triangular: u_r is orthogonal to P_B g_q for q < r). A row that depends on the
// others adds no direction of its own and is left to the exact check of the commit.
void holdClearanceRows(const ControllerModel& model, ControllerData& d) {
  SnsWorkspace& w = d.sns;
  ClearanceWorkspace& cw = d.clearance;
  cw.inBasis.fill(0);
  w.dPhiNc = w.dPhiN;
  for (int r = 0; r < cw.rowCount; ++r) {
    const auto k = static_cast<std::size_t>(r);
    if (!cw.active[k]) continue;
    const ClearanceRow& row = cw.rows[k];
    JointVector& u = cw.basis[k];
    u = row.gradient;
    holdActuators(model, d, u);
    holdClearance(cw, u);
    const double norm = u.norm();
    if (!(norm > 1e-9 * std::max(1.0, row.gradient.norm()))) continue;
    u /= norm;
    cw.inBasis[k] = 1;
    w.dPhiNc += ((row.lo - row.gradient.dot(w.dPhiNc)) / row.gradient.dot(u)) * u;
    TaskVector ju;
    taskTimes(d.J, u, ju);
    w.jw.noalias() -= ju * u.transpose();
  }
}

// The largest beta in [0, 1] that keeps every free clearance row at or above its bound for
// dPhi + beta dir.
double clearanceFraction(const ClearanceWorkspace& cw, const JointVector& dPhi,
                         const JointVector& dir) {
  double beta = 1.0;
  for (int r = 0; r < cw.rowCount; ++r) {
    const auto k = static_cast<std::size_t>(r);
    if (cw.active[k]) continue;
    const double gd = cw.rows[k].gradient.dot(dir);
    if (gd < 0.0)
      beta = std::min(beta, std::max(0.0, (cw.rows[k].gradient.dot(dPhi) - cw.rows[k].lo) / -gd));
  }
  return beta;
}

}  // namespace

bool snsSolve(StepContext& c, double dt, double& scale) {
  // Iteration 0 (nothing saturated) reuses the factorization of J itself.
  const ControllerModel& model = c.model;
  ControllerData& d = c.data;
  SnsWorkspace& w = d.sns;
  StepResult& result = d.result;
  const ModuleJacobian& jac = d.jacobian();
  const int nReal = model.nReal;
  rateBounds(model, d, dt);
  ClearanceWorkspace& cw = d.clearance;
  const int rows = buildClearanceRows(c, std::max(c.settings.limits.clearanceBand, 0.0), dt);
  std::fill(w.saturated.begin(), w.saturated.begin() + nReal, 0);
  std::fill(w.blockSaturated.begin(), w.blockSaturated.begin() + model.blockCount, 0);
  w.dPhiN.setZero(model.n);
  w.bestDPhi.setZero(model.n);
  double best = -1.0;
  int critical = -1;
  bool criticalAtMax = false, bestFound = false;
  const bool paper = c.settings.damping.mode == DampingMode::Paper;
  for (int iter = 0; iter <= nReal + rows; ++iter) {
    double sigmaMin = result.sigmaMin;
    TaskPseudoinverse* pinv = &d.pinv;
    w.dPhiNc = w.dPhiN;
    if (iter > 0) {
      projectSaturated(model, d, d.J, w.jw);
      holdClearanceRows(model, d);
      pinv = &w.pinv;
      // sigma_min of J P, warm-started along the motion like that of J.
      pinv->analyse(w.jw, false);
      sigmaMin = pinv->sigmaMin();
      // No redundancy left: the saturated actuators have taken away a task direction.
      if (sigmaMin <= 1e-7 * std::sqrt(std::max(pinv->lambdaMax(), 1e-300))) break;
    }
    const double lambda = paper ? 0.0 : dampingFor(c.settings.damping, sigmaMin);
    if (iter == 0) result.damping = lambda;
    if (!pinv->factorize(lambda)) break;
    // Task part (s = 1) and the rest: held actuators plus the projected objectives.
    pinv->apply(d.xdot, d.taskPart);
    // The held actuators' rates and the task's compensation of them; the objectives are added
    // after the loop, as the lowest priority.
    d.basePart = w.dPhiNc;
    removeTaskMotion(d.J, *pinv, d.basePart, d.work2);
    jac.apply(d.taskPart, d.aReal);
    jac.apply(d.basePart, d.bReal);
    // Largest task scale s in [0, 1] with lo <= b + s a <= hi for the free actuators.
    double smax = 1.0;
    int worst = -1;
    bool worstAtMax = false;
    constexpr double tol = 1e-12;
    for (int i = 0; i < nReal; ++i) {
      if (w.saturated[static_cast<std::size_t>(i)]) continue;
      const double a = d.aReal[i], b = d.bReal[i];
      double si = kInf;
      bool atMax = false;
      if (b > d.hi[i] + tol || b < d.lo[i] - tol) {
        si = 0.0;  // the objectives alone push it out: saturate it first
        atMax = b > d.hi[i];
      } else if (a > tol) {
        si = (d.hi[i] - b) / a;
        atMax = true;
      } else if (a < -tol) {
        si = (d.lo[i] - b) / a;
        atMax = false;
      }
      if (si < smax) {
        smax = std::max(si, 0.0);
        worst = i;
        worstAtMax = atMax;
      }
    }
    // The free clearance rows: g b + s g a >= lo, numbered after the actuators.
    for (int r = 0; r < rows; ++r) {
      const auto k = static_cast<std::size_t>(r);
      if (cw.active[k]) continue;
      const double a = cw.rows[k].gradient.dot(d.taskPart), b = cw.rows[k].gradient.dot(d.basePart);
      double si = kInf;
      if (b < cw.rows[k].lo - tol)
        si = 0.0;
      else if (a < -tol)
        si = (cw.rows[k].lo - b) / a;
      if (si < smax) {
        smax = std::max(si, 0.0);
        worst = nReal + r;
        worstAtMax = false;
      }
    }
    if (worst < 0) {  // the full task fits
      d.dPhi = d.basePart + d.taskPart;
      scale = 1.0;
      bestFound = true;
      best = 1.0;
      if (d.z.squaredNorm() > 0.0) {
        // h = P z - (J P)+ (J P z): moves no held actuator and not {P}; add as much as fits.
        d.work = d.z;
        holdActuators(model, d, d.work);
        holdClearance(cw, d.work);
        removeTaskMotion(d.J, *pinv, d.work, d.work2);
        jac.apply(d.dPhi, d.aReal);
        jac.apply(d.work, d.bReal);
        const double beta = std::min(feasibleFraction(d.aReal, d.bReal, d.lo, d.hi),
                                     clearanceFraction(cw, d.dPhi, d.work));
        d.dPhi += beta * d.work;
      }
      break;
    }
    if (smax > best) {
      best = smax;
      w.bestDPhi = d.basePart + smax * d.taskPart;
      bestFound = true;
      critical = worst;
      criticalAtMax = worstAtMax;
    }
    if (worst >= nReal) {  // hold the clearance row at its bound and try again
      cw.active[static_cast<std::size_t>(worst - nReal)] = 1;
      continue;
    }
    // Saturate the most critical actuator at the bound it would cross and try again.
    w.saturated[static_cast<std::size_t>(worst)] = 1;
    w.saturatedRate[worst] = worstAtMax ? d.hi[worst] : d.lo[worst];
    updateProjector(d, model.blockOfReal[static_cast<std::size_t>(worst)]);
    ++result.saturatedCount;
  }
  // The pair it holds at the clearance, or the one that scaled or stopped the task.
  for (int r = rows - 1; r >= 0; --r)
    if (cw.active[static_cast<std::size_t>(r)] || critical == nReal + r) {
      result.status.member = cw.rows[static_cast<std::size_t>(r)].member;
      result.status.obstacle = cw.rows[static_cast<std::size_t>(r)].obstacle;
    }
  if (best < 1.0) {
    const bool byClearance = critical >= nReal;
    if (!bestFound || best < 1e-3) {
      // No redundancy left to carry the task on: this is where sns stops.
      result.status.code = byClearance ? StepCode::Clearance : StepCode::JointLimit;
      if (byClearance) {
        result.status.member = cw.rows[static_cast<std::size_t>(critical - nReal)].member;
        result.status.obstacle = cw.rows[static_cast<std::size_t>(critical - nReal)].obstacle;
      } else {
        result.status.joint = critical;
        result.status.atMax = criticalAtMax;
      }
      return false;
    }
    d.dPhi = w.bestDPhi;
    scale = best;
    if (!byClearance) {
      result.status.joint = critical;
      result.status.atMax = criticalAtMax;
    }
  }
  return true;
}

}  // namespace vgt::detail
