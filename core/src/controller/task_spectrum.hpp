#pragma once
// Small dense linear algebra for the task-space matrices of the controller: A = J J^T is at
// most 6 x 6, and is factored or analysed once or twice per control step.
//
// Why not Eigen's LLT / SelfAdjointEigenSolver: with the fixed-capacity dynamic types the step
// needs (m is 5 for SERS, 6 for a full task), Eigen takes its general blocked code paths. Measured
// on this machine for a 5 x 5 A: LLT compute + solve 190 ns, eigenvalues alone 950 ns. The plain
// loops here cost a fraction of that (docs/performance.md), and they stay exact: the extreme
// eigenvalues are iterated until the residual certifies them, and fall back to a full Jacobi
// decomposition when the warm start does not converge in a few iterations.
#include "vgt/types.hpp"

#include <array>
#include <cmath>
#include <cstddef>
#include <type_traits>

namespace vgt {

// J J^T of a task Jacobian (at most 6 x 6), with fixed-capacity storage.
using TaskSquareMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, 6, 6>;

namespace detail {

using SmallMatrix = TaskSquareMatrix;
using SmallVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, 6, 1>;

// Calls f(std::integral_constant<int, M>) with M = m for the task sizes that occur (5 for
// SERS, 6 for a full task) and M = 0 otherwise. With M known the loops below have constant
// trip counts and strides, and the compiler unrolls them: about twice as fast for 5 x 5.
template <class F>
decltype(auto) withTaskSize(int m, F&& f) {
  switch (m) {
    case 5:
      return f(std::integral_constant<int, 5>{});
    case 6:
      return f(std::integral_constant<int, 6>{});
    default:
      return f(std::integral_constant<int, 0>{});
  }
}

// A = J J^T, both triangles. J is m x n column-major: walking columns keeps the access
// contiguous. The full square rather than one triangle: with m known the rank-one updates of
// whole columns vectorize, and the triangle's ragged rows did not.
inline void gram(const TaskJacobian& j, SmallMatrix& a) {
  const int mr = static_cast<int>(j.rows()), n = static_cast<int>(j.cols());
  a.resize(mr, mr);
  withTaskSize(mr, [&](auto size) {
    constexpr int M = decltype(size)::value;
    // One Eigen expression for every size, fixed at compile time for 5 and 6 rows, so that
    // each column's rank-one update vectorizes. The accumulator starts from zeros: starting
    // from the first column's product was no faster, and GCC 12.2 -O3 miscompiled it for M = 6
    // (SmallCholesky.SolvesAndDeterminantMatchEigen catches that).
    constexpr int S = M ? M : Eigen::Dynamic, Max = M ? M : 6;
    using Square = Eigen::Matrix<double, S, S, Eigen::ColMajor, Max, Max>;
    using Column = Eigen::Matrix<double, S, 1, Eigen::ColMajor, Max, 1>;
    const int m = M ? M : mr;
    Square acc = Square::Zero(m, m);
    const double* jd = j.data();
    for (int c = 0; c < n; ++c) {
      const Eigen::Map<const Column> col(jd + static_cast<std::ptrdiff_t>(c) * m, m);
      acc.noalias() += col * col.transpose();
    }
    double* ad = a.data();
    Eigen::Map<Square> out(ad, m, m);
    out = acc;
    // Exactly symmetric (both triangles' sums ran in the same order, but make it certain).
    for (int r = 0; r < m; ++r)
      for (int s = 0; s < r; ++s) ad[r * m + s] = ad[s * m + r];
  });
}

// y = J x and x = J^T y for a task Jacobian: Eigen's general matrix-vector kernels, on the
// fixed-capacity dynamic types, cost more in dispatch than in arithmetic at these sizes.
template <class In, class Out>
void taskTimes(const TaskJacobian& j, const In& x, Out& y) {
  const int mr = static_cast<int>(j.rows()), n = static_cast<int>(j.cols());
  y.resize(mr);
  withTaskSize(mr, [&](auto size) {
    constexpr int M = decltype(size)::value;
    const int m = M ? M : mr;
    std::array<double, 6> acc{};
    const double* jd = j.data();
    for (int c = 0; c < n; ++c) {
      const double xc = x[c];
      for (int r = 0; r < m; ++r) acc[static_cast<std::size_t>(r)] += jd[c * m + r] * xc;
    }
    for (int r = 0; r < m; ++r) y[r] = acc[static_cast<std::size_t>(r)];
  });
}

template <class In, class Out>
void taskTransposeTimes(const TaskJacobian& j, const In& y, Out& x) {
  const int mr = static_cast<int>(j.rows()), n = static_cast<int>(j.cols());
  x.resize(n);
  withTaskSize(mr, [&](auto size) {
    constexpr int M = decltype(size)::value;
    const int m = M ? M : mr;
    std::array<double, 6> yv{};
    for (int r = 0; r < m; ++r) yv[static_cast<std::size_t>(r)] = y[r];
    const double* jd = j.data();
    for (int c = 0; c < n; ++c) {
      double s = 0.0;
      for (int r = 0; r < m; ++r) s += jd[c * m + r] * yv[static_cast<std::size_t>(r)];
      x[c] = s;
    }
  });
}

// Cholesky A + shift I = L L^T of a symmetric m x m matrix (m <= 6), kept as its square-root
// free form L = U D^1/2 (U unit lower triangular, D diagonal): A + shift I = U D U^T. Each
// pivot then costs one division instead of a square root and a division. The step factors
// three or four of these, and each pivot's square root sat on the critical path of the next
// column (docs/performance.md).
class SmallCholesky {
 public:
  // False when a pivot is not positive (A + shift I is not positive definite to round-off).
  // sign = -1 factors shift I - A instead.
  bool compute(const SmallMatrix& a, double shift = 0.0, double sign = 1.0) {
    size_ = static_cast<int>(a.rows());
    ok_ = withTaskSize(
        size_, [&](auto size) { return factor<decltype(size)::value>(a.data(), shift, sign); });
    return ok_;
  }
  bool ok() const { return ok_; }
  int size() const { return size_; }
  // L_ii of the Cholesky factor.
  double diagonal(int i) const { return std::sqrt(d_[static_cast<std::size_t>(i)]); }
  // sqrt(det(A + shift I)) = prod L_ii = sqrt(prod D_ii).
  double sqrtDeterminant() const {
    double p = 1.0;
    for (int i = 0; i < size_; ++i) p *= d_[static_cast<std::size_t>(i)];
    return std::sqrt(p);
  }
  // x = (A + shift I)^-1 b; x may alias b.
  template <class In, class Out>
  void solve(const In& b, Out& x) const {
    x.resize(size_);
    // The copies inside the size dispatch: with a constant count they are a few moves, not a
    // call to memcpy.
    withTaskSize(size_, [&](auto size) {
      constexpr int M = decltype(size)::value;
      const int m = M ? M : size_;
      std::array<double, 6> y;
      for (int i = 0; i < m; ++i) y[static_cast<std::size_t>(i)] = b[i];
      substitute<M>(y.data());
      for (int i = 0; i < m; ++i) x[i] = y[static_cast<std::size_t>(i)];
    });
  }

