// The resolved-rate controller of the virtual serial manipulator approach. See the header for
// the contract; the comments here explain the choices.
#include "vgt/controller/resolved_rate_controller.hpp"

#include "vgt/elements/double_octahedral_module.hpp"
#include "vgt/elements/planar_truss_module.hpp"

#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace vgt {

using SmallMatrix = TaskSquareMatrix;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Rotation vector (axis * angle) of a rotation matrix. Drift correction asks for it twice a
// step, always for a tiny rotation: there the log map is v theta / sin theta with v the
// axial vector of the skew part (|v| = sin theta), one atan2 and no quaternion. Past 90
// degrees the skew part loses the axis and AngleAxis takes over.
Eigen::Vector3d rotationVector(const Eigen::Matrix3d& r) {
  const Eigen::Vector3d v(0.5 * (r(2, 1) - r(1, 2)), 0.5 * (r(0, 2) - r(2, 0)),
                          0.5 * (r(1, 0) - r(0, 1)));
  const double c = 0.5 * (r.trace() - 1.0);
  if (c > 0.0) {
    const double s2 = v.squaredNorm();
    // theta = asin(s) here, and asin(s) / s = 1 + s^2/6 + 3 s^4/40 + 5 s^6/112 + O(s^8): below
    // s = 1e-3 the series is exact in double precision (the next term is under 1e-25).
    if (s2 < 1e-6) return v * (1.0 + s2 * (1.0 / 6.0 + s2 * (3.0 / 40.0 + s2 * (5.0 / 112.0))));
    const double s = std::sqrt(s2);
    return v * (std::atan2(s, c) / s);
  }
  const Eigen::AngleAxisd aa(r);
  return aa.axis() * aa.angle();
}

// exp([w]x) r by Rodrigues, applied to r's columns: x + (sin t / t) w x x + ((1 - cos t) / t^2)
// w x (w x x), t = |w|. The reference moves by dt * omega each step, far below 1e-2 rad; there
// the Taylor series of both factors are exact in double precision (next terms below 1e-18)
// and the step needs no sincos for it.
Eigen::Matrix3d rotatedByVector(const Eigen::Vector3d& w, const Eigen::Matrix3d& r) {
  const double t2 = w.squaredNorm();
  if (t2 < 1e-300) return r;
  double a = 0.0, b = 0.0;
  if (t2 < 1e-4) {
    a = 1.0 - t2 / 6.0 * (1.0 - t2 / 20.0 * (1.0 - t2 / 42.0));
    b = 0.5 * (1.0 - t2 / 12.0 * (1.0 - t2 / 30.0 * (1.0 - t2 / 56.0)));
  } else {
    const double t = std::sqrt(t2);
    a = std::sin(t) / t;
    b = (1.0 - std::cos(t)) / t2;
  }
  Eigen::Matrix3d out;
  for (int c = 0; c < 3; ++c) {
    const Eigen::Vector3d x = r.col(c);
    const Eigen::Vector3d wx = w.cross(x);
    out.col(c) = x + a * wx + b * w.cross(wx);
  }
  return out;
}

// Scale a twist uniformly so that |v| <= vmax and |w| <= wmax; returns the factor.
double clampTwist(Twist& t, double vmax, double wmax) {
  double s = 1.0;
  const double v = t.head<3>().norm(), w = t.tail<3>().norm();
  if (v > vmax) s = std::min(s, vmax / v);
  if (w > wmax) s = std::min(s, wmax / w);
  t *= s;
  return s;
}

// The largest beta in [0, 1] with lo <= base + beta dir <= hi for every entry; 0 when base
// itself is outside on an entry that dir would push further out.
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

}  // namespace

ResolvedRateController::ResolvedRateController(const Manipulator& manipulator,
                                               ControllerSettings settings)
    : manipulator_(manipulator) {
  n_ = manipulator_.virtualDof();
  nReal_ = manipulator_.realDof();
  const TaskSelection task = manipulator_.task();
  for (int c = 0; c < 6; ++c)
    if ((task.mask >> c) & 1U) taskRows_[static_cast<std::size_t>(m_++)] = c;
  // One block of dL/dPhi per element with real joints; each is at most 3 x 3 (the truss
  // modules) or 1 x 1 (serial joints).
  const auto& elements = manipulator_.elements();
  for (std::size_t e = 0; e < elements.size(); ++e) {
    const ChainElement& el = *elements[e];
    ElementInfo info;
    info.element = &el;
    info.slice = manipulator_.slice(static_cast<int>(e));
    if (dynamic_cast<const DoubleOctahedralModule*>(&el))
      info.kind = ElementInfo::Kind::DoubleOctahedral;
    else if (dynamic_cast<const PlanarTrussModule*>(&el))
      info.kind = ElementInfo::Kind::Planar;
    elementInfo_.push_back(info);
    if (el.realCount() == 0) continue;
    if (el.realCount() > 3 || el.virtualCount() > 3)
      throw std::invalid_argument("controller: element '" + el.name() + "' has more than 3 joints");
    Block b;
    b.element = static_cast<int>(e);
    b.realOffset = info.slice.realOffset;
    b.virtualOffset = info.slice.virtualOffset;
    b.rows = el.realCount();
    b.cols = el.virtualCount();
    for (int k = 0; k < b.rows; ++k)
      blockOfReal_[static_cast<std::size_t>(b.realOffset + k)] = static_cast<int>(blocks_.size());
    blocks_.push_back(b);
  }
  // Segment count of the real truss, for the obstacle objective's buffers.
  {
    const TrussGeometry g = manipulator_.geometry(manipulator_.neutralVirtual());
    segA_.resize(g.members.size() + elements.size());
    segB_.resize(g.members.size() + elements.size());
  }
  realSpeed_.resize(nReal_);
  realMid_.resize(nReal_);
  realCentring_.resize(nReal_);
  for (int i = 0; i < nReal_; ++i) {
    const double lo = manipulator_.realMin()[i], hi = manipulator_.realMax()[i],
                 half = 0.5 * (hi - lo);
    realMid_[i] = 0.5 * (lo + hi);
    realCentring_[i] = 1.0 / (half * half);
  }
  saturatedRate_.setZero(nReal_);
  if (!setSettings(settings))
    throw std::invalid_argument("controller: " + std::to_string(settings.obstacles.size()) +
                                " obstacles, at most " + std::to_string(kMaxObstacles) +
                                " are allowed");
  JointVector phi = manipulator_.neutralVirtual();
  if (manipulator_.startReal) {
    JointVector p;
    if (manipulator_.realToVirtual(*manipulator_.startReal, p) == KinematicsStatus::Ok) phi = p;
  }
  if (reset(phi) != KinematicsStatus::Ok)
    throw std::invalid_argument("controller: no valid start configuration");
}

