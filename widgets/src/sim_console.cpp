#include "vgt/widgets/sim_console.hpp"

#include <Eigen/SVD>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>

namespace vgt::gui {

const char* toString(ConsoleMode m) {
  switch (m) {
    case ConsoleMode::Disabled: return "Disabled";
    case ConsoleMode::Enabled: return "Enabled";
    case ConsoleMode::Jogging: return "Jogging";
    case ConsoleMode::Moving: return "Moving";
    case ConsoleMode::Playing: return "Playing";
    case ConsoleMode::Fault: return "Fault";
  }
  return "?";
}

const char* toString(Severity s) {
  switch (s) {
    case Severity::Info: return "info";
    case Severity::Warning: return "warning";
    case Severity::Fault: return "fault";
  }
  return "?";
}

const char* toString(LimitMode m) {
  switch (m) {
    case LimitMode::Stop: return "stop";
    case LimitMode::Scale: return "scale";
    case LimitMode::Sns: return "sns";
  }
  return "?";
}

const char* toString(NullSpaceObjective o) {
  switch (o) {
    case NullSpaceObjective::None: return "none";
    case NullSpaceObjective::Ones: return "ones";
    case NullSpaceObjective::Limits: return "limits";
    case NullSpaceObjective::Manipulability: return "manip";
    case NullSpaceObjective::Obstacles: return "obstacles";
  }
  return "?";
}

namespace {

using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;

// Rotation error as a rotation vector (axis * angle) taking `from` to `to`, both in {B}.
Eigen::Vector3d rotationError(const Eigen::Matrix3d& to, const Eigen::Matrix3d& from) {
  const Eigen::AngleAxisd aa(to * from.transpose());
  return aa.axis() * aa.angle();
}

}  // namespace

// Range of each virtual joint allowed by the real limits with the other joints held,
// element by element (module IK is local to its element).
void allowedVirtualRanges(const Manipulator& manipulator, const JointVector& phi, JointVector& phiMin, JointVector& phiMax) {
  const Manipulator* m = &manipulator;
  const int n = m->virtualDof();
  phiMin.resize(n);
  phiMax.resize(n);
  for (std::size_t e = 0; e < m->elements().size(); ++e) {
    const auto& el = *m->elements()[e];
    const ElementSlice& sl = m->slice(static_cast<int>(e));
    std::array<double, 16> q{}, r{};
    if (el.virtualCount() > 16 || el.realCount() > 16) continue;
    auto ok = [&](int k, double value) {
      for (int i = 0; i < el.virtualCount(); ++i) q[static_cast<std::size_t>(i)] = phi[sl.virtualOffset + i];
      q[static_cast<std::size_t>(k)] = value;
      if (el.inverseKinematics(q.data(), r.data(), nullptr) != KinematicsStatus::Ok) return false;
      for (int i = 0; i < el.realCount(); ++i) {
        const JointLimits l = el.realLimits(i);
        if (r[static_cast<std::size_t>(i)] < l.min - 1e-9 || r[static_cast<std::size_t>(i)] > l.max + 1e-9) return false;
      }
      return true;
    };
    for (int k = 0; k < el.virtualCount(); ++k) {
      const double x0 = phi[sl.virtualOffset + k];
      const double span = el.virtualIsAngle(k) ? 2.0 * std::numbers::pi : 200.0;
      for (int dir = -1; dir <= 1; dir += 2) {
        double good = x0, bad = x0 + dir * span;
        if (ok(k, x0)) {
          double step = span / 512.0;
          double x = x0;
          bool found = false;
          while (std::abs(x - x0) < span) {
            x += dir * step;
            if (!ok(k, x)) {
              bad = x;
              found = true;
              break;
            }
            good = x;
            step *= 1.5;
          }
          if (found)
            for (int it = 0; it < 30; ++it) {
              const double mid = 0.5 * (good + bad);
              (ok(k, mid) ? good : bad) = mid;
            }
        }
        (dir < 0 ? phiMin : phiMax)[sl.virtualOffset + k] = good;
      }
    }
  }
}


struct SimConsole::Loop {
  enum class Motion { None, JogCart, JogVirtual, JogReal, StepCart, StepReal, MoveJoint };

  const Manipulator* m = nullptr;
  Options opt;
  ConsoleState s;  // the state being built, published every cycle

