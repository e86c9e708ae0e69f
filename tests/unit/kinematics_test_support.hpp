#pragma once
// Reference maths for the kinematics tests, written from the paper and the spec rather than
// from the code under test: elementary homogeneous transforms, a modified D-H row, pose
// comparisons, finite differences and seeded samplers of real and virtual configurations.

#include "vgt/config.hpp"
#include "vgt/elements/double_octahedral_module.hpp"
#include "vgt/elements/planar_truss_module.hpp"
#include "vgt/elements/serial_joint.hpp"
#include "vgt/manipulator.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace vgt::test {

inline constexpr double kPi = std::numbers::pi;
inline double deg(double d) {
  return d * kPi / 180.0;
}

// Elementary transforms written out element by element, so that a convention error in the
// library's own rotation helpers cannot hide behind the same helper here.
inline Eigen::Matrix4d rotX(double q) {
  const double c = std::cos(q), s = std::sin(q);
  Eigen::Matrix4d t;
  t << 1, 0, 0, 0, 0, c, -s, 0, 0, s, c, 0, 0, 0, 0, 1;
  return t;
}
inline Eigen::Matrix4d rotY(double q) {
  const double c = std::cos(q), s = std::sin(q);
  Eigen::Matrix4d t;
  t << c, 0, s, 0, 0, 1, 0, 0, -s, 0, c, 0, 0, 0, 0, 1;
  return t;
}
inline Eigen::Matrix4d rotZ(double q) {
  const double c = std::cos(q), s = std::sin(q);
  Eigen::Matrix4d t;
  t << c, -s, 0, 0, s, c, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1;
  return t;
}
inline Eigen::Matrix4d transX(double a) {
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  t(0, 3) = a;
  return t;
}
inline Eigen::Matrix4d transZ(double d) {
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  t(2, 3) = d;
  return t;
}
// One row of Table 1 (Craig's modified D-H): alpha_{i-1}, a_{i-1}, d_i, theta_i.
inline Eigen::Matrix4d dhRow(double alphaPrev, double aPrev, double d, double theta) {
  return rotX(alphaPrev) * transX(aPrev) * rotZ(theta) * transZ(d);
}

inline Eigen::Matrix4d matrixOf(const Pose& p) {
  return p.matrix();
}

// Angle of the rotation R_a^T R_b, robust for small angles.
inline double rotationAngle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  const Eigen::Matrix3d d = a.transpose() * b;
  const Eigen::Vector3d v(d(2, 1) - d(1, 2), d(0, 2) - d(2, 0), d(1, 0) - d(0, 1));
  return std::atan2(0.5 * v.norm(), 0.5 * (d.trace() - 1.0));
}

inline double positionError(const Eigen::Matrix4d& a, const Eigen::Matrix4d& b) {
  return (a.block<3, 1>(0, 3) - b.block<3, 1>(0, 3)).norm();
}
inline double rotationError(const Eigen::Matrix4d& a, const Eigen::Matrix4d& b) {
  return rotationAngle(a.block<3, 3>(0, 0), b.block<3, 3>(0, 0));
}

// The vector of a skew-symmetric matrix (the symmetric part, a finite-difference residue, is
// averaged away).
inline Eigen::Vector3d vee(const Eigen::Matrix3d& w) {
  return 0.5 * Eigen::Vector3d(w(2, 1) - w(1, 2), w(0, 2) - w(2, 0), w(1, 0) - w(0, 1));
}

inline JointVector toJoint(const std::vector<double>& v) {
  JointVector j(static_cast<int>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) j[static_cast<int>(i)] = v[i];
  return j;
}