bool ResolvedRateController::setSettings(const ControllerSettings& settings) {
  if (settings.obstacles.size() > kMaxObstacles) return false;
  settings_ = settings;
  obstacleBounds_.resize(settings_.obstacles.size());
  obstacleNear_.assign(settings_.obstacles.size(), 0);
  for (std::size_t k = 0; k < settings_.obstacles.size(); ++k) {
    Eigen::Vector4d& b = obstacleBounds_[k];
    if (const auto* sp = std::get_if<SphereObstacle>(&settings_.obstacles[k])) {
      b << sp->centre, sp->radius;
    } else if (const auto* c = std::get_if<CapsuleObstacle>(&settings_.obstacles[k])) {
      b << 0.5 * (c->a + c->b), 0.5 * (c->b - c->a).norm() + c->radius;
    } else {
      const auto& box = std::get<BoxObstacle>(settings_.obstacles[k]);
      b << box.pose.translation(), box.halfExtents.norm();
    }
  }
  chain_ = &manipulator_.chain(settings_.model);
  for (int i = 0; i < nReal_; ++i)
    realSpeed_[i] = manipulator_.realIsAngle(i) ? settings_.motion.realAngularSpeed
                                                : settings_.motion.realLinearSpeed;
  if (valid_) evaluateTask();  // the model may have changed: the cached Jacobian with it
  return true;
}

KinematicsStatus ResolvedRateController::reset(const JointVector& phi) {
  if (phi.size() != n_ || !phi.allFinite()) return KinematicsStatus::Unassemblable;
  JointVector real(nReal_);
  int failed = -1;
  const KinematicsStatus st = moduleIK(phi, real, mData_[1 - current_].data(), &failed);
  if (st != KinematicsStatus::Ok) return st;
  current_ = 1 - current_;
  result_ = StepResult{};
  result_.phi = phi;
  result_.real = real;
  result_.phiRate.setZero(n_);
  spectrum_.invalidate();
  spectrumSns_.invalidate();
  valid_ = true;
  evaluateTask();
  reference_ = pose_;
  lastCommandBase_.setZero();
  lastJointRate_.setZero(n_);
  target_.active = false;
  return KinematicsStatus::Ok;
}

KinematicsStatus ResolvedRateController::resetFromReal(const JointVector& real) {
  JointVector phi;
  const KinematicsStatus st =
      manipulator_.realToVirtual(real, phi, valid_ ? &result_.phi : nullptr);
  if (st != KinematicsStatus::Ok) return st;
  return reset(phi);
}

KinematicsStatus ResolvedRateController::moduleIK(const JointVector& phi, JointVector& real,
                                                  double* mData, int* failedElement) const {
  real.resize(nReal_);
  for (std::size_t b = 0; b < blocks_.size(); ++b) {
    const Block& bl = blocks_[b];
    const KinematicsStatus st =
        elementInfo_[static_cast<std::size_t>(bl.element)].element->inverseKinematics(
            phi.data() + bl.virtualOffset, real.data() + bl.realOffset, mData + 9 * b);
    if (st != KinematicsStatus::Ok) {
      if (failedElement) *failedElement = bl.element;
      return st;
    }
  }
  return KinematicsStatus::Ok;
}

void ResolvedRateController::applyM(const JointVector& dPhi, JointVector& dReal) const {
  const double* md = mData_[current_].data();
  dReal.resize(nReal_);
  for (std::size_t b = 0; b < blocks_.size(); ++b) {
    const Block& bl = blocks_[b];
    const double* d = md + 9 * b;
    const double* x = dPhi.data() + bl.virtualOffset;
    double* y = dReal.data() + bl.realOffset;
    if (bl.rows == 3 && bl.cols == 3) {  // a truss module: the common block, unrolled
      for (int i = 0; i < 3; ++i) y[i] = d[i] * x[0] + d[3 + i] * x[1] + d[6 + i] * x[2];
      continue;
    }
    for (int i = 0; i < bl.rows; ++i) {
      double acc = 0.0;
      for (int j = 0; j < bl.cols; ++j) acc += d[j * bl.rows + i] * x[j];
      y[i] = acc;
    }
  }
}

void ResolvedRateController::applyMTransposed(const JointVector& gReal, JointVector& gPhi) const {
  const double* md = mData_[current_].data();
  gPhi.setZero(n_);
  for (std::size_t b = 0; b < blocks_.size(); ++b) {
    const Block& bl = blocks_[b];
    const double* d = md + 9 * b;
    const double* g = gReal.data() + bl.realOffset;
    double* y = gPhi.data() + bl.virtualOffset;
    if (bl.rows == 3 && bl.cols == 3) {
      for (int j = 0; j < 3; ++j)
        y[j] = d[3 * j] * g[0] + d[3 * j + 1] * g[1] + d[3 * j + 2] * g[2];
      continue;
    }
    for (int j = 0; j < bl.cols; ++j) {
      double acc = 0.0;
      for (int i = 0; i < bl.rows; ++i) acc += d[j * bl.rows + i] * g[i];
      y[j] = acc;
    }
  }
}

void ResolvedRateController::selectTaskRows(const Pose& pose, const Jacobian& jBase,
                                            TaskJacobian& out) const {
  // ^P J = diag(R^T, R^T) ^B J (Eq. 4 with {F} = {B}); then keep the controlled rows. Column
  // by column: each is contiguous, and two 3 x 3 products make all six rows at once.
  const Eigen::Matrix3d rt = pose.linear().transpose();
  out.resize(m_, n_);
  for (int c = 0; c < n_; ++c) {
    Twist col;
    col.head<3>() = rt * jBase.col(c).head<3>();
    col.tail<3>() = rt * jBase.col(c).tail<3>();
    for (int r = 0; r < m_; ++r) out(r, c) = col[taskRows_[static_cast<std::size_t>(r)]];
  }
}

void ResolvedRateController::evaluateTask() {
  chain_->evaluate(result_.phi, pose_, jacobianBase_);
  selectTaskRows(pose_, jacobianBase_, J_);
  computeSingularValues();
  result_.pose = pose_;
}

void ResolvedRateController::computeSingularValues() {
  detail::gram(J_, A_);
  cholA_.compute(A_);
  spectrum_.update(A_);
  result_.sigmaMin = std::sqrt(spectrum_.lambdaMin());
  result_.sigmaMax = std::sqrt(spectrum_.lambdaMax());
  result_.conditionNumber = result_.sigmaMin > 0.0 ? result_.sigmaMax / result_.sigmaMin : kInf;
  // sqrt(det(J J^T)) = prod L_ii; without a factor J J^T is singular to round-off.
  result_.manipulability = cholA_.ok() ? cholA_.sqrtDeterminant() : 0.0;
}

double ResolvedRateController::dampingFor(double sigmaMin) const {
  const DampingSettings& d = settings_.damping;
  if (d.mode == DampingMode::Paper || sigmaMin >= d.sigmaThreshold) return 0.0;
  const double ratio = sigmaMin / d.sigmaThreshold;
  return d.maxDamping * std::sqrt(std::max(0.0, 1.0 - ratio * ratio));
}

