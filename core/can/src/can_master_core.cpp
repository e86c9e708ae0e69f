#include "vgt/can/can_master_core.hpp"

#include "master_text.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace vgt::can {

using detail::compact;
using detail::fixed;
using detail::msBetween;

CanMasterCore::CanMasterCore(const CanConfig& c, SharedIo& io, FrameSink& sink)
    : cfg_(c),
      io_(io),
      sink_(sink),
      sdo_([this](std::uint32_t id, const std::uint8_t* d, int len) { return send(id, d, len); },
           c.sdoTimeoutMs) {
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
  std::string err;
  if (!sink_.sendFrame(id, data, length, &err)) {
    latch(BackendFault::BusError, -1, "cannot write to " + cfg_.interface + ": " + err, now_);
    return false;
  }
  return true;
}

bool CanMasterCore::sendNmt(NmtCommand c, int node) {
  const std::uint8_t b[2] = {static_cast<std::uint8_t>(c), static_cast<std::uint8_t>(node)};
  return send(kCobNmt, b, 2);
}

void CanMasterCore::sendRpdo(Node& n, std::uint16_t controlword, std::int32_t target) {
  std::string why;
  if (!guard_.admit(n.index, controlword, target, &why)) {
    // Not sent. The fault holds the last admitted target (quick stop), which the guard admits.
    latch(BackendFault::Other, n.axis->jointIndex,
          who(n) + ": " + why + "; not sent, every axis holds", now_);
    controlword = cw::kQuickStop;
    target = guard_.hasLast(n.index) ? guard_.last(n.index) : n.axis->toCounts(n.axis->minPosition);
    if (!guard_.admit(n.index, controlword, target, nullptr)) return;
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
  std::string why;
  if (!guard_.rebase(n.index, n.actual, recovery, &why)) {
    latch(BackendFault::Other, n.axis->jointIndex, who(n) + ": " + why, now);
    return false;
  }
  n.target = n.actual;
  n.rebased = true;
  if (recovery) publishRecovery();
  return true;
}

// --- configuration (CiA 301 SDO), NMT start
// -------------------------------------------------------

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
  // Answers to an earlier, abandoned configuration must not count for this one: drop what is
  // still queued (the request on the wire finishes, and its callback sees the old generation).
  ++configGeneration_;
  for (auto& n : nodes_) sdo_.dropQueued(n.id);
  setState(BackendState::Connecting);
  nodesConfigured_ = 0;
  const int periodMs = std::max(1, static_cast<int>(std::lround(1000.0 / cfg_.controlRateHz)));
  for (auto& n : nodes_) {
    n.configured = false;
    n.rebased = false;
    checks_[n.index].restart(now, syncsSent_);
    // Pre-operational first: PDOs stop while their mapping is rewritten.
    sendNmt(NmtCommand::EnterPreOperational, n.id);
    Node* np = &n;
    const std::uint32_t rpdo = cobRpdo1(n.id), tpdo = cobTpdo1(n.id);
    // The parser bounds the window to [2, 1e9] counts: no overflow here.
    const auto window =
        static_cast<std::uint32_t>(std::lround(n.axis->followingError * n.axis->countsPerUnit));
    struct Step {
      bool upload;
      std::uint16_t index;
      std::uint8_t sub;
      std::uint32_t value;
      int size;
    };
    const std::vector<Step> steps = {
        {true, od::kDeviceType, 0, 0, 4},
        {false, od::kProducerHeartbeat, 0, static_cast<std::uint32_t>(cfg_.heartbeatProducerMs), 2},
        {false, od::kModesOfOperation, 0, static_cast<std::uint8_t>(od::kModeCyclicSyncPosition),
         1},
        {false, od::kInterpolationPeriod, 1, static_cast<std::uint32_t>(std::min(periodMs, 255)),
         1},
        {false, od::kInterpolationPeriod, 2, static_cast<std::uint8_t>(-3), 1},
        {false, od::kFollowingErrorWindow, 0, window, 4},
        {false, od::kQuickStopOption, 0, 6, 2},  // slow down on the quick stop ramp and stay there
        {false, od::kRpdo1Comm, 1, od::kCobIdInvalid | rpdo, 4},
        {false, od::kRpdo1Comm, 2, 1, 1},  // synchronous: applied at the next SYNC
        {false, od::kRpdo1Map, 0, 0, 1},
        {false, od::kRpdo1Map, 1, od::mapEntry(od::kControlword, 0, 16), 4},
        {false, od::kRpdo1Map, 2, od::mapEntry(od::kTargetPosition, 0, 32), 4},
        {false, od::kRpdo1Map, 0, 2, 1},
        {false, od::kRpdo1Comm, 1, rpdo, 4},
        {false, od::kTpdo1Comm, 1, od::kCobIdInvalid | tpdo, 4},
        {false, od::kTpdo1Comm, 2, 1, 1},  // on every SYNC
        {false, od::kTpdo1Map, 0, 0, 1},
        {false, od::kTpdo1Map, 1, od::mapEntry(od::kStatusword, 0, 16), 4},
        {false, od::kTpdo1Map, 2, od::mapEntry(od::kPositionActual, 0, 32), 4},
        {false, od::kTpdo1Map, 0, 2, 1},
        {false, od::kTpdo1Comm, 1, tpdo, 4},
        {true, od::kStatusword, 0, 0, 2},
        {true, od::kPositionActual, 0, 0, 4},
    };
    const int gen = configGeneration_;
    for (const Step& s : steps) {
      sdo_.request(
          n.id, s.upload, s.index, s.sub, s.value, s.size,
          [this, np, s, gen](bool ok, std::uint32_t v, std::uint32_t code) {
            if (gen == configGeneration_) onConfigStep(*np, s.upload, s.index, ok, v, code, now_);
          },
          now);
    }
  }
}

