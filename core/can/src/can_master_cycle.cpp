// CanMasterCore: the cycle of each SYNC. What the control thread asked for, the supervision of
// the cycle that ended, the targets that chase the runtime's command, then SYNC and the RPDOs.

#include "vgt/can/can_master_core.hpp"

#include "master_text.hpp"

#include <algorithm>
#include <cmath>

namespace vgt::can {

using detail::msBetween;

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
      all = all && n.rebased && n.cia402.enabled() && n.nmt == NmtState::Operational;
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
        if (!n.cia402.enabled() || !n.rebased) {
          latch(BackendFault::DriveFault, n.axis->jointIndex,
                who(n) + ": did not reach Operation enabled within " +
                    std::to_string(cfg_.enableTimeoutMs) + " ms (stays in " +
                    driveStateName(n.cia402.state()) +
                    (n.rebased ? "" : ", no consistent feedback") + ")",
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
    const auto goal = phase_ == Phase::Running    ? Cia402Axis::Goal::Operate
                      : phase_ == Phase::Enabling ? Cia402Axis::Goal::Enable
                                                  : Cia402Axis::Goal::Hold;
    const std::uint16_t c = n.cia402.controlword(goal, n.rebased);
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