bool ResolvedRateController::factorize(const TaskJacobian& j, double lambda,
                                       const SmallMatrix* jjt) {
  // Two factors: J J^T + lambda^2 I for the particular solution (bounded near singularities)
  // and J J^T itself for the homogeneous one, because only the undamped J+ makes
  // z - J+ (J z) an exact null-space motion ({P} stays put). Near an exact singularity J J^T
  // has no usable Cholesky factor and the damped one is used for both. For J itself (jjt is
  // A_) the exact factor is the one computeSingularValues() made.
  const detail::SmallCholesky* exact = &cholA_;
  const SmallMatrix* a = jjt;
  if (a != &A_) {
    if (!a) {
      detail::gram(j, gramWork_);
      a = &gramWork_;
    }
    cholWork_.compute(*a);
    exact = &cholWork_;
  }
  dampedOnly_ = lambda > 0.0;
  exactNullspace_ = true;
  if (dampedOnly_) {
    bool usable = exact->ok();
    for (int i = 0; usable && i < m_; ++i) usable = exact->diagonal(i) > 1e-9;
    exactNullspace_ = usable;
    cholExact_ = exact;
    cholParticular_ = &cholDamped_;
    return cholDamped_.compute(*a, lambda * lambda);
  }
  cholExact_ = cholParticular_ = exact;
  return exact->ok();
}

void ResolvedRateController::applyPseudoinverse(const TaskJacobian& j, const TaskVector& x,
                                                JointVector& out) const {
  TaskVector y;
  cholParticular_->solve(x, y);
  detail::taskTransposeTimes(j, y, out);
}

void ResolvedRateController::applyNullspacePseudoinverse(const TaskJacobian& j, const TaskVector& x,
                                                         JointVector& out) const {
  TaskVector y;
  (dampedOnly_ && exactNullspace_ ? cholExact_ : cholParticular_)->solve(x, y);
  detail::taskTransposeTimes(j, y, out);
}

// ---------------------------------------------------------------------------------------------
// Null-space objectives

void ResolvedRateController::nullspaceGradient(JointVector& z) {
  const NullspaceSettings& ns = settings_.nullspace;
  z.setZero(n_);
  if (ns.ones != 0.0) z.array() += ns.ones;  // Eq. 8
  if (ns.limits != 0.0) {
    // H = 1/2 sum ((L_i - mid_i) / half_i)^2 on the real joints; dH/dPhi = (dL/dPhi)^T dH/dL.
    // z = -k grad H moves every joint towards the middle of its real range.
    work_.resize(nReal_);
    for (int i = 0; i < nReal_; ++i) work_[i] = (result_.real[i] - realMid_[i]) * realCentring_[i];
    applyMTransposed(work_, work2_);
    z.noalias() -= ns.limits * work2_;
  }
  if (ns.manipulability != 0.0) {
    // Gradient of log w, w = sqrt(det(J J^T)), by central differences of the analytic
    // Jacobian: it includes the frame rotation of Eq. 4 and the dropped rows exactly, which the
    // trace formula for geometric Jacobians does not.
    constexpr double h = 1e-6;
    phiTrial_ = result_.phi;
    for (int i = 0; i < n_; ++i) {
      const double keep = phiTrial_[i];
      phiTrial_[i] = keep + h;
      const double up = logManipulability(phiTrial_);
      phiTrial_[i] = keep - h;
      const double down = logManipulability(phiTrial_);
      phiTrial_[i] = keep;
      if (std::isfinite(up) && std::isfinite(down))
        z[i] += ns.manipulability * (up - down) / (2.0 * h);
    }
  }
  if (ns.obstacles != 0.0 && !settings_.obstacles.empty()) {
    // H = 1/2 sum over members and obstacles of (influence - d)^2 inside the influence
    // distance. Skip the differences when nothing is within reach (the common case).
    // The differences look only at the obstacles near the truss at Phi: the others contribute
    // nothing at Phi +- h either (see obstacleMeasure).
    const double h0 = obstacleMeasure(result_.phi, nullptr, ObstacleScan::Mark);
    if (h0 > 0.0) {
      constexpr double h = 1e-6;
      phiTrial_ = result_.phi;
      for (int i = 0; i < n_; ++i) {
        const double keep = phiTrial_[i];
        phiTrial_[i] = keep + h;
        const double up = obstacleMeasure(phiTrial_, nullptr, ObstacleScan::Marked);
        phiTrial_[i] = keep - h;
        const double down = obstacleMeasure(phiTrial_, nullptr, ObstacleScan::Marked);
        phiTrial_[i] = keep;
        if (std::isfinite(up) && std::isfinite(down))
          z[i] -= ns.obstacles * (up - down) / (2.0 * h);
      }
    }
  }
}

double ResolvedRateController::logManipulability(const JointVector& phi) {
  Pose pose;
  chain_->evaluate(phi, pose, jacobianTmp_);
  selectTaskRows(pose, jacobianTmp_, Jtmp_);
  SmallMatrix a;
  detail::gram(Jtmp_, a);
  detail::SmallCholesky chol;
  if (!chol.compute(a)) return -kInf;
  double logDet = 0.0;  // log sqrt(det) = sum log L_ii
  for (int i = 0; i < m_; ++i) logDet += std::log(chol.diagonal(i));
  return logDet;
}

int ResolvedRateController::trussSegments(const JointVector& phi) {
  const VirtualChain& exact = manipulator_.chain(VirtualModel::Exact);
  exact.stepFrames(phi, frames_.data());
  const int exactIndex = static_cast<int>(VirtualModel::Exact);
  const int elementCount = static_cast<int>(elementInfo_.size());
  auto frameBefore = [&](int e) -> Pose {
    if (e >= elementCount)
      return exact.stepCount() > 0 ? frames_[static_cast<std::size_t>(exact.stepCount() - 1)]
                                   : Pose::Identity();
    const int first = elementInfo_[static_cast<std::size_t>(e)].slice.firstStep[exactIndex];
    return first == 0 ? Pose::Identity() : frames_[static_cast<std::size_t>(first - 1)];
  };
  int count = 0;
  auto add = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    if (count < static_cast<int>(segA_.size())) {
      segA_[static_cast<std::size_t>(count)] = a;
      segB_[static_cast<std::size_t>(count)] = b;
      ++count;
    }
  };
  for (int e = 0; e < elementCount; ++e) {
    const ElementInfo& info = elementInfo_[static_cast<std::size_t>(e)];
    const Pose base = frameBefore(e);
    const double* p = phi.data() + info.slice.virtualOffset;
    if (info.kind == ElementInfo::Kind::DoubleOctahedral) {
      DoubleOctahedralNodes nd;
      if (!static_cast<const DoubleOctahedralModule*>(info.element)->nodes(p, nd)) return -1;
      for (int j = 0; j < 3; ++j) {
        const int nx = (j + 1) % 3, pv = (j + 2) % 3;
        add(base * nd.base[j], base * nd.base[nx]);
        add(base * nd.top[j], base * nd.top[nx]);
        add(base * nd.base[j], base * nd.lower[j]);
        add(base * nd.base[nx], base * nd.lower[j]);
        add(base * nd.upper[j], base * nd.top[j]);
        add(base * nd.upper[j], base * nd.top[nx]);
        add(base * nd.lower[j], base * nd.upper[j]);
        add(base * nd.mid[pv], base * nd.mid[j]);  // batten L_j
      }
    } else if (info.kind == ElementInfo::Kind::Planar) {
      const auto nd = static_cast<const PlanarTrussModule*>(info.element)->nodes(p);
      add(base * nd[0], base * nd[1]);
      add(base * nd[2], base * nd[3]);
      add(base * nd[0], base * nd[2]);
      add(base * nd[1], base * nd[3]);
      add(base * nd[0], base * nd[3]);
    } else {
      const Pose end = frameBefore(e + 1);
      if ((end.translation() - base.translation()).norm() > 1e-9)
        add(base.translation(), end.translation());
    }
  }
  return count;
}

