#include "vgt/hardware/sim_backend.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace vgt {

SimBackend::SimBackend(const Manipulator& manipulator, const Clock& clock,
                       SimBackendOptions options)
    : manipulator_(manipulator), clock_(clock), o_(std::move(options)), rng_(o_.seed) {
  JointVector start;
  if (o_.start) {
    start = *o_.start;
  } else if (manipulator_.startReal) {
    start = *manipulator_.startReal;
  } else {
    manipulator_.virtualToReal(manipulator_.neutralVirtual(), start);
  }
  for (int j = 0; j < manipulator_.realDof(); ++j) {
    const bool angle = manipulator_.realIsAngle(j);
    ServoParameters p;
    p.rateLimit = angle ? o_.angleRateLimit : o_.lengthRateLimit;
    p.timeConstant = o_.timeConstant;
    p.quantum = angle ? o_.angleQuantum : o_.lengthQuantum;
    p.noise = angle ? o_.angleNoise : o_.lengthNoise;
    p.step = o_.physicsStep;
    servos_.emplace_back(p, start[j]);
  }
  lastCommand_ = start;
  faultMessage_.reserve(256);
}

Result<> SimBackend::connect() {
  std::lock_guard lock(mutex_);
  connected_ = true;
  connectNs_ = lastNs_ = clock_.nowNs();
  return {};
}

void SimBackend::disconnect() {
  std::lock_guard lock(mutex_);
  connected_ = false;
}

void SimBackend::advanceLocked(std::int64_t nowNs) {
  // The servos integrate in fixed sub-steps and carry the remainder: the result depends only
  // on the sequence of clock readings, never on how long the host took.
  if (nowNs <= lastNs_) return;
  for (auto& s : servos_) s.advanceNs(nowNs - lastNs_);
  lastNs_ = nowNs;
}

void SimBackend::holdAllLocked() {
  for (auto& s : servos_) s.hold();
}

bool SimBackend::readMeasured(JointVector& measured, BackendStatus& status) {
  std::lock_guard lock(mutex_);
  const std::int64_t now = clock_.nowNs();
  if (!connected_) {
    status.state = BackendState::Disconnected;
    return false;
  }
  advanceLocked(now);
  if (now - connectNs_ < static_cast<std::int64_t>(o_.connectDelay * 1e9)) {
    status.state = BackendState::Connecting;
    return false;
  }
  if (!feedbackLost_) {
    ++sequence_;
    measured.resize(manipulator_.realDof());
    for (int j = 0; j < manipulator_.realDof(); ++j)
      measured[j] = servos_[static_cast<std::size_t>(j)].measure(rng_);
  }
  status.feedbackSequence = sequence_;
  if (driveFault_ >= 0 || otherFault_) {
    status.state = BackendState::Fault;
    status.fault = otherFault_ ? BackendFault::Other : BackendFault::DriveFault;
    status.faultJoint = otherFault_ ? -1 : driveFault_;
    status.message = faultMessage_;
  } else {
    status.state = BackendState::Ready;
    status.fault = BackendFault::None;
    status.faultJoint = -1;
    status.message.clear();
  }
  // Before the first sample there is nothing to report.
  return sequence_ > 0;
}

void SimBackend::writeCommand(const JointVector& commanded) {
  std::lock_guard lock(mutex_);
  advanceLocked(clock_.nowNs());
  ++commands_;
  if (commanded.size() != manipulator_.realDof()) {
    ++refused_;
    otherFault_ = true;
    faultMessage_ = "command has the wrong number of joints";
    return;
  }
  for (int j = 0; j < manipulator_.realDof(); ++j) {
    if (!(commanded[j] >= manipulator_.realMin()[j] && commanded[j] <= manipulator_.realMax()[j]) &&
        !recoveryAdmitsLocked(j, commanded[j])) {
      ++refused_;
      otherFault_ = true;
      char buf[160];
      std::snprintf(buf, sizeof buf, "%s: command %.4f outside its limits [%.4f, %.4f], refused",
                    manipulator_.realNames()[static_cast<std::size_t>(j)].c_str(), commanded[j],
                    manipulator_.realMin()[j], manipulator_.realMax()[j]);
      faultMessage_ = buf;
      for (auto& s : servos_) s.setTarget(s.position());
      return;
    }
  }
  lastCommand_ = commanded;
  if (recovery_ >= 0) {
    const auto k = static_cast<std::size_t>(recovery_);
    const double v = commanded[recovery_], x = servos_[k].position();
    if (v < manipulator_.realMin()[recovery_] || v > manipulator_.realMax()[recovery_])
      recoveryBound_ = v;
    else if (x >= manipulator_.realMin()[recovery_] && x <= manipulator_.realMax()[recovery_])
      recovery_ = -1;  // commanded and standing inside: used up
  }
  // A faulted or quick-stopped drive holds where it is and ignores targets.
  if (quickStop_ || driveFault_ >= 0 || otherFault_) return;
  for (int j = 0; j < manipulator_.realDof(); ++j)
    servos_[static_cast<std::size_t>(j)].setTarget(commanded[j]);
}

