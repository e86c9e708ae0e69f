#include "vgt/elements/double_octahedral_module.hpp"

#include "sincos.hpp"

#include <Eigen/LU>

#include <cmath>

namespace vgt {

namespace {

Eigen::Vector3d azimuthPoint(double radius, double azimuthDeg) {
  const double a = degToRad(azimuthDeg);
  return {0.0, radius * std::cos(a), radius * std::sin(a)};
}

constexpr double baseAzimuthDeg(int k) {
  return 90.0 + 120.0 * k;
}

// One lower joint point, p = m + a1 w + g (n x u) with w = n - (n.u) u: in the plane through
// the chord's midpoint m normal to the chord (so equidistant from its two base nodes), with a1
// set by the plane n . p = c and g by the distance rho from m. w and n x u both have squared
// length s2 = 1 - (n.u)^2, so g^2 = rho^2 / s2 - a1^2: one division and one square root per
// point. The derivative IK differentiates exactly these quantities, so it keeps them.
struct LowerPoint {
  Eigen::Vector3d p, w, nxu;
  double nu, invS2, a1, g;  // g carries the assembly side
};

bool lowerPoint(const Eigen::Vector3d& n, double c, const Eigen::Vector3d& u,
                const Eigen::Vector3d& m, const Eigen::Vector3d& outward, double rho2,
                LowerPoint& q) {
  q.nu = n.dot(u);
  const double s2 = 1.0 - q.nu * q.nu;
  if (!(s2 > 1e-12)) return false;
  q.invS2 = 1.0 / s2;
  q.a1 = (c - n.dot(m)) * q.invS2;
  const double g2 = rho2 * q.invS2 - q.a1 * q.a1;
  if (!(g2 > 0.0)) return false;
  q.w = n - q.nu * u;
  q.nxu = n.cross(u);
  // Assembly mode: mid nodes outward.
  q.g = (q.nxu.dot(outward) >= 0.0 ? 1.0 : -1.0) * std::sqrt(g2);
  q.p = m + q.a1 * q.w + q.g * q.nxu;
  return true;
}

}  // namespace

DoubleOctahedralModule::DoubleOctahedralModule(std::string name, int moduleNumber,
                                               DoubleOctahedralParams params)
    : ChainElement(std::move(name)), moduleNumber_(moduleNumber), params_(params) {
  const double rb = params_.L0 / std::sqrt(3.0);
  for (int k = 0; k < 3; ++k) base_[k] = azimuthPoint(rb, baseAzimuthDeg(k));
  for (int j = 0; j < 3; ++j) {
    const Eigen::Vector3d& b0 = base_[j];
    const Eigen::Vector3d& b1 = base_[(j + 1) % 3];
    chordMid_[j] = 0.5 * (b0 + b1);
    chordDir_[j] = (b1 - b0).normalized();
    outward_[j] = chordMid_[j].normalized();
  }
  rho2_ = params_.L * params_.L - 0.25 * params_.L0 * params_.L0;
}

std::vector<std::string> DoubleOctahedralModule::virtualNames() const {
  const std::string n = std::to_string(moduleNumber_);
  return {"alpha" + n, "beta" + n, "r" + n};
}

std::vector<std::string> DoubleOctahedralModule::realNames() const {
  const std::string n = std::to_string(moduleNumber_);
  return {"L1" + n, "L2" + n, "L3" + n};
}

double DoubleOctahedralModule::straightExtension(double batten) const {
  const double rb = params_.L0 / std::sqrt(3.0);
  const double rm = batten / std::sqrt(3.0);
  const double h2 = params_.L * params_.L - (rb * rb + rm * rm - rb * rm);
  return h2 < 0.0 ? std::nan("") : params_.S / 2.0 + std::sqrt(h2);
}

void DoubleOctahedralModule::appendSteps(VirtualModel model, int phiOffset,
                                         std::vector<ChainStep>& steps) const {
  const int alpha = phiOffset, beta = phiOffset + 1, r = phiOffset + 2;
  ChainStep s;
  // Base plate to gimbal point: the first of the two coupled r columns.
  s.motion = StepMotion::TransX;
  s.index[0] = r;
  steps.push_back(s);

  s = ChainStep{};
  s.motion = StepMotion::RotZ;
  s.index[0] = alpha;
  steps.push_back(s);

  // Table 1 writes the rotation about y as RotX(-90) RotZ(beta) RotX(90).
  s = ChainStep{};
  s.fixed = Pose(Eigen::AngleAxisd(-std::numbers::pi / 2.0, Eigen::Vector3d::UnitX()));
  s.motion = StepMotion::RotZ;
  s.index[0] = beta;
  steps.push_back(s);

  const Pose back(Eigen::AngleAxisd(std::numbers::pi / 2.0, Eigen::Vector3d::UnitX()));
  s = ChainStep{};
  s.fixed = back;
  if (model == VirtualModel::Exact) {
    // The real top plate mirrors the base and so never twists about its own axis; this
    // dependent joint removes the twist the gimbal introduces.
    s.motion = StepMotion::RotX;
    s.source = StepSource::DependentTwist;
    s.index[0] = alpha;
    s.index[1] = beta;
    steps.push_back(s);
    s = ChainStep{};
  }
  // Gimbal point to top plate: the second r column.
  s.motion = StepMotion::TransX;
  s.index[0] = r;
  steps.push_back(s);
}

bool DoubleOctahedralModule::solveLower(double alpha, double beta, double r,
                                        std::array<Eigen::Vector3d, 3>& lower,
                                        Eigen::Vector3d& normal) const {
  // Top axis a = RotZ(alpha) RotY(beta) x; the mid-plane normal bisects x and a.
  const double ca = std::cos(alpha), sa = std::sin(alpha), cb = std::cos(beta), sb = std::sin(beta);
  const Eigen::Vector3d bisector(1.0 + ca * cb, sa * cb, -sb);
  const double len = bisector.norm();
  if (!(len > 1e-9)) return false;
  normal = bisector / len;
  // The lower joint points lie in the plane n . p = r n_x - S/2 (S/2 below the mid-plane,
  // which contains the gimbal point r x) and are equidistant, L, from their two base nodes.
  const double c = r * normal.x() - params_.S / 2.0;
  for (int j = 0; j < 3; ++j) {
    LowerPoint q;
    if (!lowerPoint(normal, c, chordDir_[j], chordMid_[j], outward_[j], rho2_, q)) return false;
    lower[j] = q.p;
  }
  return true;
}

KinematicsStatus DoubleOctahedralModule::inverseKinematics(const double* phi, double* real,
                                                           double* dRealdPhi) const {
  if (!dRealdPhi) {
    std::array<Eigen::Vector3d, 3> lower;
    Eigen::Vector3d n;
    if (!solveLower(phi[0], phi[1], phi[2], lower, n)) return KinematicsStatus::Unassemblable;
    for (int k = 0; k < 3; ++k) real[k] = (lower[k] - lower[(k + 2) % 3]).norm();
    return KinematicsStatus::Ok;
  }
  // dL/dPhi by forward differentiation written out: solveLower's normal and lowerPoint's
  // quantities, each followed by its rates along alpha, beta and r. Eigen's AutoDiffScalar gave the
  // same numbers (the finite-difference test holds either way) about 12 % slower for both
  // modules (Part/ModuleIK, docs/performance.md): it cannot see that r moves only the plane
  // offset c, not the normal n.
  const double alpha = phi[0], beta = phi[1], r = phi[2];
  double ca = 0.0, sa = 0.0, cb = 0.0, sb = 0.0;
  sinCos(alpha, sa, ca);
  sinCos(beta, sb, cb);
  // Every quotient below goes through one reciprocal per divisor: there are some 70 divisions
  // in the plain form, and at these sizes they, not the products, set the time.
  const Eigen::Vector3d bis(1.0 + ca * cb, sa * cb, -sb);
  const double len = bis.norm();
  if (!(len > 1e-9)) return KinematicsStatus::Unassemblable;
  const double invLen = 1.0 / len;
  const Eigen::Vector3d n = bis * invLen;
  // n = b / |b|: dn = (I - n n^T) db / |b|. r does not move n.
  const Eigen::Vector3d db[2] = {{-sa * cb, ca * cb, 0.0}, {-ca * sb, -sa * sb, -cb}};
  Eigen::Vector3d dn[2];
  for (int k = 0; k < 2; ++k) dn[k] = (db[k] - n * n.dot(db[k])) * invLen;
  const double c = r * n.x() - params_.S / 2.0;
  const double dc[3] = {r * dn[0].x(), r * dn[1].x(), n.x()};
  Eigen::Vector3d lower[3], dLower[3][3];
  for (int j = 0; j < 3; ++j) {
    const Eigen::Vector3d& u = chordDir_[j];
    const Eigen::Vector3d& m = chordMid_[j];
    LowerPoint q;
    if (!lowerPoint(n, c, u, m, outward_[j], rho2_, q)) return KinematicsStatus::Unassemblable;
    const double nu = q.nu, invS2 = q.invS2, a1 = q.a1, g = q.g, halfInvG = 0.5 / g;
    const Eigen::Vector3d& w = q.w;
    const Eigen::Vector3d& nxu = q.nxu;
    lower[j] = q.p;
    for (int k = 0; k < 2; ++k) {
      const double dnu = dn[k].dot(u), ds2 = -2.0 * nu * dnu;
      // a1 s2 = c - n.m and g^2 = rho^2 / s2 - a1^2, differentiated.
      const double da1 = (dc[k] - dn[k].dot(m) - a1 * ds2) * invS2;
      const double dg2 = -rho2_ * ds2 * invS2 * invS2 - 2.0 * a1 * da1;
      dLower[j][k] = da1 * w + a1 * (dn[k] - dnu * u) + (dg2 * halfInvG) * nxu + g * dn[k].cross(u);
    }
    // Along r only c moves: a1, then g.
    const double da1 = dc[2] * invS2, dg2 = -2.0 * a1 * da1;
    dLower[j][2] = da1 * w + (dg2 * halfInvG) * nxu;
  }
  for (int k = 0; k < 3; ++k) {
    const int prev = (k + 2) % 3;
    const Eigen::Vector3d e = lower[k] - lower[prev];
    const double l = e.norm(), invL = 1.0 / l;
    real[k] = l;
    for (int j = 0; j < 3; ++j) dRealdPhi[j * 3 + k] = e.dot(dLower[k][j] - dLower[prev][j]) * invL;
  }
  return KinematicsStatus::Ok;
}

KinematicsStatus DoubleOctahedralModule::forwardKinematics(const double* real, double* phi,
                                                           const double* guess) const {
  const Eigen::Vector3d target(real[0], real[1], real[2]);
  // The battens join the three mid nodes in the mid-plane, so they must form a proper
  // triangle. Checked up front: Newton's method would otherwise chase lengths that are not
  // lengths (negative, infinite) until it gave up with NoConvergence.
  for (int k = 0; k < 3; ++k) {
    if (!std::isfinite(target[k]) || !(target[k] > 0.0)) return KinematicsStatus::Unassemblable;
  }
  for (int k = 0; k < 3; ++k) {
    if (!(target[k] < target[(k + 1) % 3] + target[(k + 2) % 3]))
      return KinematicsStatus::Unassemblable;
  }
  Eigen::Vector3d x;
  if (guess) {
    x = Eigen::Vector3d(guess[0], guess[1], guess[2]);
  } else {
    x = Eigen::Vector3d(0.0, 0.0, straightExtension(target.mean()));
    if (!std::isfinite(x.z())) return KinematicsStatus::Unassemblable;
  }
  Eigen::Vector3d f, trial;
  Eigen::Matrix3d jac;
  if (inverseKinematics(x.data(), f.data(), jac.data()) != KinematicsStatus::Ok) {
    // A guess outside the assemblable set: restart from the straight module.
    x = Eigen::Vector3d(0.0, 0.0, straightExtension(target.mean()));
    if (!std::isfinite(x.z()) ||
        inverseKinematics(x.data(), f.data(), jac.data()) != KinematicsStatus::Ok) {
      return KinematicsStatus::Unassemblable;
    }
  }
  f -= target;
  // Damped Newton with backtracking: the full step converges quadratically near a solution,
  // the line search keeps far-off starts from leaving the assemblable set.
  for (int iter = 0; iter < 60; ++iter) {
    if (f.cwiseAbs().maxCoeff() < 1e-13 * (1.0 + target.cwiseAbs().maxCoeff())) {
      phi[0] = x[0];
      phi[1] = x[1];
      phi[2] = x[2];
      return KinematicsStatus::Ok;
    }
    const Eigen::FullPivLU<Eigen::Matrix3d> lu(jac);
    if (lu.rank() < 3) return KinematicsStatus::Unassemblable;
    const Eigen::Vector3d step = lu.solve(-f);
    double lambda = 1.0;
    bool accepted = false;
    for (int ls = 0; ls < 30 && !accepted; ++ls, lambda *= 0.5) {
      trial = x + lambda * step;
      Eigen::Vector3d ft;
      Eigen::Matrix3d jt;
      if (inverseKinematics(trial.data(), ft.data(), jt.data()) != KinematicsStatus::Ok) continue;
      ft -= target;
      if (ft.norm() < f.norm() || ft.norm() < 1e-12) {
        x = trial;
        f = ft;
        jac = jt;
        accepted = true;
      }
    }
    if (!accepted) return KinematicsStatus::Unassemblable;
  }
  return KinematicsStatus::NoConvergence;
}

void DoubleOctahedralModule::neutralVirtual(double* phi) const {
  phi[0] = 0.0;
  phi[1] = 0.0;
  phi[2] = straightExtension(0.5 * (params_.Lmin + params_.Lmax));
}

bool DoubleOctahedralModule::nodes(const double* phi, DoubleOctahedralNodes& out) const {
  Eigen::Vector3d n;
  if (!solveLower(phi[0], phi[1], phi[2], out.lower, n)) return false;
  const Eigen::Vector3d gimbal(phi[2], 0.0, 0.0);
  for (int j = 0; j < 3; ++j) {
    out.base[j] = base_[j];
    out.mid[j] = out.lower[j] + 0.5 * params_.S * n;
    out.upper[j] = out.lower[j] + params_.S * n;
    out.top[j] = base_[j] - 2.0 * (base_[j] - gimbal).dot(n) * n;
  }
  return true;
}

bool DoubleOctahedralModule::truss(const double* phi, const Pose& base, const Pose&, int realOffset,
                                   ElementTruss& out) const {
  out.clear();
  DoubleOctahedralNodes nd;
  if (!nodes(phi, nd)) return false;
  int b[3], lo[3], mi[3], up[3], t[3];
  for (int j = 0; j < 3; ++j) {
    b[j] = out.addNode(base * nd.base[j]);
    lo[j] = out.addNode(base * nd.lower[j]);
    mi[j] = out.addNode(base * nd.mid[j]);
    up[j] = out.addNode(base * nd.upper[j]);
    t[j] = out.addNode(base * nd.top[j]);
  }
  for (int j = 0; j < 3; ++j) {
    const int next = (j + 1) % 3;
    out.addMember(b[j], b[next], MemberKind::Rigid);
    out.addMember(t[j], t[next], MemberKind::Rigid);
    out.addMember(b[j], lo[j], MemberKind::Rigid);
    out.addMember(b[next], lo[j], MemberKind::Rigid);
    out.addMember(up[j], t[j], MemberKind::Rigid);
    out.addMember(up[j], t[next], MemberKind::Rigid);
    out.addMember(lo[j], mi[j], MemberKind::Node);
    out.addMember(mi[j], up[j], MemberKind::Node);
    // Batten L_{k} joins M_{k-1} and M_k.
    out.addMember(mi[(j + 2) % 3], mi[j], MemberKind::Actuator, realOffset + j);
  }
  return true;
}

Pose topPlateFromNodes(const std::array<Eigen::Vector3d, 3>& top) {
  const Eigen::Vector3d c = (top[0] + top[1] + top[2]) / 3.0;
  const Eigen::Vector3d x = (top[1] - top[0]).cross(top[2] - top[0]).normalized();
  const Eigen::Vector3d z = (top[0] - c).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Pose p = Pose::Identity();
  p.linear().col(0) = x;
  p.linear().col(1) = y;
  p.linear().col(2) = z;
  p.translation() = c;
  return p;
}

namespace {

// Residuals of the 18 member-length constraints of a double-octahedral module, unknowns
// x = (M_0, M_1, M_2, T_0, T_1, T_2); the mid-plane normal is that of the batten triangle.
using Vec18 = Eigen::Matrix<double, 18, 1>;

Vec18 trussResidual(const DoubleOctahedralModule& m, const double* battens, const Vec18& x) {
  const auto& p = m.params();
  const auto& B = m.baseNodes();
  auto M = [&](int j) { return Eigen::Vector3d(x.segment<3>(3 * j)); };
  auto T = [&](int j) { return Eigen::Vector3d(x.segment<3>(9 + 3 * j)); };
  const Eigen::Vector3d n = (M(1) - M(0)).cross(M(2) - M(0)).normalized();
  Vec18 f;
  int i = 0;
  for (int j = 0; j < 3; ++j) {
    const int next = (j + 1) % 3;
    const Eigen::Vector3d lower = M(j) - 0.5 * p.S * n;
    const Eigen::Vector3d upper = M(j) + 0.5 * p.S * n;
    f[i++] = (lower - B[j]).norm() - p.L;
    f[i++] = (lower - B[next]).norm() - p.L;
    f[i++] = (upper - T(j)).norm() - p.L;
    f[i++] = (upper - T(next)).norm() - p.L;
    f[i++] = (M(j) - M((j + 2) % 3)).norm() - battens[j];
    f[i++] = (T(j) - T(next)).norm() - p.L0;
  }
  return f;
}

}  // namespace

bool solveTrussNodes(const DoubleOctahedralModule& module, const double* battens,
                     DoubleOctahedralNodes& out, int maxIterations) {
  const auto& p = module.params();
  // Start from a straight module with the mean batten, built from the design formulas.
  const double mean = (battens[0] + battens[1] + battens[2]) / 3.0;
  const double rb = p.L0 / std::sqrt(3.0), rm = mean / std::sqrt(3.0);
  const double h2 = p.L * p.L - (rb * rb + rm * rm - rb * rm);
  if (h2 <= 0.0) return false;
  const double h = std::sqrt(h2);
  Vec18 x;
  for (int j = 0; j < 3; ++j) {
    const double midAz = degToRad(baseAzimuthDeg(j) + 60.0), topAz = degToRad(baseAzimuthDeg(j));
    x.segment<3>(3 * j) =
        Eigen::Vector3d(h + p.S / 2.0, rm * std::cos(midAz), rm * std::sin(midAz));
    x.segment<3>(9 + 3 * j) =
        Eigen::Vector3d(2.0 * h + p.S, rb * std::cos(topAz), rb * std::sin(topAz));
  }
  bool converged = false;
  for (int iter = 0; iter < maxIterations; ++iter) {
    const Vec18 f = trussResidual(module, battens, x);
    if (f.cwiseAbs().maxCoeff() < 1e-12) {
      converged = true;
      break;
    }
    Eigen::Matrix<double, 18, 18> jac;
    for (int k = 0; k < 18; ++k) {
      const double hk = 1e-6;
      Vec18 xp = x, xm = x;
      xp[k] += hk;
      xm[k] -= hk;
      jac.col(k) =
          (trussResidual(module, battens, xp) - trussResidual(module, battens, xm)) / (2 * hk);
    }
    x -= jac.partialPivLu().solve(f);
    if (!x.allFinite()) return false;
  }
  if (!converged) return false;
  const Eigen::Vector3d n =
      (x.segment<3>(3) - x.segment<3>(0)).cross(x.segment<3>(6) - x.segment<3>(0)).normalized();
  for (int j = 0; j < 3; ++j) {
    out.base[j] = module.baseNodes()[j];
    out.mid[j] = x.segment<3>(3 * j);
    out.lower[j] = out.mid[j] - 0.5 * p.S * n;
    out.upper[j] = out.mid[j] + 0.5 * p.S * n;
    out.top[j] = x.segment<3>(9 + 3 * j);
  }
  return true;
}

}  // namespace vgt