 private:
  static constexpr std::size_t idx(int i, int j) { return static_cast<std::size_t>(i * 6 + j); }

  template <int M>
  bool factor(const double* ad, double shift, double sign) {
    const int m = M ? M : size_;
    // w_(i,k) = U_(i,k) D_k, kept next to U so that each inner product is one multiply-add.
    // Not zeroed: column k of w is written before any column after it reads it, and zeroing
    // it cost a sixth of the factor's time (Part/Spectrum).
    std::array<double, 36> w;
    for (int j = 0; j < m; ++j) {
      double d = sign * ad[j * m + j] + shift;
      for (int k = 0; k < j; ++k) d -= u_[idx(j, k)] * w[idx(j, k)];
      if (!(d > 0.0)) return false;
      d_[static_cast<std::size_t>(j)] = d;
      const double inv = 1.0 / d;
      inv_[static_cast<std::size_t>(j)] = inv;
      for (int i = j + 1; i < m; ++i) {
        double s = sign * ad[j * m + i];
        for (int k = 0; k < j; ++k) s -= u_[idx(i, k)] * w[idx(j, k)];
        w[idx(i, j)] = s;
        u_[idx(i, j)] = s * inv;
      }
    }
    return true;
  }

  // In place: forward with U, scale by D^-1, back with U^T.
  template <int M>
  void substitute(double* y) const {
    const int m = M ? M : size_;
    for (int i = 0; i < m; ++i) {
      double s = y[i];
      for (int k = 0; k < i; ++k) s -= u_[idx(i, k)] * y[k];
      y[i] = s;
    }
    for (int i = 0; i < m; ++i) y[i] *= inv_[static_cast<std::size_t>(i)];
    for (int i = m - 1; i >= 0; --i) {
      double s = y[i];
      for (int k = i + 1; k < m; ++k) s -= u_[idx(k, i)] * y[k];
      y[i] = s;
    }
  }

