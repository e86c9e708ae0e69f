// The resolved-rate controller: orchestration of a step and its commit. The task pseudoinverse,
// the null-space objectives, the limit policies and the target profile are components of their
// own (controller_data.hpp lists them); see the public header for the contract.
#include "vgt/controller/resolved_rate_controller.hpp"

#include "controller/controller_data.hpp"
#include "controller/limit_policy.hpp"
#include "controller/nullspace_objectives.hpp"
#include "controller/pose_error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace vgt {

namespace detail {

ControllerModel::ControllerModel(const Manipulator& manip) : manipulator(manip) {
  n = manip.virtualDof();
  nReal = manip.realDof();
  taskMask = manip.task().mask;
  for (int c = 0; c < 6; ++c)
    if ((taskMask >> c) & 1U) taskRows[static_cast<std::size_t>(m++)] = c;
  // One block of dL/dPhi per element with real joints (ModuleJacobian's layout); each is at
  // most 3 x 3 (the truss modules) or 1 x 1 (serial joints).
  const auto& elements = manip.elements();
  for (std::size_t e = 0; e < elements.size(); ++e) {
    const ChainElement& el = *elements[e];
    if (el.realCount() == 0) continue;
    if (el.realCount() > 3 || el.virtualCount() > 3)
      throw std::invalid_argument("controller: element '" + el.name() + "' has more than 3 joints");
    const int realOffset = manip.slice(static_cast<int>(e)).realOffset;
    for (int k = 0; k < el.realCount(); ++k)
      blockOfReal[static_cast<std::size_t>(realOffset + k)] = blockCount;
    ++blockCount;
  }
  realMid.resize(nReal);
  realCentring.resize(nReal);
  for (int i = 0; i < nReal; ++i) {
    const double lo = manip.realMin()[i], hi = manip.realMax()[i], half = 0.5 * (hi - lo);
    realMid[i] = 0.5 * (lo + hi);
    realCentring[i] = 1.0 / (half * half);
  }
}

void ControllerModel::selectTaskRows(const Pose& pose, const Jacobian& jBase,
                                     TaskJacobian& out) const {
  // Column by column: each is contiguous, and two 3 x 3 products make all six rows at once.
  const Eigen::Matrix3d rt = pose.linear().transpose();
  out.resize(m, n);
  for (int c = 0; c < n; ++c) {
    Twist col;
    col.head<3>() = rt * jBase.col(c).head<3>();
    col.tail<3>() = rt * jBase.col(c).tail<3>();
    for (int r = 0; r < m; ++r) out(r, c) = col[taskRows[static_cast<std::size_t>(r)]];
  }
}

}  // namespace detail

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

ResolvedRateController::ResolvedRateController(const Manipulator& manipulator,
                                               const ControllerSettings& settings)
    : manipulator_(manipulator),
      model_(std::make_unique<detail::ControllerModel>(manipulator)),
      data_(std::make_unique<detail::ControllerData>(manipulator)) {
  data_->realSpeed.resize(model_->nReal);
  data_->sns.saturatedRate.setZero(model_->nReal);
  if (!setSettings(settings))
    throw std::invalid_argument("controller: " + std::to_string(settings.obstacles.size()) +
                                " obstacles, at most " + std::to_string(kMaxObstacles) +
                                " are allowed");
  JointVector phi = manipulator_.neutralVirtual();
  if (manipulator_.startReal) {
    JointVector p;
    if (manipulator_.realToVirtual(*manipulator_.startReal, p).ok()) phi = p;
  }
  if (reset(phi) != KinematicsStatus::Ok)
    throw std::invalid_argument("controller: no valid start configuration");
}

ResolvedRateController::~ResolvedRateController() = default;

const StepResult& ResolvedRateController::state() const {
  return data_->result;
}
void ResolvedRateController::cancelTarget() {
  data_->target.active = false;
}
bool ResolvedRateController::hasTarget() const {
  return data_->target.active;
}