  JointVector phi, cmd, meas;
  Motion motion = Motion::None;
  Twist cartRate = Twist::Zero();  // unitless, in {F}
  int joint = -1;
  double jointRate = 0.0;
  double holdTime = -1.0;  // time of the last refresh of the hold-to-run command
  Pose reference = Pose::Identity();  // drift correction / step target, {P} in {B}
  double realTarget = 0.0;
  MotionTarget moveTarget;
  std::vector<ProgramStep> program;
  int programIndex = -1;
  bool singleStep = false;
  double dwellUntil = -1.0;
  bool enabled = false;
  std::uint64_t nextEventId = 1;
  std::uint64_t cycles = 0;
  std::deque<double> periods;  // recent loop periods for the statistics

  void event(Severity sev, std::string text) {
    ConsoleEvent e;
    e.id = nextEventId++;
    e.time = s.time;
    e.severity = sev;
    e.text = std::move(text);
    e.acknowledged = sev != Severity::Fault;
    s.events.push_back(std::move(e));
    if (s.events.size() > 200) s.events.erase(s.events.begin());
  }

  bool canMove(const char* what) {
    if (s.mode == ConsoleMode::Fault) {
      if (motion == Motion::None && holdTime < 0) event(Severity::Warning, std::string(what) + " refused: fault latched, reset first");
      holdTime = s.time;  // remember the refusal so it is reported once per press
      return false;
    }
    if (!enabled) {
      if (holdTime < 0) event(Severity::Warning, std::string(what) + " refused: the console is disabled");
      holdTime = s.time;
      return false;
    }
    return true;
  }

  void stopMotion(const std::string& reason) {
    motion = Motion::None;
    holdTime = -1.0;
    cartRate.setZero();
    if (s.mode != ConsoleMode::Fault) s.mode = enabled ? ConsoleMode::Enabled : ConsoleMode::Disabled;
    if (!reason.empty()) s.stopReason = reason;
    program.clear();
    programIndex = -1;
  }

  Pose frameInBase(const Pose& tool) const {
    switch (s.frame.kind) {
      case JogFrame::Kind::Base: return Pose::Identity();
      case JogFrame::Kind::Tool: return tool;
      case JogFrame::Kind::User: return s.frame.userInBase;
    }
    return Pose::Identity();
  }

  // Controlled rows of the Jacobian in {P}.
  Mat taskJacobian(const JointVector& q, Pose& pose) const {
    Jacobian j;
    m->chain(opt.model).evaluate(q, pose, j);
    rotateJacobian(pose.linear().transpose(), j);
    const TaskSelection task = m->task();
    Mat out(task.count(), j.cols());
    int r = 0;
    for (int i = 0; i < 6; ++i)
      if (task.controls(static_cast<TaskComponent>(i))) out.row(r++) = j.row(i);
    return out;
  }

  Vec selectTask(const Twist& t) const {
    const TaskSelection task = m->task();
    Vec out(task.count());
    int r = 0;
    for (int i = 0; i < 6; ++i)
      if (task.controls(static_cast<TaskComponent>(i))) out[r++] = t[i];
    return out;
  }

