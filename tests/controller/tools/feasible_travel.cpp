// vgt-feasible-travel: how far {P} can go along a straight line from the start while every real
// joint stays inside its limits, computed independently of the controller (docs/paper-run.md).
//
// Position-level method, not a rate loop: for each distance d along the line, find the
// configuration on the task manifold (position p0 + d u, x_P along its start direction, the
// rotation about x_P free, i.e. SERS's five controlled components) that maximizes the smallest
// normalized limit margin, by Gauss-Newton projection onto the manifold and a line-searched
// ascent of a soft minimum of the margins inside it. Continuation in d (steps of --step), then
// bisection at the first infeasible d. The feasible travel is the last d whose best margin is
// >= 0.
//
//   vgt-feasible-travel [--config sers-8dof] [--model paper|exact] [--dir 0,0,1] [--step 0.1]
#include "vgt/config.hpp"

#include <Eigen/SVD>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>

using namespace vgt;

namespace {

struct Problem {
  const Manipulator* m;
  const VirtualChain* chain;
  Eigen::Vector3d p0, x0, dir;
};

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

// Residual (position, x_P direction) and its Jacobian.
void residual(const Problem& pr, const JointVector& phi, double d, Eigen::VectorXd& r,
              Eigen::MatrixXd& jr) {
  Pose pose;
  Jacobian j;
  pr.chain->evaluate(phi, pose, j);
  const Eigen::Vector3d xp = pose.linear().col(0);
  r.resize(6);
  r.head<3>() = pose.translation() - (pr.p0 + d * pr.dir);
  r.tail<3>() = xp - pr.x0;
  jr.resize(6, phi.size());
  jr.topRows(3) = j.topRows(3);
  jr.bottomRows(3) = -skew(xp) * j.bottomRows(3);
}

bool project(const Problem& pr, JointVector& phi, double d) {
  Eigen::VectorXd r;
  Eigen::MatrixXd jr;
  for (int it = 0; it < 50; ++it) {
    residual(pr, phi, d, r, jr);
    if (r.norm() < 1e-11) return true;
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(jr, Eigen::ComputeThinU | Eigen::ComputeThinV);
    svd.setThreshold(1e-9);
    const Eigen::VectorXd step = svd.solve(r);
    phi -= JointVector(step);
  }
  residual(pr, phi, d, r, jr);
  return r.norm() < 1e-9;
}

// Smallest margin of any real joint to its limits, as a fraction of its range; -inf when a
// module cannot be assembled. `grad` (if given) receives the gradient on Phi of a soft minimum.
double margin(const Problem& pr, const JointVector& phi, JointVector* grad, int* which = nullptr,
              bool* atMax = nullptr, double tau = 0.004, double* soft = nullptr) {
  JointVector real;
  ModuleJacobian mj;
  if (pr.m->virtualToReal(phi, real, &mj) != KinematicsStatus::Ok) return -1e300;
  const int n = pr.m->realDof();
  double hard = 1e300;
  double sum = 0.0;
  JointVector gl = JointVector::Zero(n);
  for (int i = 0; i < n; ++i) {
    const double range = pr.m->realMax()[i] - pr.m->realMin()[i];
    const double lo = (real[i] - pr.m->realMin()[i]) / range,
                 hi = (pr.m->realMax()[i] - real[i]) / range;
    if (lo < hard) {
      hard = lo;
      if (which) *which = i;
      if (atMax) *atMax = false;
    }
    if (hi < hard) {
      hard = hi;
      if (which) *which = i;
      if (atMax) *atMax = true;
    }
  }
  for (int i = 0; i < n; ++i) {
    const double range = pr.m->realMax()[i] - pr.m->realMin()[i];
    const double lo = (real[i] - pr.m->realMin()[i]) / range,
                 hi = (pr.m->realMax()[i] - real[i]) / range;
    const double wl = std::exp(-(lo - hard) / tau), wh = std::exp(-(hi - hard) / tau);
    sum += wl + wh;
    gl[i] = (wl - wh) / range;
  }
  if (soft) *soft = hard - tau * std::log(sum);  // -tau log sum exp(-m/tau)
  if (grad) {
    gl /= sum;
    mj.applyTransposed(gl, *grad);
  }
  return hard;
}

// Best margin on the manifold at distance d, starting from phi (updated): ascent of the soft
// minimum -tau log sum exp(-m_i / tau) of the margins inside the manifold, with a line search
// on the soft minimum itself (smooth, so it does not stall where two margins are equal), for
// decreasing tau so that the result approaches the maximum of the hard minimum.
double bestMargin(const Problem& pr, JointVector& phi, double d) {
  if (!project(pr, phi, d)) return -1e300;
  for (double tau : {0.03, 0.01, 0.003, 0.001, 0.0003}) {
    double cur = 0.0;
    margin(pr, phi, nullptr, nullptr, nullptr, tau, &cur);
    double eta = 0.02;
    for (int it = 0; it < 200 && eta > 1e-10; ++it) {
      JointVector g(phi.size());
      margin(pr, phi, &g, nullptr, nullptr, tau);
      Eigen::VectorXd r;
      Eigen::MatrixXd jr;
      residual(pr, phi, d, r, jr);
      Eigen::JacobiSVD<Eigen::MatrixXd> svd(jr, Eigen::ComputeFullV);
      svd.setThreshold(1e-9);
      const int rank = static_cast<int>(svd.rank());
      const Eigen::MatrixXd nv = svd.matrixV().rightCols(phi.size() - rank);
      Eigen::VectorXd h = nv * (nv.transpose() * Eigen::VectorXd(g));
      if (h.norm() < 1e-14) break;
      h /= h.norm();
      JointVector trial = phi + eta * JointVector(h);
      double m = -1e300;
      if (project(pr, trial, d) && margin(pr, trial, nullptr, nullptr, nullptr, tau, &m) > -1e299 &&
          m > cur + 1e-14) {
        phi = trial;
        cur = m;
        eta *= 1.5;
      } else {
        eta *= 0.5;
      }
    }
  }
  return margin(pr, phi, nullptr);
}

}  // namespace