bool ResolvedRateController::setSettings(const ControllerSettings& settings) {
  if (settings.obstacles.size() > kMaxObstacles) return false;
  settings_ = settings;
  detail::ControllerData& d = *data_;
  d.obstacles.configure(settings_.obstacles);
  d.chain = &manipulator_.chain(settings_.model);
  d.policy = &detail::limitPolicy(settings_.limits.mode);
  for (int i = 0; i < model_->nReal; ++i)
    d.realSpeed[i] = manipulator_.realIsAngle(i) ? settings_.motion.realAngularSpeed
                                                 : settings_.motion.realLinearSpeed;
  if (d.valid) {
    evaluateTask();  // the model may have changed: the cached Jacobian with it
    detail::measureClearance(d, settings_);
  }
  return true;
}

KinematicsStatus ResolvedRateController::reset(const JointVector& phi) {
  detail::ControllerData& d = *data_;
  if (phi.size() != model_->n || !phi.allFinite()) return KinematicsStatus::Unassemblable;
  JointVector real(model_->nReal);
  const KinematicsResult st = manipulator_.virtualToReal(phi, real, &d.trialJacobian());
  if (!st.ok()) return st.status;
  d.current = 1 - d.current;
  d.result = StepResult{};
  d.result.phi = phi;
  d.result.real = real;
  d.result.phiRate.setZero(model_->n);
  d.pinv.invalidate();
  d.sns.pinv.invalidate();
  d.valid = true;
  evaluateTask();
  detail::measureClearance(d, settings_);
  d.reference = d.pose;
  d.lastCommandBase.setZero();
  d.lastJointRate.setZero(model_->n);
  d.target.active = false;
  return KinematicsStatus::Ok;
}

KinematicsStatus ResolvedRateController::resetFromReal(const JointVector& real) {
  JointVector phi;
  const KinematicsResult st =
      manipulator_.realToVirtual(real, phi, data_->valid ? &data_->result.phi : nullptr);
  if (!st.ok()) return st.status;
  return reset(phi);
}

void ResolvedRateController::evaluateTask() {
  detail::ControllerData& d = *data_;
  StepResult& r = d.result;
  d.chain->evaluate(r.phi, d.pose, d.jacobianBase);
  model_->selectTaskRows(d.pose, d.jacobianBase, d.J);
  d.pinv.analyse(d.J, true);
  r.sigmaMin = d.pinv.sigmaMin();
  r.sigmaMax = d.pinv.sigmaMax();
  r.conditionNumber = r.sigmaMin > 0.0 ? r.sigmaMax / r.sigmaMin : kInf;
  r.manipulability = d.pinv.manipulability();
  r.pose = d.pose;
}

double ResolvedRateController::obstacleDistance() {
  if (settings_.obstacles.empty()) return kInf;
  double dist = kInf;
  data_->obstacles.measure(data_->result.phi, settings_.nullspace.obstacleInfluence, &dist,
                           detail::ObstacleScan::Exact);
  return dist;
}

// ---------------------------------------------------------------------------------------------
// Steps

void ResolvedRateController::beginStep() {
  StepResult& r = data_->result;
  r.status.code = StepCode::Ok;
  r.status.joint = -1;
  r.status.atMax = false;
  r.status.element = -1;
  r.status.member = -1;
  r.status.obstacle = -1;
  r.moved = false;
  r.taskScale = 1.0;
  r.saturatedCount = 0;
  r.commanded.setZero();
  r.unfollowable.setZero();
  r.correction.setZero();
  r.phiRate.setZero(model_->n);
}

const StepResult& ResolvedRateController::invalid() {
  data_->result.status.code = StepCode::InvalidCommand;
  return data_->result;
}

Eigen::Matrix3d ResolvedRateController::frameRotation(const ControlFrame& frame) const {
  switch (frame.kind) {
    case ControlFrame::Kind::Base:
      return Eigen::Matrix3d::Identity();
    case ControlFrame::Kind::Tool:
      return data_->pose.linear();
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
      return data_->pose;
    case ControlFrame::Kind::User:
      return frame.pose;
  }
  return Pose::Identity();
}