  // Written by compute() before anything reads them (every read is bounded by size_, which is 0
  // until then). Not zero-initialized: the step constructs a factor on the stack for each
  // shifted inverse iteration, and clearing 400 bytes each time showed in the profile.
  std::array<double, 36> u_;
  std::array<double, 6> d_;
  std::array<double, 6> inv_;  // 1 / D_ii: the solves then multiply
  int size_ = 0;
  bool ok_ = false;
};

// Cyclic Jacobi eigenvalue iteration on a small symmetric matrix. On return `a` is diagonal to
// round-off (its diagonal holds the eigenvalues) and `v` has been multiplied by the rotations,
// so with v = I on entry A = V diag V^T. Exact, but ~1 us for 5 x 5: the fallback only.
inline void jacobiEigen(SmallMatrix& a, SmallMatrix& v, int m, int maxSweeps) {
  for (int sweep = 0; sweep < maxSweeps; ++sweep) {
    double off = 0.0, diag = 0.0;
    for (int p = 0; p < m; ++p) {
      diag += a(p, p) * a(p, p);
      for (int q = p + 1; q < m; ++q) off += a(p, q) * a(p, q);
    }
    // Off-diagonal below 1e-12 of the diagonal: the eigenvalues are then exact to ~1e-24
    // relative (the error is quadratic in the off-diagonal part).
    if (off <= 1e-24 * diag || off < 1e-300) return;
    for (int p = 0; p < m; ++p) {
      for (int q = p + 1; q < m; ++q) {
        const double apq = a(p, q);
        if (apq * apq <= 1e-30 * std::abs(a(p, p) * a(q, q)) || std::abs(apq) < 1e-300) continue;
        const double theta = (a(q, q) - a(p, p)) / (2.0 * apq);
        const double t =
            (theta >= 0.0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1.0));
        const double c = 1.0 / std::sqrt(t * t + 1.0), s = t * c;
        for (int k = 0; k < m; ++k) {
          const double akp = a(k, p), akq = a(k, q);
          a(k, p) = c * akp - s * akq;
          a(k, q) = s * akp + c * akq;
        }
        for (int k = 0; k < m; ++k) {
          const double apk = a(p, k), aqk = a(q, k);
          a(p, k) = c * apk - s * aqk;
          a(q, k) = s * apk + c * aqk;
        }
        for (int k = 0; k < m; ++k) {
          const double vkp = v(k, p), vkq = v(k, q);
          v(k, p) = c * vkp - s * vkq;
          v(k, q) = s * vkp + c * vkq;
        }
      }
    }
  }
}

// The smallest and largest eigenvalues of a symmetric positive semi-definite A, with their
// eigenvectors kept between calls as the warm start. Along a jog A changes little from one
// control step to the next, so each extreme eigenpair is refined from the previous one by
// shifted inverse iteration, which converges in one or two solves because the shift sits just
// beyond the eigenvalue wanted. The shift is also the certificate, by inertia: A - mu I is
// positive definite (has a Cholesky factor) exactly when every eigenvalue exceeds mu, so a
// successful factor proves that no eigenvalue lies beyond the shift; the Rayleigh quotient is
// a bound from the other side. A warm vector that followed the wrong eigenvector through a
// crossing fails the certificate, and the full Jacobi decomposition answers instead.
class ExtremeEigenvalues {
 public:
  double lambdaMin() const { return lmin_; }
  double lambdaMax() const { return lmax_; }
  void invalidate() { warm_ = false; }
  // Inverse iterations of the last update (diagnostics and tests); -1 when it fell back to the
  // full decomposition.
  int lastIterations() const { return iterations_; }