int main(int argc, char** argv) {
  std::string config = "sers-8dof", model = "paper";
  Eigen::Vector3d dir(0, 0, 1);
  double step = 0.1;
  for (int a = 1; a + 1 < argc; a += 2) {
    const std::string o = argv[a], v = argv[a + 1];
    if (o == "--config")
      config = v;
    else if (o == "--model")
      model = v;
    else if (o == "--step")
      step = std::stod(v);
    else if (o == "--dir") {
      std::stringstream ss(v);
      char c;
      ss >> dir.x() >> c >> dir.y() >> c >> dir.z();
    } else {
      std::cerr << "vgt-feasible-travel: unknown option " << o << "\n";
      return 2;
    }
  }
  const auto m = loadManipulator(config);
  Problem pr;
  pr.m = m.get();
  pr.chain = &m->chain(model == "exact" ? VirtualModel::Exact : VirtualModel::Paper);
  pr.dir = dir.normalized();
  JointVector phi;
  if (!m->startReal || m->realToVirtual(*m->startReal, phi) != KinematicsStatus::Ok) {
    std::cerr << "vgt-feasible-travel: no start configuration\n";
    return 1;
  }
  const Pose start = pr.chain->forward(phi);
  pr.p0 = start.translation();
  pr.x0 = start.linear().col(0);
  double d = 0.0, lastFeasible = 0.0;
  JointVector lastPhi = phi;
  while (d < 500.0) {
    const double next = d + step;
    JointVector trial = lastPhi;
    const double mg = bestMargin(pr, trial, next);
    if (mg >= 0.0) {
      d = next;
      lastFeasible = d;
      lastPhi = trial;
      continue;
    }
    // Bisection between the last feasible d and the first infeasible one.
    double lo = d, hi = next;
    for (int k = 0; k < 14; ++k) {
      const double mid = 0.5 * (lo + hi);
      JointVector t = lastPhi;
      if (bestMargin(pr, t, mid) >= 0.0) {
        lo = mid;
        lastPhi = t;
      } else {
        hi = mid;
      }
    }
    lastFeasible = lo;
    break;
  }
  int which = -1;
  bool atMax = false;
  const double mg = margin(pr, lastPhi, nullptr, &which, &atMax);
  JointVector real;
  m->virtualToReal(lastPhi, real);
  std::printf(
      "{\"config\": \"%s\", \"model\": \"%s\", \"feasible_travel\": %.4f, \"margin\": %.3g, "
      "\"tightest\": \"%s %s\", \"real\": [",
      config.c_str(), model.c_str(), lastFeasible, mg,
      which >= 0 ? m->realNames()[static_cast<std::size_t>(which)].c_str() : "",
      atMax ? "max" : "min");
  for (int i = 0; i < real.size(); ++i)
    std::printf("%s%.4f", i ? ", " : "", m->realIsAngle(i) ? radToDeg(real[i]) : real[i]);
  std::printf("]}\n");
  return 0;
}