Twist ResolvedRateController::unfollowablePart(const Twist& rate, const ControlFrame& frame) const {
  // ^P R_F = ^P R_B ^B R_F; the dropped rows of the rate in {P}, rotated back into {F}.
  const Eigen::Matrix3d pRf = data_->pose.linear().transpose() * frameRotation(frame);
  Twist inP = rotateTwist(pRf, rate);
  for (int c = 0; c < 6; ++c)
    if ((model_->taskMask >> c) & 1U) inP[c] = 0.0;
  return rotateTwist(pRf.transpose(), inP);
}

bool ResolvedRateController::followable(TaskComponent component, const ControlFrame& frame) const {
  Twist unit = Twist::Zero();
  unit[static_cast<int>(component)] = 1.0;
  return unfollowablePart(unit, frame).norm() < 1e-9;
}

std::string ResolvedRateController::limitLabel(const StepResult& r) const {
  if (r.status.joint < 0 || r.status.joint >= model_->nReal) return {};
  return manipulator_.realNames()[static_cast<std::size_t>(r.status.joint)] +
         (r.status.atMax ? " max" : " min");
}

void ResolvedRateController::reanchorReference() {
  // The reference keeps only what the task controls: an uncontrolled component (rotation about
  // x_P for SERS) follows the arm, or drift correction would fight the null space forever.
  detail::ControllerData& d = *data_;
  const Twist e = detail::poseErrorInTool(d.reference, d.pose, model_->taskMask);
  const Eigen::Matrix3d r = d.pose.linear();
  d.reference.translation() = d.pose.translation() + r * e.head<3>();
  d.reference.linear() = detail::rotatedByVector(r * e.tail<3>(), r);
}

const StepResult& ResolvedRateController::stepCartesian(const Twist& rate,
                                                        const ControlFrame& frame, double dt) {
  beginStep();
  if (!(dt > 0.0) || !rate.allFinite()) return invalid();
  detail::ControllerData& d = *data_;
  d.target.active = false;
  const MotionLimits& ml = settings_.motion;
  const Eigen::Matrix3d bRf = frameRotation(frame);
  Twist rateBase = rotateTwist(bRf, rate);
  detail::clampTwist(rateBase, ml.linearSpeed, ml.angularSpeed);
  if (ml.rampJogs) {
    // Move the command towards the operator's at most accel * dt per step.
    Twist delta = rateBase - d.lastCommandBase;
    detail::clampTwist(delta, ml.linearAccel * dt, ml.angularAccel * dt);
    rateBase = d.lastCommandBase + delta;
  }
  const Twist unfollowable = unfollowablePart(rate, frame);
  cartesianStep(rateBase, dt);
  d.result.unfollowable = unfollowable;
  d.result.commanded = rotateTwist(bRf.transpose(), rateBase);
  return d.result;
}

const StepResult& ResolvedRateController::cartesianStep(const Twist& rateBase, double dt) {
  detail::ControllerData& d = *data_;
  StepResult& r = d.result;
  const Eigen::Matrix3d rt = d.pose.linear().transpose();
  Twist xP = rotateTwist(rt, rateBase);
  // Drift correction; the gain is capped at 0.5/dt so that a long period cannot make the
  // discrete correction overshoot.
  const double gain = std::min(settings_.driftGain, 0.5 / dt);
  Twist correction = Twist::Zero();
  if (gain > 0.0)
    correction = gain * detail::poseErrorInTool(d.reference, d.pose, model_->taskMask);
  r.correction = rotateTwist(d.pose.linear(), correction);
  xP += correction;
  d.xdot.resize(model_->m);
  for (int i = 0; i < model_->m; ++i) d.xdot[i] = xP[model_->taskRows[static_cast<std::size_t>(i)]];

  detail::StepContext c{*model_, settings_, d};
  detail::nullspaceGradient(c, d.z);

  double scale = 1.0;
  bool blocked = false;
  if (settings_.damping.mode == DampingMode::Paper &&
      r.sigmaMin <= 1e-12 * std::max(1.0, r.sigmaMax)) {
    r.status.code = StepCode::Singular;
    blocked = true;
  } else {
    blocked = !d.policy->solveTask(c, dt, scale);
  }
  if (!blocked) blocked = !commit(dt);
  if (blocked) {
    d.reference = d.pose;  // no windup against a limit
    return r;
  }
  r.taskScale = scale;
  // Advance the reference by the part of the command that was carried out.
  d.reference.translation() += scale * dt * rateBase.head<3>();
  d.reference.linear() =
      detail::rotatedByVector(scale * dt * rateBase.tail<3>(), d.reference.linear());
  reanchorReference();
  d.lastCommandBase = scale * rateBase;
  return r;
}

