// CanMasterCore: what comes in from the bus (TPDO1, heartbeat, EMCY), judged before it is
// believed (FeedbackCheck, then the drive's Cia402Axis), and the supervision of each SYNC cycle.

#include "vgt/can/can_master_core.hpp"

#include "master_text.hpp"

#include <cmath>

namespace vgt::can {

using detail::fixed;
using detail::msBetween;

// --- frames in -----------------------------------------------------------------------------------

void CanMasterCore::onFrame(std::uint32_t id, const std::uint8_t* d, int len, Time now) {
  now_ = now;
  if (id > 0x7FF || len < 0 || len > 8) return;
  const int nodeId = static_cast<int>(id & 0x7F);
  const std::uint32_t function = id & 0x780;
  if (function == 0x580) {
    sdo_.onResponse(nodeId, d, len, now);
    return;
  }
  auto it = nodeOfId_.find(nodeId);
  if (it == nodeOfId_.end()) {
    if (function == 0x180 && nodeId != 0) onUnknownTpdo(nodeId);
    return;
  }
  Node& n = nodes_[it->second];
  if (function == 0x700) {
    onHeartbeat(n, d, len, now);
  } else if (function == 0x080 && nodeId != 0 && len >= 3) {
    onEmcy(n, static_cast<std::uint16_t>(readLe(d, 2)), d[2]);
  } else if (function == 0x180) {
    onTpdo(n, d, len, now);
  }
}

void CanMasterCore::onUnknownTpdo(int nodeId) {
  if (phase_ != Phase::Enabling && phase_ != Phase::Running) return;
  latch(BackendFault::Other, -1,
        "node " + std::to_string(nodeId) + ": TPDO from a node that is not configured (COB-ID " +
            hex(cobTpdo1(nodeId), 3) + ")",
        now_);
}

void CanMasterCore::onHeartbeat(Node& n, const std::uint8_t* d, int len, Time now) {
  if (phase_ == Phase::Idle) return;
  const std::string bad = checks_[n.index].heartbeat(len, len >= 1 ? d[0] : 0, now);
  if (!bad.empty()) {
    latch(BackendFault::DriveFault, n.axis->jointIndex, who(n) + ": " + bad, now);
    return;
  }
  const auto s = static_cast<NmtState>(d[0]);
  n.lastHeartbeat = now;
  const NmtState before = n.nmt;
  n.nmt = s;
  if (phase_ == Phase::Running || phase_ == Phase::Enabling) {
    if (s == NmtState::BootUp) {
      latch(BackendFault::DriveFault, n.axis->jointIndex,
            who(n) + ": drive rebooted (boot-up message)", now);
    } else if (s != NmtState::Operational &&
               (before == NmtState::Operational || phase_ == Phase::Running)) {
      latch(BackendFault::DriveFault, n.axis->jointIndex,
            who(n) + ": drive left NMT operational (now " + nmtStateName(s) + ")", now);
    }
  }
}

void CanMasterCore::onEmcy(Node& n, std::uint16_t code, std::uint8_t reg) {
  ++stats_.emcys;
  if (code == 0) return;  // "error reset or no error": a drive announcing it is healthy again
  n.cia402.noteEmcy(code);
  if (phase_ == Phase::Idle) return;
  latch(BackendFault::Emergency, n.axis->jointIndex,
        who(n) + ": EMCY " + emcyText(code) + " (error register " + hex(reg, 2) + ")", now_);
}

void CanMasterCore::onTpdo(Node& n, const std::uint8_t* d, int len, Time now) {
  ++stats_.tpdos;
  if (phase_ == Phase::Idle || phase_ == Phase::Configuring)
    return;  // PDOs are not mapped yet: not ours
  const std::uint16_t statusword = len >= 2 ? static_cast<std::uint16_t>(readLe(d, 2)) : 0;
  const std::int32_t actual = len >= 6 ? static_cast<std::int32_t>(readLe(d + 2, 4)) : 0;
  const std::string bad = checks_[n.index].tpdo(len, statusword, actual, now, syncsSent_);
  if (!bad.empty()) {
    // Not believed: neither the position nor the state is taken.
    latch(BackendFault::DriveFault, n.axis->jointIndex, who(n) + ": " + bad + "; feedback refused",
          now);
    return;
  }
  const DriveState before = n.cia402.update(statusword);
  n.actual = actual;
  n.haveActual = true;
  if (!n.tpdoThisCycle) {
    n.tpdoThisCycle = true;
    ++tpdosThisCycle_;
  }
  const double pos = n.axis->fromCounts(actual);
  if (phase_ == Phase::Enabling) {
    if (const auto f = n.cia402.checkEnabling(before))
      latch(f->kind, n.axis->jointIndex, who(n) + ": " + f->what, now);
  } else if (phase_ == Phase::Running) {
    const double slack = n.axis->followingError;
    if (!guard_.recovering(n.index) &&
        (pos < n.axis->minPosition - slack || pos > n.axis->maxPosition + slack)) {
      latchOutside(n, pos, outsideMessage(n, pos) + " (" + who(n) + ")", now);
    } else if (const auto f = n.cia402.checkRunning()) {
      // A following error names where the drive is and where it was sent.
      const std::string where =
          f->kind == BackendFault::FollowingError
              ? " at " + value(n, pos) + " (target " + value(n, n.axis->fromCounts(n.target)) + ")"
              : std::string();
      latch(f->kind, n.axis->jointIndex, who(n) + ": " + f->what + where, now);
    }
  }
  // Publish as soon as every drive has answered this SYNC: the freshest data, once a cycle.
  if (tpdosThisCycle_ == static_cast<int>(nodes_.size())) publish(true);
}

void CanMasterCore::supervise(Time now, bool late) {
  const double periodMs = 1000.0 / cfg_.controlRateHz;
  int missingAll = 0;
  for (auto& n : nodes_) {
    if (n.tpdoThisCycle)
      n.missingCycles = 0;
    else if (!late)
      ++n.missingCycles;
    if (n.missingCycles >= cfg_.feedbackMissingCycles) ++missingAll;
  }
  if (latched_) return;
  // As many late ticks in a row as make missing feedback a fault: the drives have gone as long
  // without a fresh set-point.
  if (lateRun_ >= cfg_.feedbackMissingCycles) {
    latch(BackendFault::Other, -1,
          "the bus thread is late: " + std::to_string(lateRun_) +
              " SYNC ticks in a row more than two periods apart (longest gap " +
              fixed(stats_.maxSyncGapMs, 0) + " ms)",
          now);
    return;
  }
  if (missingAll == static_cast<int>(nodes_.size()) && nodes_.size() > 1) {
    latch(BackendFault::BusError, -1,
          "bus silent: no feedback from any drive for " +
              std::to_string(cfg_.feedbackMissingCycles) + " cycles (" +
              fixed(cfg_.feedbackMissingCycles * periodMs, 0) + " ms)",
          now);
    return;
  }
  for (auto& n : nodes_) {
    const double silent = msBetween(n.lastHeartbeat, now);
    if (silent > cfg_.heartbeatTimeoutMs) {
      latch(BackendFault::HeartbeatTimeout, n.axis->jointIndex,
            who(n) + ": heartbeat lost for " + fixed(silent, 0) + " ms (timeout " +
                std::to_string(cfg_.heartbeatTimeoutMs) + " ms)",
            now);
      return;
    }
    if (n.missingCycles >= cfg_.feedbackMissingCycles) {
      latch(BackendFault::FeedbackMissing, n.axis->jointIndex,
            who(n) + ": no feedback (TPDO) for " + std::to_string(n.missingCycles) + " cycles (" +
                fixed(n.missingCycles * periodMs, 0) + " ms)",
            now);
      return;
    }
    if (phase_ == Phase::Running && n.tpdoThisCycle) {
      const double err = std::abs(n.axis->fromCounts(n.actual) - n.axis->fromCounts(n.target));
      n.followCycles = err > n.axis->followingError ? n.followCycles + 1 : 0;
      if (n.followCycles >= cfg_.followingErrorCycles) {
        latch(BackendFault::FollowingError, n.axis->jointIndex,
              who(n) + ": following error " + value(n, err) + " (window " +
                  value(n, n.axis->followingError) + ") at " +
                  value(n, n.axis->fromCounts(n.actual)) + ", commanded " +
                  value(n, n.axis->fromCounts(n.target)),
              now);
        return;
      }
    }
  }
}

}  // namespace vgt::can