double ResolvedRateController::obstacleMeasure(const JointVector& phi, double* minDistance,
                                               ObstacleScan scan) {
  const int count = trussSegments(phi);
  if (count < 0) return kInf;
  const double rho = settings_.nullspace.obstacleInfluence;
  // A pair whose bounding-sphere distance (a lower bound of the true distance) is at least
  // rho adds nothing to H: the exact distance, the expensive part (golden-section search
  // for a box), is skipped. Mark remembers the obstacles within rho + kNearMargin of some
  // member; a difference step of 1e-6 moves no member by more than about 1e-3 in, so the
  // others add nothing at Phi +- h either, and Marked skips them altogether.
  constexpr double kNearMargin = 0.1;  // in
  const std::size_t n = settings_.obstacles.size();
  if (scan == ObstacleScan::Mark)
    std::fill(obstacleNear_.begin(), obstacleNear_.end(), std::uint8_t{0});
  double h = 0.0, dmin = kInf;
  for (int s = 0; s < count; ++s) {
    const Eigen::Vector3d& a = segA_[static_cast<std::size_t>(s)];
    const Eigen::Vector3d& b = segB_[static_cast<std::size_t>(s)];
    const Eigen::Vector3d ab = b - a;
    const double ab2 = ab.squaredNorm();
    for (std::size_t k = 0; k < n; ++k) {
      if (scan == ObstacleScan::Marked && !obstacleNear_[k]) continue;
      if (scan != ObstacleScan::Exact) {
        const Eigen::Vector3d c = obstacleBounds_[k].head<3>();
        const double t = ab2 > 0.0 ? std::clamp((c - a).dot(ab) / ab2, 0.0, 1.0) : 0.0;
        const double bound = (a + t * ab - c).norm() - obstacleBounds_[k][3];
        if (bound >= rho + kNearMargin) continue;
        obstacleNear_[k] = 1;
        if (bound >= rho) continue;
      }
      const double d = distanceToObstacle(settings_.obstacles[k], a, b);
      dmin = std::min(dmin, d);
      if (d < rho) h += 0.5 * (rho - d) * (rho - d);
    }
  }
  if (minDistance) *minDistance = dmin;
  return h;
}

double ResolvedRateController::obstacleDistance() {
  if (settings_.obstacles.empty()) return kInf;
  double d = kInf;
  obstacleMeasure(result_.phi, &d);
  return d;
}

// ---------------------------------------------------------------------------------------------
// Steps

void ResolvedRateController::beginStep() {
  result_.status.code = StepCode::Ok;
  result_.status.joint = -1;
  result_.status.atMax = false;
  result_.status.element = -1;
  result_.moved = false;
  result_.taskScale = 1.0;
  result_.saturatedCount = 0;
  result_.commanded.setZero();
  result_.unfollowable.setZero();
  result_.correction.setZero();
  result_.phiRate.setZero(n_);
}

const StepResult& ResolvedRateController::invalid() {
  result_.status.code = StepCode::InvalidCommand;
  return result_;
}

Eigen::Matrix3d ResolvedRateController::frameRotation(const ControlFrame& frame) const {
  switch (frame.kind) {
    case ControlFrame::Kind::Base:
      return Eigen::Matrix3d::Identity();
    case ControlFrame::Kind::Tool:
      return pose_.linear();
    case ControlFrame::Kind::User:
      return frame.pose.linear();
  }
  return Eigen::Matrix3d::Identity();
}

Pose ResolvedRateController::framePose(const ControlFrame& frame) const {
  switch (frame.kind) {
    case ControlFrame::Kind::Base:
      return Pose::Identity();
    case ControlFrame::Kind::Tool:
      return pose_;
    case ControlFrame::Kind::User:
      return frame.pose;
  }
  return Pose::Identity();
}

Twist ResolvedRateController::unfollowablePart(const Twist& rate, const ControlFrame& frame) const {
  // ^P R_F = ^P R_B ^B R_F; the dropped rows of the rate in {P}, rotated back into {F}.
  const Eigen::Matrix3d pRf = pose_.linear().transpose() * frameRotation(frame);
  Twist inP = rotateTwist(pRf, rate);
  const unsigned mask = manipulator_.task().mask;
  for (int c = 0; c < 6; ++c)
    if ((mask >> c) & 1U) inP[c] = 0.0;
  return rotateTwist(pRf.transpose(), inP);
}

bool ResolvedRateController::followable(TaskComponent component, const ControlFrame& frame) const {
  Twist unit = Twist::Zero();
  unit[static_cast<int>(component)] = 1.0;
  return unfollowablePart(unit, frame).norm() < 1e-9;
}

std::string ResolvedRateController::limitLabel(const StepResult& r) const {
  if (r.status.joint < 0 || r.status.joint >= nReal_) return {};
  return manipulator_.realNames()[static_cast<std::size_t>(r.status.joint)] +
         (r.status.atMax ? " max" : " min");
}

Twist ResolvedRateController::poseErrorInTool(const Pose& reference, const Pose& actual) const {
  const Eigen::Matrix3d rt = actual.linear().transpose();
  Twist e;
  e.head<3>() = rt * (reference.translation() - actual.translation());
  e.tail<3>() = rt * rotationVector(reference.linear() * rt);
  const unsigned mask = manipulator_.task().mask;
  for (int c = 0; c < 6; ++c)
    if (!((mask >> c) & 1U)) e[c] = 0.0;
  return e;
}

void ResolvedRateController::reanchorReference() {
  // The reference keeps only what the task controls: an uncontrolled component (rotation about
  // x_P for SERS) follows the arm, or drift correction would fight the null space forever.
  const Twist e = poseErrorInTool(reference_, pose_);
  const Eigen::Matrix3d r = pose_.linear();
  reference_.translation() = pose_.translation() + r * e.head<3>();
  reference_.linear() = rotatedByVector(r * e.tail<3>(), r);
}

