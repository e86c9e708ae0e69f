// CanMasterCore: construction, the frames out (every RPDO through TargetGuard), the
// configuration of the drives (DriveConfigurator), NMT start, the enable sequence, the fault
// latch and close.

#include "vgt/can/can_master_core.hpp"

#include "master_text.hpp"

#include <algorithm>
#include <limits>

namespace vgt::can {

using detail::compact;
using detail::fixed;

CanMasterCore::CanMasterCore(const CanConfig& c, SharedIo& io, FrameSink& sink)
    : cfg_(c),
      io_(io),
      sink_(sink),
      sdo_([this](std::uint32_t id, const std::uint8_t* d, int len) { return send(id, d, len); },
           c.sdoTimeoutMs),
      configurator_(c, sdo_) {
  guard_.configure(cfg_.axes, cfg_.periodSeconds());
  checks_.resize(cfg_.axes.size());
  for (const auto& a : cfg_.axes) {
    Node n;
    n.axis = &a;
    n.index = nodes_.size();
    n.id = a.nodeId;
    checks_[n.index].configure(a, cfg_.periodSeconds(), cfg_.heartbeatProducerMs);
    nodeOfId_[a.nodeId] = nodes_.size();
    nodes_.push_back(n);
  }
  command_ = JointVector::Zero(static_cast<Eigen::Index>(nodes_.size()));
}

std::string CanMasterCore::who(const Node& n) const {
  return "node " + std::to_string(n.id) + (n.axis ? " (" + n.axis->joint + ")" : std::string());
}

// Operator-facing values: degrees for revolute joints, inches for actuators.
std::string CanMasterCore::value(const Node& n, double core) {
  const bool angle = n.axis && n.axis->angle;
  return fixed(angle ? radToDeg(core) : core, 3) + (angle ? " deg" : " in");
}

std::string CanMasterCore::outsideMessage(const Node& n, double pos) const {
  const auto u = [&](double v) { return compact(n.axis->angle ? radToDeg(v) : v); };
  return n.axis->joint + " measured " + u(pos) + (n.axis->angle ? " deg" : " in") + ", outside [" +
         u(n.axis->minPosition) + ", " + u(n.axis->maxPosition) + "]";
}

// --- frames out --------------------------------------------------------------------------------

bool CanMasterCore::send(std::uint32_t id, const std::uint8_t* data, int length) {
  if (!connected_) return false;
  if (const auto sent = sink_.sendFrame(id, data, length); !sent) {
    latch(BackendFault::BusError, -1, "cannot write to " + cfg_.interface + ": " + sent.error(),
          now_);
    return false;
  }
  return true;
}

bool CanMasterCore::sendNmt(NmtCommand c, int node) {
  const std::uint8_t b[2] = {static_cast<std::uint8_t>(c), static_cast<std::uint8_t>(node)};
  return send(kCobNmt, b, 2);
}

void CanMasterCore::sendRpdo(Node& n, std::uint16_t controlword, std::int32_t target) {
  if (const auto admitted = guard_.admit(n.index, controlword, target); !admitted) {
    // Not sent. The fault holds the last admitted target (quick stop), which the guard admits.
    latch(BackendFault::Other, n.axis->jointIndex,
          who(n) + ": " + admitted.error() + "; not sent, every axis holds", now_);
    controlword = cw::kQuickStop;
    target = guard_.hasLast(n.index) ? guard_.last(n.index) : n.axis->toCounts(n.axis->minPosition);
    if (!guard_.admit(n.index, controlword, target)) return;
  }
  n.target = target;
  std::uint8_t b[6];
  writeLe(b, controlword, 2);
  writeLe(b + 2, static_cast<std::uint32_t>(target), 4);
  if (send(cobRpdo1(n.id), b, 6)) ++stats_.rpdos;
}

bool CanMasterCore::recoveryPermitted(const Node& n) {
  std::lock_guard lock(io_.m);
  const auto j = static_cast<std::size_t>(n.axis->jointIndex);
  return j < io_.recoveryPermitted.size() && io_.recoveryPermitted[j];
}

void CanMasterCore::publishRecovery() {
  std::lock_guard lock(io_.m);
  for (const auto& n : nodes_) {
    const auto j = static_cast<std::size_t>(n.axis->jointIndex);
    if (j >= io_.recoveryPermitted.size()) continue;
    const bool recovering = guard_.recovering(n.index);
    if (io_.recoveryPermitted[j] && !recovering && n.rebased)
      io_.recoveryPermitted[j] = 0;  // back inside: used up
    const double a = n.axis->fromCounts(guard_.lowest(n.index)),
                 b = n.axis->fromCounts(guard_.highest(n.index));
    io_.recoveryLo[j] = recovering ? std::min(a, b) : n.axis->minPosition;
    io_.recoveryHi[j] = recovering ? std::max(a, b) : n.axis->maxPosition;
  }
}

bool CanMasterCore::rebaseTarget(Node& n, Time now) {
  const double pos = n.axis->fromCounts(n.actual);
  const auto limits = n.axis->countLimits();
  const bool inside = n.actual >= limits.lo && n.actual <= limits.hi;
  const bool recovery = !inside && recoveryPermitted(n);
  if (!inside && !recovery) {
    latchOutside(n, pos, outsideMessage(n, pos) + ": not enabled (" + who(n) + ")", now);
    return false;
  }
  if (const auto rebased = guard_.rebase(n.index, n.actual, recovery); !rebased) {
    latch(BackendFault::Other, n.axis->jointIndex, who(n) + ": " + rebased.error(), now);
    return false;
  }
  n.target = n.actual;
  n.rebased = true;
  if (recovery) publishRecovery();
  return true;
}

// --- configuration (DriveConfigurator), NMT start ----------------------------------------------

void CanMasterCore::onConnected(Time now) {
  now_ = now;
  startConfiguration(now);
}

void CanMasterCore::onTimers(Time now) {
  now_ = now;
  sdo_.onTimers(now);
}

void CanMasterCore::onDeviceLost(const std::string& why, Time now) {
  now_ = now;
  latch(BackendFault::BusError, -1, why, now_);
  connected_ = false;
  syncRunning_ = false;  // nothing more can be sent; the status keeps the reason
}

void CanMasterCore::onBusError(const std::string& why, Time now) {
  now_ = now;
  latch(BackendFault::BusError, -1, why, now);
}

void CanMasterCore::sdo(int node, bool upload, std::uint16_t index, std::uint8_t sub,
                        std::uint32_t value, int size, SdoCallback done, Time now) {
  now_ = now;
  // The target and the controlword belong to the master's guarded path alone.
  if (!upload &&
      (index == od::kTargetPosition || index == od::kControlword || index == od::kRpdo1Map ||
       index == od::kRpdo1Comm || index == od::kModesOfOperation)) {
    if (done) done(false, 0, sdo::kAbortDeviceState);
    return;
  }
  sdo_.request(node, upload, index, sub, value, size, std::move(done), now);
}

void CanMasterCore::startConfiguration(Time now) {
  connected_ = true;
  phase_ = Phase::Configuring;
  // Answers to an earlier, abandoned configuration must not count for this one.
  configurator_.restart();
  setState(BackendState::Connecting);
  nodesConfigured_ = 0;
  for (auto& n : nodes_) {
    n.configured = false;
    n.rebased = false;
    checks_[n.index].restart(now, syncsSent_);
    // Pre-operational first: PDOs stop while their mapping is rewritten.
    sendNmt(NmtCommand::EnterPreOperational, n.id);
    Node* np = &n;
    configurator_.configure(
        *n.axis,
        [this, np](const DriveConfigurator::Step& step, const Result<std::uint32_t>& r) {
          onConfigStep(*np, step, r, now_);
        },
        now);
  }
}

void CanMasterCore::onConfigStep(Node& n, const DriveConfigurator::Step& step,
                                 const Result<std::uint32_t>& r, Time now) {
  if (phase_ != Phase::Configuring || n.configured) return;
  if (!r) {
    sdo_.clear(n.id);
    failConfiguration(n, r.error());
    return;
  }
  if (step.index == od::kStatusword) n.cia402.update(static_cast<std::uint16_t>(*r));
  if (step.index == od::kPositionActual) {
    n.actual = static_cast<std::int32_t>(*r);
    n.haveActual = true;
    // The target equals the measured position before anything is enabled: no jump. Only if
    // the measured position is inside the limits (or the operator permitted a recovery).
    if (!rebaseTarget(n, now)) return;
    n.rebased = false;  // taken again from the TPDOs once the enable sequence runs
    Node* np = &n;
    configurator_.writeTarget(
        n.id, n.target,
        [this, np](const Result<>& written) {
          if (phase_ != Phase::Configuring) return;
          if (!written) {
            failConfiguration(*np, written.error());
            return;
          }
          np->configured = true;
          if (++nodesConfigured_ == static_cast<int>(nodes_.size())) startNodes(now_);
        },
        now);
  }
}

void CanMasterCore::failConfiguration(Node& n, const std::string& why) {
  latch(BackendFault::Other, n.axis->jointIndex, who(n) + ": configuration failed: " + why, now_);
}

void CanMasterCore::startNodes(Time now) {
  for (auto& n : nodes_) {
    sendNmt(NmtCommand::Start, n.id);
    // The heartbeat consumer starts now, with a full timeout of grace. The node counts as
    // operational only once its heartbeat says so (one may be in flight from before).
    n.lastHeartbeat = now;
    n.nmt = NmtState::PreOperational;
  }
  beginEnable(now);
  syncRunning_ = true;
}

// --- CiA 402 enable, cyclic exchange, supervision -----------------------------------------------

void CanMasterCore::reset(Time now) {
  now_ = now;
  if (phase_ != Phase::Fault) {
    // Nothing latched: show the state as it is (resetFault showed Connecting).
    setState(phase_ == Phase::Running ? BackendState::Ready
             : phase_ == Phase::Idle  ? BackendState::Disconnected
                                      : BackendState::Connecting);
    return;
  }
  if (!connected_) {
    latched_ = false;
    latch(BackendFault::BusError, -1,
          "cannot reset: CAN interface " + cfg_.interface + " is not connected", now);
    return;
  }
  if (nodesConfigured_ < static_cast<int>(nodes_.size())) {
    latched_ = false;
    startConfiguration(now);
    return;
  }
  beginEnable(now);
}

void CanMasterCore::beginEnable(Time now) {
  phase_ = Phase::Enabling;
  enableDeadline_ = now + std::chrono::milliseconds(cfg_.enableTimeoutMs);
  syncsInPhase_ = 0;
  haveCommand_ = false;
  for (auto& n : nodes_) {
    n.missingCycles = 0;
    n.followCycles = 0;
    n.cia402.restart();
    // The hold target stays the last admitted one until fresh, validated feedback of this
    // sequence gives a new reference (tick): never the feedback of before the reset unchecked.
    n.rebased = false;
    checks_[n.index].restart(now, syncsSent_);
  }
  latched_ = false;
  {
    std::lock_guard lock(io_.m);
    io_.commandNew = false;
    io_.refused = false;
    io_.status.fault = BackendFault::None;
    io_.status.faultJoint = -1;
    io_.status.faultPosition = std::numeric_limits<double>::quiet_NaN();
    io_.status.message.clear();
  }
  setState(BackendState::Connecting);
}

void CanMasterCore::latch(BackendFault f, int joint, const std::string& message, Time now) {
  if (latched_) return;  // the first cause is the one the operator needs
  latched_ = true;
  if (phase_ != Phase::Idle) phase_ = Phase::Fault;
  haveCommand_ = false;
  // Hold the last admitted target: never the feedback, which may be what is wrong.
  {
    std::lock_guard lock(io_.m);
    io_.status.state = BackendState::Fault;
    io_.status.fault = f;
    io_.status.faultJoint = joint;
    io_.status.faultPosition = std::numeric_limits<double>::quiet_NaN();
    io_.status.message = message;
    io_.faultTime = now;
  }
  // Quick stop at once rather than at the next SYNC.
  if (connected_ && syncRunning_)
    for (auto& n : nodes_)
      if (guard_.hasLast(n.index)) sendRpdo(n, cw::kQuickStop, guard_.last(n.index));
}

void CanMasterCore::latchOutside(const Node& n, double pos, const std::string& message, Time now) {
  const bool first = !latched_;
  latch(BackendFault::Other, n.axis->jointIndex, message, now);
  if (!first) return;
  std::lock_guard lock(io_.m);
  io_.status.faultPosition = pos;  // the reading a recovery permission is judged by
}

void CanMasterCore::setState(BackendState s) {
  std::lock_guard lock(io_.m);
  if (!(latched_ && s != BackendState::Fault && s != BackendState::Disconnected))
    io_.status.state = s;
}

void CanMasterCore::close() {
  if (connected_) {
    for (auto& n : nodes_)
      if (guard_.hasLast(n.index)) sendRpdo(n, cw::kQuickStop, guard_.last(n.index));
    for (auto& n : nodes_) sendNmt(NmtCommand::Stop, n.id);
  }
  syncRunning_ = false;
  connected_ = false;
  phase_ = Phase::Idle;
  setState(BackendState::Disconnected);
}

}  // namespace vgt::can