void CanMasterCore::onConfigStep(Node& n, bool upload, std::uint16_t index, bool ok,
                                 std::uint32_t v, std::uint32_t code, Time now) {
  if (phase_ != Phase::Configuring || n.configured) return;
  const std::string what = std::string(upload ? "read of " : "write of ") + hex(index, 4);
  if (!ok) {
    sdo_.clear(n.id);
    failConfiguration(n, code == sdo::kAbortTimeout
                             ? what + ": no answer within " + std::to_string(cfg_.sdoTimeoutMs) +
                                   " ms (is the drive powered, on this bus, with node id " +
                                   std::to_string(n.id) + "?)"
                             : what + " aborted: " + sdo::abortText(code));
    return;
  }
  if (index == od::kDeviceType && (v & 0xFFFF) != 402) {
    sdo_.clear(n.id);
    failConfiguration(n, "device type " + hex(v, 8) + " is not a CiA 402 drive");
    return;
  }
  if (index == od::kStatusword) {
    n.statusword = static_cast<std::uint16_t>(v);
    n.state = decodeStatusword(n.statusword);
  }
  if (index == od::kPositionActual) {
    n.actual = static_cast<std::int32_t>(v);
    n.haveActual = true;
    // The target equals the measured position before anything is enabled: no jump. Only if
    // the measured position is inside the limits (or the operator permitted a recovery).
    if (!rebaseTarget(n, now)) return;
    n.rebased = false;  // taken again from the TPDOs once the enable sequence runs
    Node* np = &n;
    const int gen = configGeneration_;
    sdo_.request(
        n.id, false, od::kTargetPosition, 0, static_cast<std::uint32_t>(n.target), 4,
        [this, np, gen](bool ok2, std::uint32_t, std::uint32_t code2) {
          if (phase_ != Phase::Configuring || gen != configGeneration_) return;
          if (!ok2) {
            failConfiguration(*np, "write of 0x607A:00 aborted: " + sdo::abortText(code2));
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
    n.faultResetHigh = false;
    n.reachedEnabled = false;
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

void CanMasterCore::tick(Time now) {
  now_ = now;
  // The driver runs the SYNC timer only from the NMT start on; a stray tick before is nothing.
  if (!syncRunning_) return;
  // 1. What the control thread asked for.
  JointVector command;
  bool commandNew = false;
  bool refused = false;
  std::string refusedMessage;
  int refusedJoint = -1;
  {
    std::lock_guard lock(io_.m);
    if (io_.refused) {
      refused = true;
      io_.refused = false;
      refusedMessage = io_.refusedMessage;
      refusedJoint = io_.refusedJoint;
    }
    if (io_.commandNew) {
      command = io_.command;
      commandNew = true;
      io_.commandNew = false;
    }
  }
  if (refused) latch(BackendFault::Other, refusedJoint, refusedMessage, now);
  if (io_.quickStopRequested.exchange(false))
    latch(BackendFault::Other, -1, "quick stop requested: every axis holds", now);

  // 2. Supervise the cycle that has just ended, every tick. A late tick (this thread held up)
  // does not count towards missing feedback, whose frames may still wait behind this timer
  // event; a run of late ticks is a fault of its own.
  const double gapMs = lastTick_ == Time{} ? 0.0 : msBetween(lastTick_, now);
  lastTick_ = now;
  stats_.maxSyncGapMs = std::max(stats_.maxSyncGapMs, gapMs);
  const bool late = gapMs > 2000.0 / cfg_.controlRateHz;
  if (late) ++stats_.lateTicks;
  lateRun_ = late ? lateRun_ + 1 : 0;
  if (syncsInPhase_ > 0) supervise(now, late);

  // 3. Targets and controlwords.
  if (phase_ == Phase::Enabling) {
    bool all = true;
    for (auto& n : nodes_) {
      // The reference comes from this sequence's feedback, seen twice and consistent.
      if (!n.rebased && checks_[n.index].acceptedSinceRestart() >= 2 && !rebaseTarget(n, now))
        break;
      all = all && n.rebased && n.state == DriveState::OperationEnabled &&
            n.nmt == NmtState::Operational;
    }
    if (phase_ == Phase::Enabling && all) {
      phase_ = Phase::Running;
      firstCommand_ = true;
      {
        std::lock_guard lock(io_.m);
        io_.commandNew = false;  // commands from before Ready are stale
      }
      setState(BackendState::Ready);
      commandNew = false;
    } else if (phase_ == Phase::Enabling && now > enableDeadline_) {
      for (auto& n : nodes_) {
        if (n.state != DriveState::OperationEnabled || !n.rebased) {
          latch(BackendFault::DriveFault, n.axis->jointIndex,
                who(n) + ": did not reach Operation enabled within " +
                    std::to_string(cfg_.enableTimeoutMs) + " ms (stays in " +
                    driveStateName(n.state) + (n.rebased ? "" : ", no consistent feedback") + ")",
                now);
          break;
        }
      }
    }
  }
  if (phase_ == Phase::Running && commandNew) applyCommand(command);
  if (phase_ == Phase::Running) chaseCommand();

  // 4. SYNC, then the RPDOs the drives apply at the next SYNC.
  for (auto& n : nodes_) n.tpdoThisCycle = false;
  tpdosThisCycle_ = 0;
  if (send(kCobSync, nullptr, 0)) {
    ++stats_.syncs;
    ++syncsSent_;
  }
  ++syncsInPhase_;
  for (auto& n : nodes_) {
    std::uint16_t c = cw::kQuickStop;
    if (phase_ == Phase::Running)
      c = cw::kEnableOperation;
    else if (phase_ == Phase::Enabling) {
      c = controlwordTowardsEnabled(n.state, n.faultResetHigh);
      // No enable before the target is a validated reference of this sequence.
      if (c == cw::kEnableOperation && !n.rebased) c = cw::kSwitchOn;
    }
    if (!guard_.hasLast(n.index)) continue;  // nothing validated to send yet
    sendRpdo(n, c, n.target);
  }
  publishRecovery();
  publish(false);
}

void CanMasterCore::applyCommand(const JointVector& cmd) {
  if (cmd.size() != static_cast<Eigen::Index>(nodes_.size())) return;
  // The first command after Ready must start where the drive is (the runtime re-syncs to
  // the measured position).
  if (firstCommand_) {
    firstCommand_ = false;
    for (auto& n : nodes_) {
      const double c = cmd[n.axis->jointIndex];
      const double a = n.axis->fromCounts(n.actual);
      if (!std::isfinite(c) || std::abs(c - a) > n.axis->followingError) {
        latch(BackendFault::Other, n.axis->jointIndex,
              who(n) + ": first command " + value(n, c) + " is " + value(n, std::abs(c - a)) +
                  " away from the measured " + value(n, a) + "; refused (no jumps)",
              now_);
        return;
      }
    }
  }
  command_ = cmd;
  haveCommand_ = true;
}

void CanMasterCore::chaseCommand() {
  if (!haveCommand_) return;
  // The targets follow the latest command at most one speed-limit step per SYNC: a command
  // that arrives while a tick is late is caught up over the next ticks instead of in one jump.
  // A command further ahead than the following-error window is not a late tick but a command
  // faster than the drive: a fault.
  for (auto& n : nodes_) {
    const double want = command_[n.axis->jointIndex];
    std::int32_t c;
    if (guard_.recovering(n.index)) {
      const double cc =
          std::round((want - n.axis->offset) * n.axis->countsPerUnit * n.axis->direction);
      c = static_cast<std::int32_t>(std::clamp(cc, static_cast<double>(guard_.lowest(n.index)),
                                               static_cast<double>(guard_.highest(n.index))));
    } else {
      c = n.axis->toCounts(want);
    }
    const std::int32_t step = guard_.maxStep(n.index);
    const std::int32_t next = std::clamp(c, n.target - step, n.target + step);
    const double ahead = std::abs(n.axis->fromCounts(c) - n.axis->fromCounts(next));
    if (!std::isfinite(want) || ahead > n.axis->followingError) {
      latch(BackendFault::Other, n.axis->jointIndex,
            who(n) + ": command " + value(n, want) + " is " + value(n, ahead) +
                " ahead of what the speed limit allows (" + value(n, n.axis->maxVelocity) +
                "/s); refused, every axis holds",
            now_);
      return;
    }
    n.target = next;
  }
}

void CanMasterCore::publish(bool newFeedback) {
  bool all = true;
  for (const auto& n : nodes_) all = all && n.haveActual;
  std::lock_guard lock(io_.m);
  if (all && newFeedback) {
    io_.measured.resize(static_cast<Eigen::Index>(nodes_.size()));
    for (const auto& n : nodes_) io_.measured[n.axis->jointIndex] = n.axis->fromCounts(n.actual);
    io_.haveMeasured = true;
    ++io_.status.feedbackSequence;
  }
  io_.stats = stats_;
}

}  // namespace vgt::can