inline double uniform(std::mt19937& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

// The spec's closed form for a straight module: r = S/2 + sqrt(L^2 - (Rb^2 + Rm^2 - Rb Rm)).
inline double specStraightR(const DoubleOctahedralParams& p, double batten) {
  const double rb = p.L0 / std::sqrt(3.0), rm = batten / std::sqrt(3.0);
  return p.S / 2.0 + std::sqrt(p.L * p.L - (rb * rb + rm * rm - rb * rm));
}

// The planar module's limits [L_MIN, L_MAX] also hold lengths that cannot be assembled (the
// diagonal L3 = 18 with L2 = 8 is a flat triangle on a base of 10), so real samples for it are
// drawn from a box in which every triangle of the module is strict.
inline void samplePlanarReal(const PlanarTrussParams& p, std::mt19937& rng, double* real) {
  const double lo = std::max(p.Lmin, p.L0), hi = std::min(p.Lmax, 1.4 * p.L0);
  real[0] = uniform(rng, lo, hi);
  real[1] = uniform(rng, lo, hi);
  const double straightDiagonal = std::hypot(0.5 * (real[0] + real[1]), p.L0);
  real[2] = std::min(p.Lmax, uniform(rng, 0.9, 1.1) * straightDiagonal);
}

// Real joints inside the limits: serial joints and battens uniform in their ranges (planar
// modules as above).
inline JointVector sampleReal(const Manipulator& m, std::mt19937& rng) {
  JointVector real(m.realDof());
  for (std::size_t e = 0; e < m.elements().size(); ++e) {
    const ChainElement& el = *m.elements()[e];
    const int off = m.slice(static_cast<int>(e)).realOffset;
    if (const auto* pl = dynamic_cast<const PlanarTrussModule*>(&el)) {
      samplePlanarReal(pl->params(), rng, real.data() + off);
      continue;
    }
    for (int k = 0; k < el.realCount(); ++k) {
      const JointLimits l = el.realLimits(k);
      real[off + k] = uniform(rng, l.min, l.max);
    }
  }
  return real;
}

// `tolerance` admits the rounding of lengths computed for a configuration at its limits.
inline bool insideLimits(const Manipulator& m, const JointVector& real, double tolerance = 0.0) {
  for (int i = 0; i < m.realDof(); ++i)
    if (real[i] < m.realMin()[i] - tolerance || real[i] > m.realMax()[i] + tolerance) return false;
  return true;
}

// The box virtual samples of a double-octahedral module are drawn from: |alpha|, |beta| below
// kVirtualBoxAngle, r from the straight r at L_MAX minus kVirtualBoxBelowR to the straight r at
// L_MIN plus kVirtualBoxAboveR. It need not hold the whole workspace (the paper-model search
// in test_exactness.cpp uses boxes that do); the round trips only need points inside it.
inline constexpr double kVirtualBoxAngle = 0.6;
inline constexpr double kVirtualBoxBelowR = 2.0;
inline constexpr double kVirtualBoxAboveR = 0.5;

// Virtual joints drawn directly in virtual space (not through the module FK), element by
// element, each kept only when its real joints fall inside the limits: the virtual -> real ->
// virtual round trip then starts from points the real manipulator can reach.
inline JointVector sampleVirtualInsideLimits(const Manipulator& m, std::mt19937& rng) {
  JointVector phi(m.virtualDof());
  for (std::size_t e = 0; e < m.elements().size(); ++e) {
    const ChainElement& el = *m.elements()[e];
    const int off = m.slice(static_cast<int>(e)).virtualOffset;
    double* q = phi.data() + off;
    for (int attempt = 0;; ++attempt) {
      if (attempt > 10000)
        throw std::runtime_error("test bug: no virtual sample inside the limits of " + el.name());
      if (const auto* dm = dynamic_cast<const DoubleOctahedralModule*>(&el)) {
        const auto& p = dm->params();
        q[0] = uniform(rng, -kVirtualBoxAngle, kVirtualBoxAngle);
        q[1] = uniform(rng, -kVirtualBoxAngle, kVirtualBoxAngle);
        q[2] = uniform(rng, specStraightR(p, p.Lmax) - kVirtualBoxBelowR,
                       specStraightR(p, p.Lmin) + kVirtualBoxAboveR);
      } else if (const auto* pl = dynamic_cast<const PlanarTrussModule*>(&el)) {
        const auto& p = pl->params();
        q[0] = uniform(rng, p.Lmin, p.Lmax);
        q[1] = uniform(rng, -0.4 * p.L0, 0.4 * p.L0);
        q[2] = uniform(rng, -0.6, 0.6);
      } else if (el.virtualCount() == 1) {
        const JointLimits l = el.realLimits(0);
        q[0] = uniform(rng, l.min, l.max);
      }
      double real[3];
      if (el.realCount() == 0) break;
      if (el.inverseKinematics(q, real, nullptr) != KinematicsStatus::Ok) continue;
      bool inside = true;
      for (int k = 0; k < el.realCount(); ++k) {
        const JointLimits l = el.realLimits(k);
        inside = inside && real[k] >= l.min && real[k] <= l.max;
      }
      if (inside) break;
    }
  }
  return phi;
}

// A virtual configuration for Jacobian checks: any point of virtual space will do, so it is the
// neutral configuration plus a generous random perturbation.
inline JointVector perturbedVirtual(const Manipulator& m, std::mt19937& rng) {
  JointVector phi = m.neutralVirtual();
  for (int i = 0; i < m.virtualDof(); ++i) {
    phi[i] += m.virtualIsAngle(i) ? uniform(rng, -0.6, 0.6) : uniform(rng, -3.0, 3.0);
  }
  return phi;
}

// The double-octahedral module at chain position `element` (a test bug if it is another type).
inline const DoubleOctahedralModule& moduleAt(const Manipulator& m, int element) {
  const auto* dm = dynamic_cast<const DoubleOctahedralModule*>(
      m.elements()[static_cast<std::size_t>(element)].get());
  if (!dm) throw std::runtime_error("test bug: element is not a double-octahedral module");
  return *dm;
}

}  // namespace vgt::test