const StepResult& ResolvedRateController::stepCartesian(const Twist& rate,
                                                        const ControlFrame& frame, double dt) {
  beginStep();
  if (!(dt > 0.0) || !rate.allFinite()) return invalid();
  target_.active = false;
  const Eigen::Matrix3d bRf = frameRotation(frame);
  Twist rateBase = rotateTwist(bRf, rate);
  clampTwist(rateBase, settings_.motion.linearSpeed, settings_.motion.angularSpeed);
  if (settings_.motion.rampJogs) {
    // Move the command towards the operator's at most accel * dt per step.
    Twist delta = rateBase - lastCommandBase_;
    clampTwist(delta, settings_.motion.linearAccel * dt, settings_.motion.angularAccel * dt);
    rateBase = lastCommandBase_ + delta;
  }
  const Twist unfollowable = unfollowablePart(rate, frame);
  cartesianStep(rateBase, dt);
  result_.unfollowable = unfollowable;
  result_.commanded = rotateTwist(bRf.transpose(), rateBase);
  return result_;
}

const StepResult& ResolvedRateController::cartesianStep(const Twist& rateBase, double dt) {
  const Eigen::Matrix3d rt = pose_.linear().transpose();
  Twist xP = rotateTwist(rt, rateBase);
  // Drift correction; the gain is capped at 0.5/dt so that a long period cannot make the
  // discrete correction overshoot.
  const double gain = std::min(settings_.driftGain, 0.5 / dt);
  Twist correction = Twist::Zero();
  if (gain > 0.0) correction = gain * poseErrorInTool(reference_, pose_);
  result_.correction = rotateTwist(pose_.linear(), correction);
  xP += correction;
  xdot_.resize(m_);
  for (int r = 0; r < m_; ++r) xdot_[r] = xP[taskRows_[static_cast<std::size_t>(r)]];

  nullspaceGradient(z_);

  double scale = 1.0;
  bool blocked = false;
  if (settings_.damping.mode == DampingMode::Paper &&
      result_.sigmaMin <= 1e-12 * std::max(1.0, result_.sigmaMax)) {
    result_.status.code = StepCode::Singular;
    blocked = true;
  } else if (settings_.limits.mode == LimitMode::Sns) {
    blocked = !snsSolve(dt, scale);
  } else {
    result_.damping = dampingFor(result_.sigmaMin);
    if (!factorize(J_, result_.damping, &A_)) {
      result_.status.code = StepCode::Singular;
      blocked = true;
    } else {
      // dPhi = J+ x + (z - J+ (J z)): the homogeneous part without forming I - J+ J.
      applyPseudoinverse(J_, xdot_, dPhi_);
      if (z_.squaredNorm() > 0.0) {
        TaskVector jz;
        detail::taskTimes(J_, z_, jz);
        applyNullspacePseudoinverse(J_, jz, work2_);
        basePart_ = z_ - work2_;
        // The objectives have the lowest priority: the task is scaled to the actuator speed
        // limits first, then as much of the homogeneous part is added as still fits.
        applyM(dPhi_, aReal_);
        applyM(basePart_, bReal_);
        double st = 1.0;
        for (int i = 0; i < nReal_; ++i)
          if (std::abs(aReal_[i]) > realSpeed_[i])
            st = std::min(st, realSpeed_[i] / std::abs(aReal_[i]));
        aReal_ *= st;
        lo_ = -realSpeed_;
        hi_ = realSpeed_;
        const double beta = feasibleFraction(aReal_, bReal_, lo_, hi_);
        dPhi_ = st * dPhi_ + beta * basePart_;
        dReal_ = aReal_ + beta * bReal_;  // dL/dPhi is linear: no third product
      } else {
        applyM(dPhi_, dReal_);
      }
      blocked = !scaleOrStop(dt, scale);
    }
  }
  if (!blocked) blocked = !commit(dt);
  if (blocked) {
    reference_ = pose_;  // no windup against a limit
    return result_;
  }
  result_.taskScale = scale;
  // Advance the reference by the part of the command that was carried out.
  reference_.translation() += scale * dt * rateBase.head<3>();
  reference_.linear() = rotatedByVector(scale * dt * rateBase.tail<3>(), reference_.linear());
  reanchorReference();
  lastCommandBase_ = scale * rateBase;
  return result_;
}

void ResolvedRateController::rateBounds(double dt) {
  // The real rates that keep every actuator inside its range and speed limit this step. A
  // joint that starts outside its range (possible only after reset()) may stay or go back.
  const JointVector& lmin = manipulator_.realMin();
  const JointVector& lmax = manipulator_.realMax();
  lo_.resize(nReal_);
  hi_.resize(nReal_);
  for (int i = 0; i < nReal_; ++i) {
    const double l = result_.real[i], v = realSpeed_[i];
    lo_[i] = std::max(std::min((lmin[i] - l) / dt, 0.0), -v);
    hi_[i] = std::min(std::max((lmax[i] - l) / dt, 0.0), v);
  }
}

bool ResolvedRateController::scaleOrStop(double dt, double& scale) {
  // Speed limits: scale the whole step uniformly (direction kept).
  double s = 1.0;
  for (int i = 0; i < nReal_; ++i)
    if (std::abs(dReal_[i]) > realSpeed_[i]) s = std::min(s, realSpeed_[i] / std::abs(dReal_[i]));
  const JointVector& lmin = manipulator_.realMin();
  const JointVector& lmax = manipulator_.realMax();
  if (settings_.limits.mode == LimitMode::Scale) {
    // Slow down inside the band next to a limit that the joint is moving towards.
    for (int i = 0; i < nReal_; ++i) {
      const double band = settings_.limits.scaleMargin * (lmax[i] - lmin[i]);
      if (!(band > 0.0)) continue;
      double dist = kInf;
      if (dReal_[i] > 0.0)
        dist = lmax[i] - result_.real[i];
      else if (dReal_[i] < 0.0)
        dist = result_.real[i] - lmin[i];
      if (dist < band)
        s = std::min(s, std::max(settings_.limits.minScale, std::max(dist, 0.0) / band));
    }
  }
  dPhi_ *= s;
  dReal_ *= s;
  scale = s;
  if (settings_.limits.mode == LimitMode::Stop) return true;  // commit() stops before a crossing
  // Scale: shorten the step to end on the first limit (linear prediction; commit() corrects
  // the curvature) and report that limit.
  double f = 1.0;
  int joint = -1;
  bool atMax = false;
  for (int i = 0; i < nReal_; ++i) {
    const double d = dReal_[i] * dt;
    if (d > 0.0 && result_.real[i] + d > lmax[i]) {
      const double fi = std::max(0.0, (lmax[i] - result_.real[i]) / d);
      if (fi < f) {
        f = fi;
        joint = i;
        atMax = true;
      }
    } else if (d < 0.0 && result_.real[i] + d < lmin[i]) {
      const double fi = std::max(0.0, (lmin[i] - result_.real[i]) / d);
      if (fi < f) {
        f = fi;
        joint = i;
        atMax = false;
      }
    }
  }
  if (joint >= 0) {
    result_.status.code = StepCode::JointLimit;
    result_.status.joint = joint;
    result_.status.atMax = atMax;
    if (f * std::abs(dReal_[joint]) * dt < 1e-12) return false;  // already there: stop
    dPhi_ *= f;
    scale *= f;
  }
  return true;
}