  // Damped pseudoinverse; the damping rises only when sigma_min falls below eps.
  Mat pinv(const Mat& j, double* sigmaMin, double* cond) const {
    Eigen::JacobiSVD<Mat> svd(j, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Vec sv = svd.singularValues();
    const double smin = sv.size() ? sv[sv.size() - 1] : 0.0;
    if (sigmaMin) *sigmaMin = smin;
    if (cond) *cond = smin > 1e-12 ? sv[0] / smin : 1e12;
    const double eps = 0.05, lmax = 0.05;
    const double l2 = (opt.damping && smin < eps) ? (1.0 - (smin / eps) * (smin / eps)) * lmax * lmax : 0.0;
    Vec inv(sv.size());
    for (int i = 0; i < sv.size(); ++i) inv[i] = sv[i] / (sv[i] * sv[i] + l2 + (l2 == 0.0 && sv[i] < 1e-12 ? 1e-12 : 0.0));
    return svd.matrixV() * inv.asDiagonal() * svd.matrixU().transpose();
  }

  double manipulability(const JointVector& q) const {
    Pose p;
    const Mat j = taskJacobian(q, p);
    return std::sqrt(std::max(0.0, (j * j.transpose()).determinant()));
  }

  Vec nullSpaceVector(const JointVector& q) const {
    const int n = m->virtualDof();
    Vec z = Vec::Zero(n);
    const double k = s.nullSpaceGain;
    switch (s.nullSpace) {
      case NullSpaceObjective::None:
      case NullSpaceObjective::Obstacles: break;  // obstacles: left to the controller (issue 3)
      case NullSpaceObjective::Ones: z.setConstant(k); break;
      case NullSpaceObjective::Limits: {
        JointVector real;
        ModuleJacobian dl;
        if (m->virtualToReal(q, real, &dl) != KinematicsStatus::Ok) break;
        JointVector g(m->realDof()), gp(n);
        for (int i = 0; i < m->realDof(); ++i) {
          const double mid = 0.5 * (m->realMin()[i] + m->realMax()[i]);
          const double range = std::max(1e-9, m->realMax()[i] - m->realMin()[i]);
          g[i] = (mid - real[i]) / (range * range);  // gradient of -sum((L-mid)/range)^2 / 2
        }
        dl.applyTransposed(g, gp);
        z = k * gp;
        break;
      }
      case NullSpaceObjective::Manipulability: {
        const double m0 = manipulability(q);
        for (int i = 0; i < n; ++i) {
          JointVector qi = q;
          qi[i] += 1e-6;
          z[i] = k * (manipulability(qi) - m0) / 1e-6;
        }
        break;
      }
    }
    return z;
  }

  bool withinLimits(const JointVector& q, JointVector& real, std::string* which) const {
    if (m->virtualToReal(q, real) != KinematicsStatus::Ok) {
      if (which) *which = "module IK has no solution";
      return false;
    }
    for (int i = 0; i < m->realDof(); ++i) {
      if (real[i] < m->realMin()[i] - 1e-12) {
        if (which) *which = m->realNames()[static_cast<std::size_t>(i)] + " min";
        return false;
      }
      if (real[i] > m->realMax()[i] + 1e-12) {
        if (which) *which = m->realNames()[static_cast<std::size_t>(i)] + " max";
        return false;
      }
    }
    return true;
  }

  // Scale mode: slow down within this fraction of the range from a limit.
  double marginScale(const JointVector& real, const JointVector& dReal) const {
    double scale = 1.0;
    for (int i = 0; i < m->realDof(); ++i) {
      const double range = m->realMax()[i] - m->realMin()[i];
      const double margin = 0.05 * range;
      const double dist = dReal[i] > 0 ? m->realMax()[i] - real[i] : real[i] - m->realMin()[i];
      if (std::abs(dReal[i]) > 1e-12 && dist < margin) scale = std::min(scale, std::max(0.05, dist / margin));
    }
    return scale;
  }

  // Apply a virtual-joint step under the limit mode; returns false if the motion stopped.
  bool applyStep(const Vec& dphi) {
    const int n = m->virtualDof();
    JointVector next = phi;
    for (int i = 0; i < n; ++i) next[i] += dphi[i];
    JointVector real;
    std::string which;
    if (withinLimits(next, real, &which)) {
      if (s.limitMode != LimitMode::Stop) {
        JointVector dReal = real - cmd;
        const double sc = marginScale(cmd, dReal);
        if (sc < 1.0) {
          for (int i = 0; i < n; ++i) next[i] = phi[i] + sc * dphi[i];
          if (!withinLimits(next, real, &which)) return limitReached(which);
        }
      }
      phi = next;
      cmd = real;
      return true;
    }
    if (s.limitMode == LimitMode::Stop) return limitReached(which);
    // Scale / SNS: take the largest fraction of the step that stays inside (bisection).
    double lo = 0.0, hi = 1.0;
    for (int it = 0; it < 30; ++it) {
      const double mid = 0.5 * (lo + hi);
      for (int i = 0; i < n; ++i) next[i] = phi[i] + mid * dphi[i];
      (withinLimits(next, real, nullptr) ? lo : hi) = mid;
    }
    if (lo < 1e-3) return limitReached(which);
    for (int i = 0; i < n; ++i) next[i] = phi[i] + lo * dphi[i];
    withinLimits(next, real, nullptr);
    phi = next;
    cmd = real;
    return true;
  }

  bool limitReached(const std::string& which) {
    event(Severity::Warning, "limit reached: " + which + " (" + toString(s.limitMode) + ")");
    stopMotion(which);
    return false;
  }

  Vec cartesianStep(const Twist& twistBase, double dt) {
    Pose pose;
    const Mat j = taskJacobian(phi, pose);
    double smin = 0, cond = 0;
    const Mat jp = pinv(j, &smin, &cond);
    Twist inP;
    inP.head<3>() = pose.linear().transpose() * twistBase.head<3>();
    inP.tail<3>() = pose.linear().transpose() * twistBase.tail<3>();
    for (int i = 0; i < 6; ++i)
      s.unfollowed[i] = m->task().controls(static_cast<TaskComponent>(i)) ? 0.0 : inP[i];
    Vec dphi = jp * selectTask(inP);
    const Vec z = nullSpaceVector(phi);
    if (z.squaredNorm() > 0) dphi += z - jp * (j * z);
    return dphi * dt;
  }

  void cycleMotion(double dt) {
    const int n = m->virtualDof();
    const double ovr = s.speedOverride;
    const bool hold = motion != Motion::None;
    if (hold && holdTime >= 0 && s.time - holdTime > kDeadmanTimeout) {
      event(Severity::Info, "deadman released: motion stopped");
      stopMotion("deadman released");
      return;
    }
    switch (motion) {
      case Motion::None: {
        // Null-space self-motion runs only while a task motion runs, never on its own.
        s.unfollowed.setZero();
        return;
      }
      case Motion::JogCart:
      case Motion::StepCart: {
        const Pose tool = m->chain(opt.model).forward(phi);
        Twist tw = Twist::Zero();
        if (motion == Motion::JogCart) {
          const Pose f = frameInBase(tool);
          Twist rate;
          rate.head<3>() = cartRate.head<3>() * opt.maxLinear * ovr;
          rate.tail<3>() = cartRate.tail<3>() * opt.maxAngular * ovr;
          tw.head<3>() = f.linear() * rate.head<3>();
          tw.tail<3>() = f.linear() * rate.tail<3>();
          // Integrate the reference so the axes not jogged are held (drift correction).
          reference.translation() += tw.head<3>() * dt;
          const double ang = tw.tail<3>().norm() * dt;
          if (ang > 0) reference.linear() = Eigen::AngleAxisd(ang, tw.tail<3>().normalized()).toRotationMatrix() * reference.linear();
          if (opt.driftCorrection) {
            const double kp = 5.0;
            tw.head<3>() += kp * (reference.translation() - tool.translation());
            tw.tail<3>() += kp * rotationError(reference.linear(), tool.linear());
          }
        } else {
          const Eigen::Vector3d ep = reference.translation() - tool.translation();
          const Eigen::Vector3d er = rotationError(reference.linear(), tool.linear());
          if (ep.norm() < 1e-3 && er.norm() < 1e-5) {
            event(Severity::Info, "step done");
            stopMotion("");
            return;
          }
          const double vmax = opt.maxLinear * ovr, wmax = opt.maxAngular * ovr, kp = 4.0;
          Eigen::Vector3d v = kp * ep, w = kp * er;
          if (v.norm() > vmax) v *= vmax / v.norm();
          if (w.norm() > wmax) w *= wmax / w.norm();
          tw.head<3>() = v;
          tw.tail<3>() = w;
        }
        applyStep(cartesianStep(tw, dt));
        return;
      }
      case Motion::JogVirtual: {
        Vec d = Vec::Zero(n);
        d[joint] = jointRate * (m->virtualIsAngle(joint) ? opt.maxJointAngular : opt.maxJointLinear) * ovr * dt;
        applyStep(d);
        return;
      }
      case Motion::JogReal:
      case Motion::StepReal: {
        double rate = jointRate * (m->realIsAngle(joint) ? opt.maxJointAngular : opt.maxJointLinear) * ovr;
        if (motion == Motion::StepReal) {
          const double err = realTarget - cmd[joint];
          if (std::abs(err) < 1e-5) {
            event(Severity::Info, "step done");
            stopMotion("");
            return;
          }
          const double vmax = (m->realIsAngle(joint) ? opt.maxJointAngular : opt.maxJointLinear) * ovr;
          rate = std::clamp(4.0 * err, -vmax, vmax);
        }
        // Move one real joint and hold the other real joints of its element: invert that
        // element's block of dL/dPhi.
        ModuleJacobian dl;
        JointVector real;
        if (m->virtualToReal(phi, real, &dl) != KinematicsStatus::Ok) return;
        for (std::size_t e = 0; e < m->elements().size(); ++e) {
          const auto& el = *m->elements()[e];
          const ElementSlice& sl = m->slice(static_cast<int>(e));
          if (joint < sl.realOffset || joint >= sl.realOffset + el.realCount()) continue;
          Mat b(el.realCount(), el.virtualCount());
          for (int i = 0; i < el.realCount(); ++i)
            for (int k = 0; k < el.virtualCount(); ++k) b(i, k) = dl.at(sl.realOffset + i, sl.virtualOffset + k);
          Vec dL = Vec::Zero(el.realCount());
          dL[joint - sl.realOffset] = rate * dt;
          const Vec dp = b.completeOrthogonalDecomposition().solve(dL);
          Vec d = Vec::Zero(n);
          d.segment(sl.virtualOffset, el.virtualCount()) = dp;
          applyStep(d);
          return;
        }
        return;
      }
      case Motion::MoveJoint: {
        if (dwellUntil >= 0) {
          if (s.time < dwellUntil) return;
          dwellUntil = -1.0;
          advanceProgram();
          return;
        }
        Vec diff(n);
        double worst = 0.0;  // time needed by the slowest joint at full speed
        for (int i = 0; i < n; ++i) {
          diff[i] = moveTarget.phi[i] - phi[i];
          const double vmax = m->virtualIsAngle(i) ? opt.maxJointAngular : opt.maxJointLinear;
          worst = std::max(worst, std::abs(diff[i]) / vmax);
        }
        if (diff.cwiseAbs().maxCoeff() < 1e-6) {
          arrived();
          return;
        }
        const double speed = std::clamp(moveTarget.speed, 0.01, 1.0) * ovr;
        // Straight line in joint space, the slowest joint at full speed; the last cycle lands
        // exactly on the target.
        applyStep(diff * std::min(1.0, speed * dt / std::max(worst, 1e-12)));
        return;
      }
    }
  }

  void arrived() {
    if (programIndex < 0) {
      event(Severity::Info, "target reached");
      stopMotion("target reached");
      return;
    }
    const double dwell = program[static_cast<std::size_t>(programIndex)].dwell;
    event(Severity::Info, "waypoint " + std::to_string(programIndex + 1) + " reached");
    if (singleStep) {
      stopMotion("step done");
      return;
    }
    dwellUntil = s.time + dwell;
  }

  void advanceProgram() {
    ++programIndex;
    if (programIndex >= static_cast<int>(program.size())) {
      event(Severity::Info, "program finished");
      stopMotion("program finished");
      return;
    }
    moveTarget = program[static_cast<std::size_t>(programIndex)].target;
    s.programIndex = programIndex;
  }

  void allowedRanges() { allowedVirtualRanges(*m, phi, s.phiMin, s.phiMax); }

  void publishKinematics() {
    const Pose exact = m->chain(VirtualModel::Exact).forward(phi);
    const Pose paper = m->chain(VirtualModel::Paper).forward(phi);
    s.toolInBase = exact;
    s.paperDiscrepancy = (exact.translation() - paper.translation()).norm();
    s.frameInBase = frameInBase(exact);
    Pose p;
    const Mat j = taskJacobian(phi, p);
    pinv(j, &s.sigmaMin, &s.conditionNumber);
    s.phi = phi;
    s.realCommanded = cmd;
    s.realMeasured = meas;
  }
};

SimConsole::SimConsole(std::shared_ptr<const Manipulator> manipulator, Options options)
    : manip_(std::move(manipulator)), options_(options), loop_(std::make_unique<Loop>()) {
  Loop& l = *loop_;
  l.m = manip_.get();
  l.opt = options_;
  l.s.manipulator = manip_->name();
  l.s.backend = "sim";
  l.s.backendState = "ready";
  l.s.backendMessage = "kinematic simulation (no runtime)";
  l.s.realMin = manip_->realMin();
  l.s.realMax = manip_->realMax();
  l.s.taskMask = manip_->task().mask;
  l.s.loop.nominalPeriod = options_.period;
  JointVector start = manip_->startReal ? *manip_->startReal : JointVector();
  std::string err;
  if (!manip_->startReal || !setStartReal(start, &err)) {
    l.phi = manip_->neutralVirtual();
    manip_->virtualToReal(l.phi, l.cmd);
    l.meas = l.cmd;
  }
  l.event(Severity::Info, "sim backend connected: " + manip_->name());
  l.publishKinematics();
  l.allowedRanges();
  published_ = l.s;
}

SimConsole::~SimConsole() { stop(); }

bool SimConsole::setStartReal(const JointVector& real, std::string* error) {
  Loop& l = *loop_;
  JointVector phi;
  if (real.size() != manip_->realDof() || manip_->realToVirtual(real, phi) != KinematicsStatus::Ok) {
    if (error) *error = "the start lengths cannot be assembled";
    return false;
  }
  l.phi = phi;
  manip_->virtualToReal(l.phi, l.cmd);
  l.meas = real;  // the first command equals the measured position: never command a jump
  l.publishKinematics();
  l.allowedRanges();
  std::lock_guard lock(snapshotMutex_);
  published_ = l.s;
  return true;
}

void SimConsole::post(std::function<void(Loop&)> command) {
  std::lock_guard lock(commandMutex_);
  commands_.push_back(std::move(command));
}

void SimConsole::cycle() {
  Loop& l = *loop_;
  std::vector<std::function<void(Loop&)>> pending;
  {
    std::lock_guard lock(commandMutex_);
    pending.swap(commands_);
  }
  for (auto& c : pending) c(l);
  const double dt = options_.period;
  l.s.time += dt;
  l.cycleMotion(dt);
  // The servo: first-order lag with encoder quantization.
  const double a = dt / (options_.servoLag + dt);
  for (int i = 0; i < manip_->realDof(); ++i) {
    const double v = l.meas[i] + a * (l.cmd[i] - l.meas[i]);
    l.meas[i] = options_.quantum > 0 ? std::round(v / options_.quantum) * options_.quantum : v;
  }
  l.publishKinematics();
  if (l.cycles % 25 == 0) l.allowedRanges();
  ++l.cycles;
  l.s.loop.cycles = l.cycles;
  l.s.programIndex = l.programIndex;
  ++l.s.sequence;
  std::lock_guard lock(snapshotMutex_);
  published_ = l.s;
}

void SimConsole::advance(double seconds) {
  const int n = static_cast<int>(std::lround(seconds / options_.period));
  for (int i = 0; i < n; ++i) {
    cycle();
    Loop& l = *loop_;
    l.s.loop.p50 = l.s.loop.p99 = l.s.loop.max = options_.period;  // virtual time is exact
  }
}

void SimConsole::run() {
  using clock = std::chrono::steady_clock;
  const auto period = std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(options_.period));
  auto next = clock::now() + period;
  auto last = clock::now();
  while (running_.load(std::memory_order_relaxed)) {
    std::this_thread::sleep_until(next);
    const auto now = clock::now();
    Loop& l = *loop_;
    const double measured = std::chrono::duration<double>(now - last).count();
    last = now;
    l.periods.push_back(measured);
    if (l.periods.size() > 1000) l.periods.pop_front();
    if (measured > 1.5 * options_.period) ++l.s.loop.overruns;
    if (l.cycles % 50 == 0 && !l.periods.empty()) {
      std::vector<double> v(l.periods.begin(), l.periods.end());
      std::sort(v.begin(), v.end());
      l.s.loop.p50 = v[v.size() / 2];
      l.s.loop.p99 = v[std::min(v.size() - 1, v.size() * 99 / 100)];
      l.s.loop.max = v.back();
    }
    cycle();
    next += period;
    if (clock::now() > next + 10 * period) next = clock::now() + period;  // never spiral
  }
}

void SimConsole::start() {
  if (thread_.joinable()) return;
  running_ = true;
  thread_ = std::thread([this] { run(); });
}

void SimConsole::stop() {
  running_ = false;
  if (thread_.joinable()) thread_.join();
}

bool SimConsole::snapshot(ConsoleState& out) {
  std::unique_lock lock(snapshotMutex_, std::try_to_lock);
  if (!lock.owns_lock()) return false;
  out = published_;
  return true;
}

void SimConsole::enable(bool on) {
  post([on](Loop& l) {
    if (on && l.s.mode == ConsoleMode::Fault) {
      l.event(Severity::Warning, "enable refused: fault latched, acknowledge and reset first");
      return;
    }
    if (l.enabled == on) return;
    l.enabled = on;
    if (!on) l.stopMotion("disabled");
    if (l.s.mode != ConsoleMode::Fault) l.s.mode = on ? ConsoleMode::Enabled : ConsoleMode::Disabled;
    l.event(Severity::Info, on ? "enabled" : "disabled");
  });
}

void SimConsole::estop() {
  post([](Loop& l) {
    l.stopMotion("E-stop");
    // Hold where the actuators are now: commanded := measured (quick stop).
    l.cmd = l.meas;
    JointVector phi;
    if (l.m->realToVirtual(l.meas, phi, &l.phi) == KinematicsStatus::Ok) l.phi = phi;
    l.enabled = false;
    l.s.mode = ConsoleMode::Fault;
    l.s.estopLatched = true;
    l.s.faultReason = "E-stop pressed";
    l.event(Severity::Fault, "E-stop: all axes held");
  });
}

void SimConsole::acknowledge(std::uint64_t id) {
  post([id](Loop& l) {
    for (auto& e : l.s.events)
      if (id == 0 || e.id == id) e.acknowledged = true;
  });
}

void SimConsole::reset() {
  post([](Loop& l) {
    if (l.s.mode != ConsoleMode::Fault) return;
    for (const auto& e : l.s.events)
      if (!e.acknowledged) {
        l.event(Severity::Warning, "reset refused: acknowledge every fault first");
        return;
      }
    // Re-sync the commands to the measured positions: no jump after the reset.
    JointVector phi;
    if (l.m->realToVirtual(l.meas, phi, &l.phi) == KinematicsStatus::Ok) l.phi = phi;
    l.m->virtualToReal(l.phi, l.cmd);
    l.s.estopLatched = false;
    l.s.faultReason.clear();
    l.s.mode = ConsoleMode::Disabled;
    l.enabled = false;
    l.event(Severity::Info, "fault reset: enable to continue");
  });
}

void SimConsole::setSpeedOverride(double f) {
  post([f](Loop& l) { l.s.speedOverride = std::clamp(f, 0.01, 1.0); });
}

void SimConsole::setJogFrame(const JogFrame& frame) {
  post([frame](Loop& l) {
    l.stopMotion("");
    l.s.frame = frame;
  });
}

void SimConsole::setLimitMode(LimitMode mode) {
  post([mode](Loop& l) {
    l.s.limitMode = mode;
    if (mode == LimitMode::Sns) l.event(Severity::Info, "sns: this backend treats sns as scale (controller, issue 3, not wired)");
  });
}

void SimConsole::setNullSpace(NullSpaceObjective o, double gain) {
  post([o, gain](Loop& l) {
    l.s.nullSpace = o;
    l.s.nullSpaceGain = gain;
    if (o == NullSpaceObjective::Obstacles) l.event(Severity::Info, "obstacle avoidance needs the controller (issue 3); ignored by this backend");
  });
}

void SimConsole::setObstacles(std::vector<Obstacle> obstacles) {
  post([obstacles = std::move(obstacles)](Loop& l) { l.s.obstacles = obstacles; });
}

void SimConsole::jogCartesian(const Twist& unit) {
  post([unit](Loop& l) {
    if (!l.canMove("jog")) return;
    Twist u = unit.cwiseMax(-1.0).cwiseMin(1.0);
    if (l.motion != Loop::Motion::JogCart || (u - l.cartRate).norm() > 1e-12) {
      if (l.motion != Loop::Motion::JogCart) l.reference = l.m->chain(l.opt.model).forward(l.phi);
      l.motion = Loop::Motion::JogCart;
      l.cartRate = u;
      l.s.mode = ConsoleMode::Jogging;
      l.s.stopReason.clear();
    }
    l.holdTime = l.s.time;
  });
}

void SimConsole::jogVirtual(int joint, double unit) {
  post([joint, unit](Loop& l) {
    if (joint < 0 || joint >= l.m->virtualDof() || !l.canMove("jog")) return;
    l.motion = Loop::Motion::JogVirtual;
    l.joint = joint;
    l.jointRate = std::clamp(unit, -1.0, 1.0);
    l.s.mode = ConsoleMode::Jogging;
    l.holdTime = l.s.time;
  });
}

void SimConsole::jogReal(int joint, double unit) {
  post([joint, unit](Loop& l) {
    if (joint < 0 || joint >= l.m->realDof() || !l.canMove("jog")) return;
    l.motion = Loop::Motion::JogReal;
    l.joint = joint;
    l.jointRate = std::clamp(unit, -1.0, 1.0);
    l.s.mode = ConsoleMode::Jogging;
    l.holdTime = l.s.time;
  });
}

void SimConsole::stepCartesian(int c, double delta) {
  post([c, delta](Loop& l) {
    if (c < 0 || c > 5 || !l.canMove("step")) return;
    if (l.motion == Loop::Motion::StepCart) {  // a refresh of the same step
      l.holdTime = l.s.time;
      return;
    }
    const Pose tool = l.m->chain(l.opt.model).forward(l.phi);
    const Pose f = l.frameInBase(tool);
    Eigen::Vector3d axis = f.linear().col(c % 3);
    l.reference = tool;
    if (c < 3) l.reference.translation() += delta * axis;
    else l.reference.linear() = Eigen::AngleAxisd(delta, axis).toRotationMatrix() * tool.linear();
    l.motion = Loop::Motion::StepCart;
    l.s.mode = ConsoleMode::Jogging;
    l.holdTime = l.s.time;
  });
}

void SimConsole::stepVirtual(int joint, double delta) {
  post([joint, delta](Loop& l) {
    if (joint < 0 || joint >= l.m->virtualDof() || !l.canMove("step")) return;
    if (l.motion == Loop::Motion::MoveJoint) {
      l.holdTime = l.s.time;
      return;
    }
    l.moveTarget.phi = l.phi;
    l.moveTarget.phi[joint] += delta;
    l.moveTarget.speed = 1.0;
    l.programIndex = -1;
    l.motion = Loop::Motion::MoveJoint;
    l.s.mode = ConsoleMode::Jogging;
    l.holdTime = l.s.time;
  });
}

void SimConsole::stepReal(int joint, double delta) {
  post([joint, delta](Loop& l) {
    if (joint < 0 || joint >= l.m->realDof() || !l.canMove("step")) return;
    if (l.motion == Loop::Motion::StepReal) {
      l.holdTime = l.s.time;
      return;
    }
    l.joint = joint;
    l.realTarget = l.cmd[joint] + delta;
    l.motion = Loop::Motion::StepReal;
    l.s.mode = ConsoleMode::Jogging;
    l.holdTime = l.s.time;
  });
}

void SimConsole::moveTo(const MotionTarget& target) {
  post([target](Loop& l) {
    if (target.phi.size() != l.m->virtualDof() || !l.canMove("go to")) return;
    if (l.motion == Loop::Motion::MoveJoint && l.programIndex < 0 && (target.phi - l.moveTarget.phi).norm() < 1e-12) {
      l.holdTime = l.s.time;
      return;
    }
    l.program.clear();
    l.programIndex = -1;
    l.moveTarget = target;
    l.motion = Loop::Motion::MoveJoint;
    l.s.mode = ConsoleMode::Moving;
    l.s.stopReason.clear();
    l.holdTime = l.s.time;
  });
}

void SimConsole::playProgram(const std::vector<ProgramStep>& steps, int from, bool single) {
  post([steps, from, single](Loop& l) {
    if (steps.empty() || !l.canMove("play")) return;
    for (const auto& st : steps)
      if (st.target.phi.size() != l.m->virtualDof()) return;
    l.program = steps;
    l.singleStep = single;
    l.programIndex = std::clamp(from, 0, static_cast<int>(steps.size()) - 1) - 1;
    l.dwellUntil = -1.0;
    l.motion = Loop::Motion::MoveJoint;
    l.s.mode = ConsoleMode::Playing;
    l.holdTime = l.s.time;
    l.advanceProgram();
  });
}

void SimConsole::refreshHold() {
  post([](Loop& l) {
    if (l.motion != Loop::Motion::None) l.holdTime = l.s.time;
  });
}

void SimConsole::stopMotion() {
  post([](Loop& l) {
    if (l.motion != Loop::Motion::None) l.stopMotion("released");
    l.holdTime = -1.0;
  });
}

}  // namespace vgt::gui