bool ResolvedRateController::commit(double dt) {
  // The exact clearance check comes after the joint limits': stop refuses the step; scale and
  // sns, whose first-order predictions aimed above the clearance, shorten it until it keeps it.
  detail::ControllerData& d = *data_;
  const StepStatus before = d.result.status;
  for (int attempt = 0; attempt < 8; ++attempt) {
    if (!commitTrial(dt)) return false;
    if (detail::trialKeepsClearance(d, settings_)) {
      if (attempt > 0) {
        const StepStatus at = d.result.status;
        d.result.status = before;
        d.result.status.member = at.member;
        d.result.status.obstacle = at.obstacle;
      }
      accept(dt);
      return true;
    }
    if (d.policy->stopsAtLimit()) return false;
    d.dPhi *= 0.5;
  }
  return false;
}

bool ResolvedRateController::commitTrial(double dt) {
  // Integrate, run module inverse kinematics, and make sure the commanded real joints are
  // inside their limits exactly: the policies' predictions are first-order, so the last word
  // is the exact L(Phi).
  detail::ControllerData& d = *data_;
  StepResult& r = d.result;
  const JointVector& lmin = manipulator_.realMin();
  const JointVector& lmax = manipulator_.realMax();
  ModuleJacobian& trial = d.trialJacobian();
  KinematicsResult ik;
  for (int attempt = 0; attempt < 6; ++attempt) {
    d.phiTrial = r.phi + dt * d.dPhi;
    ik = manipulator_.virtualToReal(d.phiTrial, d.realTrial, &trial);
    if (ik.ok()) break;
    d.dPhi *= 0.5;  // shorter steps towards the edge of the assemblable set
  }
  if (!ik.ok()) {
    r.status.code = StepCode::Unassemblable;
    r.status.element = ik.element;
    return false;
  }
  int worst = -1;
  double worstExcess = 0.0;
  bool worstAtMax = false;
  for (int i = 0; i < model_->nReal; ++i) {
    const double lo = std::min(lmin[i], r.real[i]), hi = std::max(lmax[i], r.real[i]);
    double excess = 0.0;
    if (d.realTrial[i] > hi)
      excess = d.realTrial[i] - hi;
    else if (d.realTrial[i] < lo)
      excess = lo - d.realTrial[i];
    if (excess > worstExcess) {
      worstExcess = excess;
      worst = i;
      worstAtMax = d.realTrial[i] > hi;
    }
  }
  // A crossing by no more than rounding is not a crossing: a move whose target lies exactly
  // on a limit (every waypoint taught at the SERS start, where theta2 sits on its minimum)
  // would otherwise stop one step short and report the limit. It is clamped onto the limit,
  // as in the other modes.
  constexpr double kRoundingSlack = 1e-9;  // in or rad
  if (worst >= 0) {
    if (d.policy->stopsAtLimit() && worstExcess > kRoundingSlack) {
      // The paper: stop as soon as a limit would be crossed, at the last valid configuration.
      r.status.code = StepCode::JointLimit;
      r.status.joint = worst;
      r.status.atMax = worstAtMax;
      return false;
    }
    // Clamp in real space and take Phi from module forward kinematics, so that L is inside
    // its range exactly and Phi is consistent with it.
    for (int b = 0; b < trial.blockCount(); ++b) {
      const ModuleJacobian::Block& bl = trial.block(b);
      bool clamped = false;
      for (int k = 0; k < bl.rows; ++k) {
        const int i = bl.realOffset + k;
        const double lo = std::min(lmin[i], r.real[i]), hi = std::max(lmax[i], r.real[i]);
        if (d.realTrial[i] > hi || d.realTrial[i] < lo) {
          d.realTrial[i] = std::clamp(d.realTrial[i], lo, hi);
          clamped = true;
        }
      }
      if (!clamped) continue;
      const ChainElement& el = *manipulator_.elements()[static_cast<std::size_t>(bl.element)];
      double phiBlock[3], guess[3], realBlock[3];
      for (int j = 0; j < bl.cols; ++j) guess[j] = d.phiTrial[bl.virtualOffset + j];
      if (el.forwardKinematics(d.realTrial.data() + bl.realOffset, phiBlock, guess) !=
              KinematicsStatus::Ok ||
          el.inverseKinematics(phiBlock, realBlock, trial.blockData(b)) != KinematicsStatus::Ok) {
        r.status.code = StepCode::Unassemblable;
        r.status.element = bl.element;
        return false;
      }
      for (int j = 0; j < bl.cols; ++j) d.phiTrial[bl.virtualOffset + j] = phiBlock[j];
    }
  }
  return true;
}