void SimBackend::quickStop() {
  std::lock_guard lock(mutex_);
  advanceLocked(clock_.nowNs());
  quickStop_ = true;
  holdAllLocked();
}

Result<> SimBackend::resetFault() {
  std::lock_guard lock(mutex_);
  driveFault_ = -1;
  otherFault_ = false;
  quickStop_ = false;
  faultMessage_.clear();
  holdAllLocked();
  return {};
}

bool SimBackend::recoveryAdmitsLocked(int j, double v) const {
  if (j != recovery_ || !std::isfinite(v)) return false;
  if (v > manipulator_.realMax()[j])
    return recoveryBound_ > manipulator_.realMax()[j] && v <= recoveryBound_;
  return recoveryBound_ < manipulator_.realMin()[j] && v >= recoveryBound_;
}

Result<> SimBackend::permitRecovery(int joint) {
  std::lock_guard lock(mutex_);
  advanceLocked(clock_.nowNs());
  if (joint < 0 || joint >= manipulator_.realDof())
    return fail("there is no real joint " + std::to_string(joint));
  const auto k = static_cast<std::size_t>(joint);
  const double x = servos_[k].position();
  const bool above = x > manipulator_.realMax()[joint], below = x < manipulator_.realMin()[joint];
  if (!above && !below) return fail(manipulator_.realNames()[k] + " is inside its limits");
  // One encoder count outwards: the position as measured may read that much further out.
  const double count =
      std::max(manipulator_.realIsAngle(joint) ? o_.angleQuantum : o_.lengthQuantum, 1e-9);
  recovery_ = joint;
  recoveryBound_ = above ? x + count : x - count;
  return {};
}

void SimBackend::injectStuck(int realJoint) {
  std::lock_guard lock(mutex_);
  advanceLocked(clock_.nowNs());
  if (stuck_ >= 0) servos_[static_cast<std::size_t>(stuck_)].setStuck(false);
  stuck_ = realJoint;
  servos_[static_cast<std::size_t>(realJoint)].setStuck(true);
}

void SimBackend::injectFeedbackLoss(bool lost) {
  std::lock_guard lock(mutex_);
  advanceLocked(clock_.nowNs());
  feedbackLost_ = lost;
}

void SimBackend::injectDriveFault(int realJoint) {
  std::lock_guard lock(mutex_);
  advanceLocked(clock_.nowNs());
  driveFault_ = realJoint;
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s: drive fault (injected)",
                manipulator_.realNames()[static_cast<std::size_t>(realJoint)].c_str());
  faultMessage_ = buf;
  holdAllLocked();
}

void SimBackend::clearInjections() {
  std::lock_guard lock(mutex_);
  advanceLocked(clock_.nowNs());
  if (stuck_ >= 0) servos_[static_cast<std::size_t>(stuck_)].setStuck(false);
  stuck_ = -1;
  feedbackLost_ = false;
}

JointVector SimBackend::truePositions() const {
  std::lock_guard lock(mutex_);
  JointVector p(manipulator_.realDof());
  for (int j = 0; j < manipulator_.realDof(); ++j)
    p[j] = servos_[static_cast<std::size_t>(j)].position();
  return p;
}
JointVector SimBackend::lastCommand() const {
  std::lock_guard lock(mutex_);
  return lastCommand_;
}
int SimBackend::refusedCommands() const {
  std::lock_guard lock(mutex_);
  return refused_;
}
std::uint64_t SimBackend::commandCount() const {
  std::lock_guard lock(mutex_);
  return commands_;
}
bool SimBackend::quickStopped() const {
  std::lock_guard lock(mutex_);
  return quickStop_;
}

}  // namespace vgt