void ResolvedRateController::updateProjector(int blockIndex) {
  // P_b = I - C_b+ C_b and dPhiN_b = C_b+ c_b for the saturated rows C_b of the module's
  // dL/dPhi block: the block's virtual rates that hold its saturated actuators at their
  // bound rates c_b and leave the remaining freedom to the task.
  const Block& bl = blocks_[static_cast<std::size_t>(blockIndex)];
  const double* d = mData_[current_].data() + 9 * blockIndex;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3> c(0, bl.cols);
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1> bound(0);
  int k = 0;
  c.resize(3, bl.cols);
  bound.resize(3);
  for (int i = 0; i < bl.rows; ++i) {
    const int real = bl.realOffset + i;
    if (!saturated_[static_cast<std::size_t>(real)]) continue;
    for (int j = 0; j < bl.cols; ++j) c(k, j) = d[j * bl.rows + i];
    bound[k] = saturatedRate_[real];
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
  projector_[static_cast<std::size_t>(blockIndex)] = p;
  for (int j = 0; j < bl.cols; ++j) dPhiN_[bl.virtualOffset + j] = dn[j];
  blockSaturated_[static_cast<std::size_t>(blockIndex)] = 1;
}

bool ResolvedRateController::snsSolve(double dt, double& scale) {
  // Saturation in the null space (Flacco, Lee, De Luca 2012, Alg. 1), with the real joints as
  // the saturating variables: the limits are boxes on dL = (dL/dPhi) dPhi, and since dL/dPhi
  // is block diagonal the projector onto "saturated actuators held" is block diagonal too and
  // costs O(n). Iteration 0 (nothing saturated) reuses the factorization of J itself.
  rateBounds(dt);
  std::fill(saturated_.begin(), saturated_.begin() + nReal_, 0);
  std::fill(blockSaturated_.begin(), blockSaturated_.begin() + static_cast<long>(blocks_.size()),
            0);
  dPhiN_.setZero(n_);
  bestDPhi_.setZero(n_);
  double best = -1.0;
  int critical = -1;
  bool criticalAtMax = false, bestFound = false;
  const bool paper = settings_.damping.mode == DampingMode::Paper;
  for (int iter = 0; iter <= nReal_; ++iter) {
    double sigmaMin = result_.sigmaMin;
    const TaskJacobian* jw = &J_;
    if (iter > 0) {
      Jw_ = J_;
      for (std::size_t b = 0; b < blocks_.size(); ++b) {
        if (!blockSaturated_[b]) continue;
        const Block& bl = blocks_[b];
        Jw_.middleCols(bl.virtualOffset, bl.cols) = J_.middleCols(bl.virtualOffset, bl.cols) *
                                                    projector_[b].topLeftCorner(bl.cols, bl.cols);
      }
      jw = &Jw_;
      // sigma_min of J P, warm-started along the motion like that of J.
      detail::gram(Jw_, gramWork_);
      spectrumSns_.update(gramWork_);
      sigmaMin = std::sqrt(spectrumSns_.lambdaMin());
      // No redundancy left: the saturated actuators have taken away a task direction.
      if (sigmaMin <= 1e-7 * std::sqrt(std::max(spectrumSns_.lambdaMax(), 1e-300))) break;
    }
    const double lambda = paper ? 0.0 : dampingFor(sigmaMin);
    if (iter == 0) result_.damping = lambda;
    if (!factorize(*jw, lambda, iter == 0 ? &A_ : &gramWork_)) break;
    // Task part (s = 1) and the rest: held actuators plus the projected objectives.
    applyPseudoinverse(*jw, xdot_, taskPart_);
    // The held actuators' rates and the task's compensation of them; the objectives are added
    // after the loop, as the lowest priority.
    basePart_ = dPhiN_;
    {
      TaskVector jb;
      detail::taskTimes(J_, basePart_, jb);
      applyNullspacePseudoinverse(*jw, jb, work2_);
      basePart_ -= work2_;
    }
    applyM(taskPart_, aReal_);
    applyM(basePart_, bReal_);
    // Largest task scale s in [0, 1] with lo <= b + s a <= hi for the free actuators.
    double smax = 1.0;
    int worst = -1;
    bool worstAtMax = false;
    constexpr double tol = 1e-12;
    for (int i = 0; i < nReal_; ++i) {
      if (saturated_[static_cast<std::size_t>(i)]) continue;
      const double a = aReal_[i], b = bReal_[i];
      double si = kInf;
      bool atMax = false;
      if (b > hi_[i] + tol || b < lo_[i] - tol) {
        si = 0.0;  // the objectives alone push it out: saturate it first
        atMax = b > hi_[i];
      } else if (a > tol) {
        si = (hi_[i] - b) / a;
        atMax = true;
      } else if (a < -tol) {
        si = (lo_[i] - b) / a;
        atMax = false;
      }
      if (si < smax) {
        smax = std::max(si, 0.0);
        worst = i;
        worstAtMax = atMax;
      }
    }
    if (worst < 0) {  // the full task fits
      dPhi_ = basePart_ + taskPart_;
      scale = 1.0;
      bestFound = true;
      best = 1.0;
      if (z_.squaredNorm() > 0.0) {
        // h = P z - (J P)+ (J P z): moves no held actuator and not {P}; add as much as fits.
        work_ = z_;
        for (std::size_t b = 0; b < blocks_.size(); ++b) {
          if (!blockSaturated_[b]) continue;
          const Block& bl = blocks_[b];
          work_.segment(bl.virtualOffset, bl.cols) =
              projector_[b].topLeftCorner(bl.cols, bl.cols) * z_.segment(bl.virtualOffset, bl.cols);
        }
        TaskVector jh;
        detail::taskTimes(J_, work_, jh);
        applyNullspacePseudoinverse(*jw, jh, work2_);
        work_ -= work2_;
        applyM(dPhi_, aReal_);
        applyM(work_, bReal_);
        const double beta = feasibleFraction(aReal_, bReal_, lo_, hi_);
        dPhi_ += beta * work_;
      }
      break;
    }
    if (smax > best) {
      best = smax;
      bestDPhi_ = basePart_ + smax * taskPart_;
      bestFound = true;
      critical = worst;
      criticalAtMax = worstAtMax;
    }
    // Saturate the most critical actuator at the bound it would cross and try again.
    saturated_[static_cast<std::size_t>(worst)] = 1;
    saturatedRate_[worst] = worstAtMax ? hi_[worst] : lo_[worst];
    updateProjector(blockOfReal_[static_cast<std::size_t>(worst)]);
    ++result_.saturatedCount;
  }
  if (best < 1.0) {
    if (!bestFound || best < 1e-3) {
      // No redundancy left to carry the task on: this is where sns stops.
      result_.status.code = StepCode::JointLimit;
      result_.status.joint = critical;
      result_.status.atMax = criticalAtMax;
      return false;
    }
    dPhi_ = bestDPhi_;
    scale = best;
    result_.status.joint = critical;
    result_.status.atMax = criticalAtMax;
  }
  return true;
}

bool ResolvedRateController::commit(double dt) {
  // Integrate, run module inverse kinematics, and make sure the commanded real joints are
  // inside their limits exactly: the linear predictions above are first-order, so the last
  // word is the exact L(Phi).
  const JointVector& lmin = manipulator_.realMin();
  const JointVector& lmax = manipulator_.realMax();
  const int next = 1 - current_;
  double* md = mData_[next].data();
  int failed = -1;
  bool ok = false;
  for (int attempt = 0; attempt < 6; ++attempt) {
    phiTrial_ = result_.phi + dt * dPhi_;
    if (moduleIK(phiTrial_, realTrial_, md, &failed) == KinematicsStatus::Ok) {
      ok = true;
      break;
    }
    dPhi_ *= 0.5;  // shorter steps towards the edge of the assemblable set
  }
  if (!ok) {
    result_.status.code = StepCode::Unassemblable;
    result_.status.element = failed;
    return false;
  }
  int worst = -1;
  double worstExcess = 0.0;
  bool worstAtMax = false;
  for (int i = 0; i < nReal_; ++i) {
    const double lo = std::min(lmin[i], result_.real[i]), hi = std::max(lmax[i], result_.real[i]);
    double excess = 0.0;
    if (realTrial_[i] > hi)
      excess = realTrial_[i] - hi;
    else if (realTrial_[i] < lo)
      excess = lo - realTrial_[i];
    if (excess > worstExcess) {
      worstExcess = excess;
      worst = i;
      worstAtMax = realTrial_[i] > hi;
    }
  }
  // A crossing by no more than rounding is not a crossing: a move whose target lies exactly
  // on a limit (every waypoint taught at the SERS start, where theta2 sits on its minimum)
  // would otherwise stop one step short and report the limit. It is clamped onto the limit,
  // as in the other modes.
  constexpr double kRoundingSlack = 1e-9;  // in or rad
  if (worst >= 0) {
    if (settings_.limits.mode == LimitMode::Stop && worstExcess > kRoundingSlack) {
      // The paper: stop as soon as a limit would be crossed, at the last valid configuration.
      result_.status.code = StepCode::JointLimit;
      result_.status.joint = worst;
      result_.status.atMax = worstAtMax;
      return false;
    }
    // Clamp in real space and take Phi from module forward kinematics, so that L is inside
    // its range exactly and Phi is consistent with it.
    for (std::size_t b = 0; b < blocks_.size(); ++b) {
      const Block& bl = blocks_[b];
      bool clamped = false;
      for (int k = 0; k < bl.rows; ++k) {
        const int i = bl.realOffset + k;
        const double lo = std::min(lmin[i], result_.real[i]),
                     hi = std::max(lmax[i], result_.real[i]);
        if (realTrial_[i] > hi || realTrial_[i] < lo) {
          realTrial_[i] = std::clamp(realTrial_[i], lo, hi);
          clamped = true;
        }
      }
      if (!clamped) continue;
      const ChainElement& el = *elementInfo_[static_cast<std::size_t>(bl.element)].element;
      double phiBlock[3], guess[3], realBlock[3];
      for (int j = 0; j < bl.cols; ++j) guess[j] = phiTrial_[bl.virtualOffset + j];
      if (el.forwardKinematics(realTrial_.data() + bl.realOffset, phiBlock, guess) !=
              KinematicsStatus::Ok ||
          el.inverseKinematics(phiBlock, realBlock, md + 9 * b) != KinematicsStatus::Ok) {
        result_.status.code = StepCode::Unassemblable;
        result_.status.element = bl.element;
        return false;
      }
      for (int j = 0; j < bl.cols; ++j) phiTrial_[bl.virtualOffset + j] = phiBlock[j];
    }
  }
  accept(dt);
  return true;
}

void ResolvedRateController::accept(double dt) {
  result_.phiRate = (phiTrial_ - result_.phi) * (1.0 / dt);  // one division, not one per joint
  result_.moved = result_.phiRate.squaredNorm() > 0.0;
  result_.phi = phiTrial_;
  result_.real = realTrial_;
  current_ = 1 - current_;
  evaluateTask();
}

const StepResult& ResolvedRateController::stepVirtualJoint(int i, double rate, double dt) {
  beginStep();
  if (i < 0 || i >= n_ || !(dt > 0.0) || !std::isfinite(rate)) return invalid();
  target_.active = false;
  dPhi_.setZero(n_);
  dPhi_[i] = rate;
  if (settings_.motion.rampJogs) {
    const double a = manipulator_.virtualIsAngle(i) ? settings_.motion.angularAccel
                                                    : settings_.motion.linearAccel;
    dPhi_[i] = lastJointRate_[i] + std::clamp(rate - lastJointRate_[i], -a * dt, a * dt);
  }
  jointStep(dt);
  lastJointRate_.setZero(n_);
  lastJointRate_[i] = result_.phiRate[i];
  return result_;
}

const StepResult& ResolvedRateController::jointStep(double dt) {
  // A joint-space motion: no task, so limits shorten the step (scale, sns) or stop it (stop).
  double scale = 1.0;
  const LimitMode mode = settings_.limits.mode;
  if (mode == LimitMode::Sns) settings_.limits.mode = LimitMode::Scale;
  applyM(dPhi_, dReal_);
  bool ok = scaleOrStop(dt, scale);
  settings_.limits.mode = mode;
  if (ok) ok = commit(dt);
  if (ok) result_.taskScale = scale;
  reference_ = pose_;
  return result_;
}

const StepResult& ResolvedRateController::stepRealJoint(int i, double rate, double dt) {
  beginStep();
  if (i < 0 || i >= nReal_ || !(dt > 0.0) || !std::isfinite(rate)) return invalid();
  target_.active = false;
  const double v = std::clamp(rate, -realSpeed_[i], realSpeed_[i]);
  const JointVector& lmin = manipulator_.realMin();
  const JointVector& lmax = manipulator_.realMax();
  realTrial_ = result_.real;
  double goal = realTrial_[i] + v * dt;
  const double lo = std::min(lmin[i], result_.real[i]), hi = std::max(lmax[i], result_.real[i]);
  if (goal > hi || goal < lo) {
    result_.status.code = StepCode::JointLimit;
    result_.status.joint = i;
    result_.status.atMax = goal > hi;
    if (settings_.limits.mode == LimitMode::Stop) {
      reference_ = pose_;
      return result_;
    }
    goal = std::clamp(goal, lo, hi);
  }
  realTrial_[i] = goal;
  // Module forward kinematics from the new lengths with the others held exactly.
  const Block& bl = blocks_[static_cast<std::size_t>(blockOfReal_[static_cast<std::size_t>(i)])];
  const ChainElement& el = *elementInfo_[static_cast<std::size_t>(bl.element)].element;
  phiTrial_ = result_.phi;
  double phiBlock[3], realBlock[3];
  const int next = 1 - current_;
  double* md = mData_[next].data();
  std::copy(mData_[current_].begin(),
            mData_[current_].begin() + static_cast<long>(9 * blocks_.size()), mData_[next].begin());
  if (el.forwardKinematics(realTrial_.data() + bl.realOffset, phiBlock,
                           phiTrial_.data() + bl.virtualOffset) != KinematicsStatus::Ok ||
      el.inverseKinematics(phiBlock, realBlock,
                           md + 9 * blockOfReal_[static_cast<std::size_t>(i)]) !=
          KinematicsStatus::Ok) {
    result_.status.code = StepCode::Unassemblable;
    result_.status.element = bl.element;
    return result_;
  }
  for (int j = 0; j < bl.cols; ++j) phiTrial_[bl.virtualOffset + j] = phiBlock[j];
  const StepCode reason = result_.status.code;
  accept(dt);
  result_.status.code = reason;
  reference_ = pose_;
  return result_;
}

// ---------------------------------------------------------------------------------------------
// Position control

namespace {

// The largest rate of the path parameter from which a stop at the end of `remaining` is still
// possible by decelerating at `accel` per step of `dt` (the discrete braking distance
// v^2 / 2a - v dt / 2 plus this step's own v dt).
double stoppableSpeed(double remaining, double accel, double dt) {
  if (remaining <= 0.0) return 0.0;
  const double h = 0.5 * dt;
  return accel * (-h + std::sqrt(h * h + 2.0 * remaining / accel));
}

}  // namespace

bool ResolvedRateController::setTarget(const Pose& target, const ControlFrame& frame,
                                       const MoveProfile& profile) {
  if (!target.matrix().allFinite()) return false;
  const Pose goal = framePose(frame) * target;
  Target t;
  t.active = true;
  t.joint = false;
  t.start = pose_;
  t.goal = goal;
  const Eigen::AngleAxisd rot(goal.linear() * pose_.linear().transpose());
  t.axis = rot.axis();
  t.angle = rot.angle();
  const double dist = (goal.translation() - pose_.translation()).norm();
  const MotionLimits& ml = settings_.motion;
  const double v =
      profile.linearSpeed > 0.0 ? profile.linearSpeed : std::min(ml.linearSpeed, 1e300);
  const double w =
      profile.angularSpeed > 0.0 ? profile.angularSpeed : std::min(ml.angularSpeed, 1e300);
  const double a = profile.linearAccel > 0.0 ? profile.linearAccel : ml.linearAccel;
  const double aw = profile.angularAccel > 0.0 ? profile.angularAccel : ml.angularAccel;
  // One normalized path parameter u in [0, 1] for translation and rotation, so both arrive
  // together; its limits are the tightest of the two.
  t.uSpeed = kInf;
  t.uAccel = kInf;
  if (dist > 1e-12) {
    t.uSpeed = std::min(t.uSpeed, v / dist);
    t.uAccel = std::min(t.uAccel, a / dist);
  }
  if (t.angle > 1e-12) {
    t.uSpeed = std::min(t.uSpeed, w / t.angle);
    t.uAccel = std::min(t.uAccel, aw / t.angle);
  }
  if (!std::isfinite(t.uSpeed)) t.uSpeed = t.uAccel = 1e6;  // already there
  t.u = 0.0;
  t.uDot = 0.0;
  t.phiStart = result_.phi;
  t.phiGoal = result_.phi;
  target_ = t;
  reference_ = pose_;
  lastCommandBase_.setZero();
  return true;
}

bool ResolvedRateController::setTarget(const JointVector& phiTarget, const MoveProfile& profile) {
  if (phiTarget.size() != n_ || !phiTarget.allFinite()) return false;
  Target t;
  t.active = true;
  t.joint = true;
  t.phiStart = result_.phi;
  t.phiGoal = phiTarget;
  const MotionLimits& ml = settings_.motion;
  t.uSpeed = kInf;
  t.uAccel = kInf;
  for (int i = 0; i < n_; ++i) {
    const double d = std::abs(phiTarget[i] - result_.phi[i]);
    if (d < 1e-12) continue;
    const bool angle = manipulator_.virtualIsAngle(i);
    const double v = angle ? (profile.angularSpeed > 0.0 ? profile.angularSpeed : ml.angularSpeed)
                           : (profile.linearSpeed > 0.0 ? profile.linearSpeed : ml.linearSpeed);
    const double a = angle ? (profile.angularAccel > 0.0 ? profile.angularAccel : ml.angularAccel)
                           : (profile.linearAccel > 0.0 ? profile.linearAccel : ml.linearAccel);
    t.uSpeed = std::min(t.uSpeed, v / d);
    t.uAccel = std::min(t.uAccel, a / d);
  }
  if (!std::isfinite(t.uSpeed)) t.uSpeed = t.uAccel = 1e6;
  target_ = t;
  reference_ = pose_;
  return true;
}

const StepResult& ResolvedRateController::stepToTarget(double dt) {
  beginStep();
  if (!(dt > 0.0)) return invalid();
  if (!target_.active) {
    result_.status.code = StepCode::NoTarget;
    return result_;
  }
  Target& t = target_;
  // Trapezoidal profile of u: accelerate by at most uAccel dt per step, cruise at uSpeed,
  // and brake early enough to stop exactly at u = 1.
  const double remaining = 1.0 - t.u;
  double v = std::min({t.uDot + t.uAccel * dt, t.uSpeed, stoppableSpeed(remaining, t.uAccel, dt)});
  v = std::max(v, t.uDot - t.uAccel * dt);
  if (v * dt > remaining) v = remaining / dt;
  v = std::max(v, 0.0);
  const double uNext = std::min(1.0, t.u + v * dt);
  if (t.joint) {
    // Feed-forward along the line in Phi plus a correction towards the profile's point.
    const double gain = std::min(std::max(settings_.driftGain, 1.0), 0.5 / dt);
    dPhi_ = v * (t.phiGoal - t.phiStart) +
            gain * (t.phiStart + t.u * (t.phiGoal - t.phiStart) - result_.phi);
    jointStep(dt);
  } else {
    // The reference is the profile's point at the start of this step; the feed-forward twist
    // moves it to uNext.
    reference_.translation() =
        t.start.translation() + t.u * (t.goal.translation() - t.start.translation());
    reference_.linear() =
        Eigen::AngleAxisd(t.u * t.angle, t.axis).toRotationMatrix() * t.start.linear();
    Twist ff;
    ff.head<3>() = v * (t.goal.translation() - t.start.translation());
    ff.tail<3>() = v * t.angle * t.axis;
    cartesianStep(ff, dt);
    result_.commanded = ff;
  }
  const bool blocked = result_.status.code == StepCode::JointLimit && !result_.moved;
  if (blocked || result_.status.code == StepCode::Unassemblable ||
      result_.status.code == StepCode::Singular) {
    t.active = false;
    return result_;
  }
  t.u = uNext;
  t.uDot = v;
  if (t.u >= 1.0 && v == 0.0) {
    bool there;
    if (t.joint) {
      there = (result_.phi - t.phiGoal).cwiseAbs().maxCoeff() < 1e-6;
    } else {
      const Twist e = poseErrorInTool(t.goal, pose_);
      there = e.head<3>().norm() < 1e-4 && e.tail<3>().norm() < 1e-5;
    }
    if (there) {
      result_.status.code = StepCode::TargetReached;
      t.active = false;
    }
  }
  return result_;
}

}  // namespace vgt