  void update(const SmallMatrix& a) {
    const int m = static_cast<int>(a.rows());
    if (warm_ && vmin_.size() == m && iterate(a, m)) return;
    full(a, m);
  }

  // The residual of both eigenvectors is below kTolerance * lambda_max, so each value is
  // accurate to about (kTolerance lambda_max)^2 / gap. The certificate, which proves that the
  // value is the extreme one and not a neighbour, is looser: within kCertifiedRelative of the
  // value plus kTolerance * lambda_max. It is also the shift of the inverse iteration, and
  // with the extrapolated warm start one solve then meets kTolerance on almost every step
  // (1e-4 needed two; below 1e-6 the first factor fails more often).
  static constexpr double kTolerance = 1e-10;
  static constexpr double kCertifiedRelative = 1e-5;

 private:
  static constexpr int kMaxIterations = 8;

  // rho = v^T (sign A) v and |(sign A) v - rho v|^2 for a unit v (squared: the loop compares
  // it with tol^2, and only the rare fallback needs the root).
  static double rayleigh(const SmallMatrix& a, double sign, const SmallVector& v, int mr,
                         double& residual2) {
    return withTaskSize(mr, [&](auto size) {
      constexpr int M = decltype(size)::value;
      const int m = M ? M : mr;
      const double* ad = a.data();
      const double* vd = v.data();
      std::array<double, 6> av{};
      for (int k = 0; k < m; ++k)
        for (int i = 0; i < m; ++i) av[static_cast<std::size_t>(i)] += ad[k * m + i] * vd[k];
      double rho = 0.0;
      for (int i = 0; i < m; ++i) {
        av[static_cast<std::size_t>(i)] *= sign;
        rho += vd[i] * av[static_cast<std::size_t>(i)];
      }
      double r2 = 0.0;
      for (int i = 0; i < m; ++i) {
        const double d = av[static_cast<std::size_t>(i)] - rho * vd[i];
        r2 += d * d;
      }
      residual2 = r2;
      return rho;
    });
  }

