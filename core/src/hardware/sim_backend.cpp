#include "vgt/hardware/sim_backend.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace vgt {

SimBackend::SimBackend(const Manipulator& manipulator, const Clock& clock, SimBackendOptions options)
    : m_(manipulator), clock_(clock), o_(std::move(options)), rng_(o_.seed) {
  if (o_.start) {
    position_ = *o_.start;
  } else if (m_.startReal) {
    position_ = *m_.startReal;
  } else {
    m_.virtualToReal(m_.neutralVirtual(), position_);
  }
  reference_ = target_ = lastCommand_ = position_;
  faultMessage_.reserve(256);
}

bool SimBackend::connect(std::string*) {
  std::lock_guard lock(mutex_);
  connected_ = true;
  connectNs_ = lastNs_ = clock_.nowNs();
  return true;
}

void SimBackend::disconnect() {
  std::lock_guard lock(mutex_);
  connected_ = false;
}

void SimBackend::advanceLocked(std::int64_t nowNs) {
  // Fixed sub-steps from the last integrated instant: the result depends only on the sequence
  // of clock readings, never on how long the host took.
  const auto stepNs = static_cast<std::int64_t>(o_.physicsStep * 1e9);
  while (nowNs - lastNs_ >= stepNs) {
    lastNs_ += stepNs;
    const double h = o_.physicsStep;
    const double alpha = 1.0 - std::exp(-h / o_.timeConstant);
    for (int j = 0; j < m_.realDof(); ++j) {
      if (j == stuck_) continue;  // the actuator does not move, whatever it is told
      const double rate = (m_.realIsAngle(j) ? o_.angleRateLimit : o_.lengthRateLimit) * h;
      reference_[j] += std::clamp(target_[j] - reference_[j], -rate, rate);
      position_[j] += (reference_[j] - position_[j]) * alpha;
    }
  }
}

double SimBackend::quantize(int j, double x) const {
  const double q = m_.realIsAngle(j) ? o_.angleQuantum : o_.lengthQuantum;
  return q > 0.0 ? std::round(x / q) * q : x;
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
    measured.resize(m_.realDof());
    for (int j = 0; j < m_.realDof(); ++j) {
      const double sigma = m_.realIsAngle(j) ? o_.angleNoise : o_.lengthNoise;
      const double noise = sigma > 0.0 ? sigma * normal_(rng_) : 0.0;
      measured[j] = quantize(j, position_[j] + noise);
    }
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
  if (commanded.size() != m_.realDof()) {
    ++refused_;
    otherFault_ = true;
    faultMessage_ = "command has the wrong number of joints";
    return;
  }
  for (int j = 0; j < m_.realDof(); ++j) {
    if (!(commanded[j] >= m_.realMin()[j] && commanded[j] <= m_.realMax()[j])) {
      ++refused_;
      otherFault_ = true;
      char buf[160];
      std::snprintf(buf, sizeof buf, "%s: command %.4f outside its limits [%.4f, %.4f], refused",
                    m_.realNames()[static_cast<std::size_t>(j)].c_str(), commanded[j], m_.realMin()[j], m_.realMax()[j]);
      faultMessage_ = buf;
      target_ = position_;
      return;
    }
  }
  lastCommand_ = commanded;
  // A faulted or quick-stopped drive holds where it is and ignores targets.
  if (quickStop_ || driveFault_ >= 0 || otherFault_) return;
  target_ = commanded;
}

void SimBackend::quickStop() {
  std::lock_guard lock(mutex_);
  advanceLocked(clock_.nowNs());
  quickStop_ = true;
  // Stop at the present position, without the lag's overshoot.
  target_ = reference_ = position_;
}

bool SimBackend::resetFault(std::string*) {
  std::lock_guard lock(mutex_);
  driveFault_ = -1;
  otherFault_ = false;
  quickStop_ = false;
  faultMessage_.clear();
  target_ = reference_ = position_;
  return true;
}

void SimBackend::injectStuck(int realJoint) {
  std::lock_guard lock(mutex_);
  advanceLocked(clock_.nowNs());
  stuck_ = realJoint;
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
  std::snprintf(buf, sizeof buf, "%s: drive fault (injected)", m_.realNames()[static_cast<std::size_t>(realJoint)].c_str());
  faultMessage_ = buf;
  target_ = reference_ = position_;
}

void SimBackend::clearInjections() {
  std::lock_guard lock(mutex_);
  advanceLocked(clock_.nowNs());
  if (stuck_ >= 0) reference_[stuck_] = position_[stuck_];
  stuck_ = -1;
  feedbackLost_ = false;
}

JointVector SimBackend::truePositions() const {
  std::lock_guard lock(mutex_);
  return position_;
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