void ResolvedRateController::accept(double dt) {
  detail::ControllerData& d = *data_;
  StepResult& r = d.result;
  r.phiRate = (d.phiTrial - r.phi) * (1.0 / dt);  // one division, not one per joint
  r.moved = r.phiRate.squaredNorm() > 0.0;
  r.phi = d.phiTrial;
  r.real = d.realTrial;
  d.current = 1 - d.current;
  evaluateTask();
  detail::acceptClearance(d);
}

const StepResult& ResolvedRateController::stepVirtualJoint(int i, double rate, double dt) {
  beginStep();
  if (i < 0 || i >= model_->n || !(dt > 0.0) || !std::isfinite(rate)) return invalid();
  detail::ControllerData& d = *data_;
  d.target.active = false;
  d.dPhi.setZero(model_->n);
  d.dPhi[i] = rate;
  if (settings_.motion.rampJogs) {
    const double a = manipulator_.virtualIsAngle(i) ? settings_.motion.angularAccel
                                                    : settings_.motion.linearAccel;
    d.dPhi[i] = d.lastJointRate[i] + std::clamp(rate - d.lastJointRate[i], -a * dt, a * dt);
  }
  jointStep(dt);
  d.lastJointRate.setZero(model_->n);
  d.lastJointRate[i] = d.result.phiRate[i];
  return d.result;
}

const StepResult& ResolvedRateController::jointStep(double dt) {
  // A joint-space motion: no task, so limits shorten the step or stop it.
  detail::ControllerData& d = *data_;
  detail::StepContext c{*model_, settings_, d};
  double scale = 1.0;
  d.jacobian().apply(d.dPhi, d.dReal);
  bool ok = d.policy->limitJointMotion(c, dt, scale);
  if (ok) ok = commit(dt);
  if (ok) d.result.taskScale = scale;
  d.reference = d.pose;
  return d.result;
}

const StepResult& ResolvedRateController::stepRealJoint(int i, double rate, double dt) {
  beginStep();
  if (i < 0 || i >= model_->nReal || !(dt > 0.0) || !std::isfinite(rate)) return invalid();
  detail::ControllerData& d = *data_;
  StepResult& r = d.result;
  d.target.active = false;
  const double v = std::clamp(rate, -d.realSpeed[i], d.realSpeed[i]);
  const JointVector& lmin = manipulator_.realMin();
  const JointVector& lmax = manipulator_.realMax();
  d.realTrial = r.real;
  double goal = d.realTrial[i] + v * dt;
  const double lo = std::min(lmin[i], r.real[i]), hi = std::max(lmax[i], r.real[i]);
  if (goal > hi || goal < lo) {
    r.status.code = StepCode::JointLimit;
    r.status.joint = i;
    r.status.atMax = goal > hi;
    if (d.policy->stopsAtLimit()) {
      d.reference = d.pose;
      return r;
    }
    goal = std::clamp(goal, lo, hi);
  }
  d.realTrial[i] = goal;
  // Module forward kinematics from the new lengths with the others held exactly; dL/dPhi
  // changes in this block only.
  const int b = model_->blockOfReal[static_cast<std::size_t>(i)];
  ModuleJacobian& trial = d.trialJacobian();
  trial = d.jacobian();
  const ModuleJacobian::Block& bl = trial.block(b);
  const ChainElement& el = *manipulator_.elements()[static_cast<std::size_t>(bl.element)];
  d.phiTrial = r.phi;
  double phiBlock[3], realBlock[3];
  if (el.forwardKinematics(d.realTrial.data() + bl.realOffset, phiBlock,
                           d.phiTrial.data() + bl.virtualOffset) != KinematicsStatus::Ok ||
      el.inverseKinematics(phiBlock, realBlock, trial.blockData(b)) != KinematicsStatus::Ok) {
    r.status.code = StepCode::Unassemblable;
    r.status.element = bl.element;
    return r;
  }
  for (int j = 0; j < bl.cols; ++j) d.phiTrial[bl.virtualOffset + j] = phiBlock[j];
  if (!detail::trialKeepsClearance(d, settings_)) {
    d.reference = d.pose;
    return r;
  }
  const StepCode reason = r.status.code;
  accept(dt);
  r.status.code = reason;
  d.reference = d.pose;
  return r;
}