  // The smallest eigenvalue of sign * A, refined from v, to within tol; false when the warm
  // start cannot be certified. `correction` carries how far the warm Rayleigh quotient was off
  // at the previous call, which along a smooth motion predicts how far it is off now.
  static bool smallest(const SmallMatrix& a, double sign, int m, double tol, SmallVector& v,
                       double& value, double& correction, int& its) {
    double res2 = 0.0;
    double rho = rayleigh(a, sign, v, m, res2);
    const double rho0 = rho;
    // The warm Rayleigh quotient is close to the eigenvalue (its error is quadratic in the
    // angle), while the residual is not: far eigenvalues amplify a tiny angle. So shift just
    // below rho, where the iteration converges at once, widening the shift until the factor
    // exists; the residual bound, which always holds for some eigenvalue, is the last resort.
    SmallCholesky shifted;
    const double certified = kCertifiedRelative * std::abs(rho) + tol;
    double mu = rho - std::max(certified, 2.0 * correction + tol);
    if (!shifted.compute(a, -mu, sign)) {
      mu = rho - 1e-2 * std::abs(rho) - tol;
      if (!shifted.compute(a, -mu, sign)) {
        mu = rho - std::sqrt(res2) - tol;
        if (sign > 0.0) mu = std::max(mu, -tol);  // A is semi-definite: nothing lies below 0
        if (!shifted.compute(a, -mu, sign)) return false;  // an eigenvalue below: not the one
      }
    }
    SmallVector w(m);
    for (int k = 0; res2 > tol * tol; ++k) {
      if (k >= kMaxIterations) return false;
      ++its;
      shifted.solve(v, w);
      const double nw = w.norm();
      if (!(nw > 0.0) || !std::isfinite(nw)) return false;
      v = w * (1.0 / nw);
      rho = rayleigh(a, sign, v, m, res2);
    }
    // The smallest eigenvalue lies in (mu, rho]; narrow the certificate when it is too wide.
    const double width = kCertifiedRelative * std::abs(rho) + tol;
    if (rho - mu > width && !shifted.compute(a, -(rho - width), sign)) return false;
    value = rho;
    correction = std::abs(rho0 - rho);
    return true;
  }

  // Along a smooth motion each eigenvector moves on a smooth path: its linear extrapolation
  // from the last two steps starts some 30 times closer than the last one alone (measured
  // along the benchmark's jog), which is what lets the tighter shift converge in one solve.
  // Not across a jump (a reversal, a reset): then the last vector is the better guess.
  static void extrapolate(SmallVector& v, SmallVector& previous) {
    const double c = previous.size() == v.size() ? previous.dot(v) : 0.0;
    if (c > 0.99) {
      const SmallVector next = 2.0 * v - previous;
      previous = v;
      v = next * (1.0 / next.norm());
    } else {
      previous = v;
    }
  }

  bool iterate(const SmallMatrix& a, int m) {
    int its = 0;
    extrapolate(vmax_, previousMax_);
    extrapolate(vmin_, previousMin_);
    double negMax = 0.0, lmin = 0.0;
    // lambda_max first: it scales the tolerance. Its warm value is good to far better than
    // 1 % after the first step, so the tolerance taken from it is as good as the final one.
    const double tol = kTolerance * std::max(lmax_, 1e-300);
    if (!smallest(a, -1.0, m, tol, vmax_, negMax, correctionMax_, its)) return false;
    if (std::abs(-negMax - lmax_) > 0.01 * lmax_) return false;
    if (!smallest(a, 1.0, m, tol, vmin_, lmin, correctionMin_, its)) return false;
    lmax_ = -negMax;
    lmin_ = std::max(lmin, 0.0);
    iterations_ = its;
    return true;
  }

  void full(const SmallMatrix& a, int m) {
    SmallMatrix d = a, v;
    v.setIdentity(m, m);
    jacobiEigen(d, v, m, 30);
    int imin = 0, imax = 0;
    for (int i = 1; i < m; ++i) {
      if (d(i, i) < d(imin, imin)) imin = i;
      if (d(i, i) > d(imax, imax)) imax = i;
    }
    lmin_ = std::max(d(imin, imin), 0.0);
    lmax_ = std::max(d(imax, imax), 0.0);
    vmin_ = v.col(imin);
    vmax_ = v.col(imax);
    previousMin_ = vmin_;
    previousMax_ = vmax_;
    correctionMin_ = correctionMax_ = 0.0;
    warm_ = true;
    iterations_ = -1;
  }

  SmallVector vmin_, vmax_;
  SmallVector previousMin_, previousMax_;  // the vectors of the step before, for extrapolate()
  double lmin_ = 0.0, lmax_ = 0.0;
  double correctionMin_ = 0.0, correctionMax_ = 0.0;
  bool warm_ = false;
  int iterations_ = -1;
};

}  // namespace detail
}  // namespace vgt
