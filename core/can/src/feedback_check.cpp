#include "vgt/can/feedback_check.hpp"

#include <cmath>
#include <cstdio>

namespace vgt::can {

namespace {
// Position tolerance beyond speed * elapsed: reception jitter on a loaded host (a TPDO delayed
// by up to this many periods and the next one on time), plus two counts of quantization.
constexpr double kJitterPeriods = 4.0;
constexpr double kToleranceCounts = 2.0;
// Heartbeats: this many more than the producer time allows, over the whole phase, are a
// second producer (a single late-then-prompt pair is one extra).
constexpr double kHeartbeatRateMargin = 1.5;
constexpr std::uint64_t kHeartbeatSlack = 3;
constexpr std::uint64_t kTpdoSurplus = 3;
}  // namespace

void FeedbackCheck::configure(const AxisConfig& axis, double periodSeconds,
                              int heartbeatProducerMs) {
  axis_ = &axis;
  periodS_ = periodSeconds;
  producerMs_ = heartbeatProducerMs;
}

void FeedbackCheck::restart(Time now, std::uint64_t syncsSent) {
  haveLast_ = false;
  since_ = now;
  syncsAtRestart_ = syncsSent;
  tpdos_ = heartbeats_ = 0;
  accepted_ = 0;
}

bool FeedbackCheck::legalTransition(DriveState from, DriveState to) {
  using S = DriveState;
  if (from == to || to == S::Fault || to == S::FaultReactionActive) return true;
  switch (from) {
    case S::NotReadyToSwitchOn:
      return to == S::SwitchOnDisabled;
    case S::FaultReactionActive:
      return false;  // only to Fault
    // A fault clears only to Switch on disabled; a missed TPDO may hide one step of the enable
    // sequence after it, never a drive that is enabled at once.
    case S::Fault:
      return to == S::SwitchOnDisabled || to == S::ReadyToSwitchOn;
    case S::SwitchOnDisabled:
      return to == S::ReadyToSwitchOn || to == S::SwitchedOn || to == S::OperationEnabled;
    case S::ReadyToSwitchOn:
      return to == S::SwitchOnDisabled || to == S::SwitchedOn || to == S::OperationEnabled;
    case S::SwitchedOn:
      return to == S::SwitchOnDisabled || to == S::ReadyToSwitchOn || to == S::OperationEnabled;
    case S::OperationEnabled:
      return to == S::SwitchOnDisabled || to == S::ReadyToSwitchOn || to == S::SwitchedOn ||
             to == S::QuickStopActive;
    case S::QuickStopActive:
      return to == S::SwitchOnDisabled || to == S::OperationEnabled;
  }
  return false;
}

std::string FeedbackCheck::tpdo(int length, std::uint16_t statusword, std::int32_t counts, Time now,
                                std::uint64_t syncsSent) {
  if (length != kTpdoLength) {
    return "TPDO1 of " + std::to_string(length) + " bytes (mapped: " + std::to_string(kTpdoLength) +
           ")";
  }
  // One TPDO1 per SYNC from one node (transmission type 1). Up to kTpdoSurplus may be answers
  // to SYNCs from before restart() still on their way; a second node adds one every SYNC.
  ++tpdos_;
  if (tpdos_ > syncsSent - syncsAtRestart_ + kTpdoSurplus) {
    return std::to_string(tpdos_) + " TPDOs for " + std::to_string(syncsSent - syncsAtRestart_) +
           " SYNCs: a second node answers with this id";
  }
  const DriveState s = decodeStatusword(statusword);
  if (s == DriveState::OperationEnabled && !(statusword & sw::kVoltageEnabled)) {
    return "statusword " + hex(statusword, 4) + " says Operation enabled without voltage";
  }
  if (haveState_ && !legalTransition(lastState_, s)) {
    return std::string("statusword ") + hex(statusword, 4) + ": " + driveStateName(lastState_) +
           " cannot become " + driveStateName(s);
  }
  if (haveLast_) {
    const double elapsed = std::max(0.0, std::chrono::duration<double>(now - lastTime_).count());
    const double allowed =
        axis_->maxVelocity * (elapsed + kJitterPeriods * periodS_) * axis_->countsPerUnit +
        kToleranceCounts;
    const double jump = std::abs(static_cast<double>(counts) - static_cast<double>(lastCounts_));
    if (jump > allowed) {
      char b[160];
      const double unit = axis_->angle ? 180.0 / 3.14159265358979323846 : 1.0;
      std::snprintf(
          b, sizeof b, "position jumps from %.4f to %.4f %s within %.1f ms (at most %.4f possible)",
          axis_->fromCounts(lastCounts_) * unit, axis_->fromCounts(counts) * unit,
          axis_->angle ? "deg" : "in", elapsed * 1000.0, allowed * unit / axis_->countsPerUnit);
      return b;
    }
  }
  haveLast_ = true;
  lastCounts_ = counts;
  lastTime_ = now;
  haveState_ = true;
  lastState_ = s;
  ++accepted_;
  return {};
}

std::string FeedbackCheck::heartbeat(int length, std::uint8_t state, Time now) {
  if (length != 1) return "heartbeat of " + std::to_string(length) + " bytes (expected 1)";
  const auto s = static_cast<NmtState>(state);
  if (s != NmtState::BootUp && s != NmtState::Stopped && s != NmtState::Operational &&
      s != NmtState::PreOperational) {
    return "heartbeat with an invalid NMT state " + hex(state, 2);
  }
  ++heartbeats_;
  const double elapsedMs =
      std::max(0.0, std::chrono::duration<double, std::milli>(now - since_).count());
  const double expected = elapsedMs / producerMs_;
  if (static_cast<double>(heartbeats_) >
      kHeartbeatRateMargin * expected + static_cast<double>(kHeartbeatSlack)) {
    return std::to_string(heartbeats_) + " heartbeats in " +
           std::to_string(static_cast<long long>(elapsedMs)) + " ms at a producer time of " +
           std::to_string(producerMs_) + " ms: a second node answers with this id";
  }
  return {};
}

}  // namespace vgt::can