// ---------------------------------------------------------------------------------------------
// Position control

bool ResolvedRateController::setTarget(const Pose& target, const ControlFrame& frame,
                                       const MoveProfile& profile) {
  if (!target.matrix().allFinite()) return false;
  detail::ControllerData& d = *data_;
  d.target = detail::cartesianTarget(d.pose, framePose(frame) * target, d.result.phi, profile,
                                     settings_.motion);
  d.reference = d.pose;
  d.lastCommandBase.setZero();
  return true;
}

bool ResolvedRateController::setTarget(const JointVector& phiTarget, const MoveProfile& profile) {
  if (phiTarget.size() != model_->n || !phiTarget.allFinite()) return false;
  detail::ControllerData& d = *data_;
  d.target = detail::jointTarget(d.result.phi, phiTarget, profile, settings_.motion,
                                 [this](int i) { return manipulator_.virtualIsAngle(i); });
  d.reference = d.pose;
  return true;
}

const StepResult& ResolvedRateController::stepToTarget(double dt) {
  beginStep();
  if (!(dt > 0.0)) return invalid();
  detail::ControllerData& d = *data_;
  StepResult& r = d.result;
  if (!d.target.active) {
    r.status.code = StepCode::NoTarget;
    return r;
  }
  detail::Target& t = d.target;
  const double v = detail::profileRate(t, dt);
  const double uNext = std::min(1.0, t.u + v * dt);
  if (t.joint) {
    // Feed-forward along the line in Phi plus a correction towards the profile's point.
    const double gain = std::min(std::max(settings_.driftGain, 1.0), 0.5 / dt);
    d.dPhi =
        v * (t.phiGoal - t.phiStart) + gain * (t.phiStart + t.u * (t.phiGoal - t.phiStart) - r.phi);
    jointStep(dt);
  } else {
    // The reference is the profile's point at the start of this step; the feed-forward twist
    // moves it to uNext.
    d.reference.translation() =
        t.start.translation() + t.u * (t.goal.translation() - t.start.translation());
    d.reference.linear() =
        Eigen::AngleAxisd(t.u * t.angle, t.axis).toRotationMatrix() * t.start.linear();
    Twist ff;
    ff.head<3>() = v * (t.goal.translation() - t.start.translation());
    ff.tail<3>() = v * t.angle * t.axis;
    cartesianStep(ff, dt);
    r.commanded = ff;
  }
  const bool blocked =
      (r.status.code == StepCode::JointLimit || r.status.code == StepCode::Clearance) && !r.moved;
  if (blocked || r.status.code == StepCode::Unassemblable || r.status.code == StepCode::Singular) {
    t.active = false;
    return r;
  }
  t.u = uNext;
  t.uDot = v;
  if (t.u >= 1.0 && v == 0.0) {
    bool there;
    if (t.joint) {
      there = (r.phi - t.phiGoal).cwiseAbs().maxCoeff() < 1e-6;
    } else {
      const Twist e = detail::poseErrorInTool(t.goal, d.pose, model_->taskMask);
      there = e.head<3>().norm() < 1e-4 && e.tail<3>().norm() < 1e-5;
    }
    if (there) {
      r.status.code = StepCode::TargetReached;
      t.active = false;
    }
  }
  return r;
}

}  // namespace vgt
