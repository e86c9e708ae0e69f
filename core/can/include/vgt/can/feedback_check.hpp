#pragma once
// Acceptance of what one drive reports (TPDO1 and heartbeat) before the CAN master believes it.
// A TPDO1 is accepted only with the exact mapped length, a statusword whose CiA 402 state can
// follow the previous one, and a position no further from the last accepted one than the
// drive's speed allows over the time between them (plus a tolerance). More TPDOs than SYNCs, or
// heartbeats faster than the producer time allows, mean a second node answers with the same id.
// Pure logic on (bytes, time): no Qt, no I/O.

#include "vgt/can/can_config.hpp"
#include "vgt/can/canopen.hpp"

#include <chrono>
#include <cstdint>
#include <string>

namespace vgt::can {

class FeedbackCheck {
 public:
  using Time = std::chrono::steady_clock::time_point;
  static constexpr int kTpdoLength = 6;  // statusword (2) + position actual (4)

  void configure(const AxisConfig& axis, double periodSeconds, int heartbeatProducerMs);
  // A new phase (enable sequence): forget the position reference and the frame counts.
  void restart(Time now, std::uint64_t syncsSent);

  // Empty if accepted; otherwise the reason (the caller names the node). `syncsSent` is the
  // number of SYNCs the master has sent so far.
  std::string tpdo(int length, std::uint16_t statusword, std::int32_t counts, Time now,
                   std::uint64_t syncsSent);
  std::string heartbeat(int length, std::uint8_t state, Time now);

  // Accepted TPDOs since restart() (a position seen twice consistently is a usable reference).
  int acceptedSinceRestart() const { return accepted_; }
  bool haveState() const { return haveState_; }

  static bool legalTransition(DriveState from, DriveState to);

 private:
  const AxisConfig* axis_ = nullptr;
  double periodS_ = 0.004;
  int producerMs_ = 20;
  bool haveLast_ = false, haveState_ = false;
  std::int32_t lastCounts_ = 0;
  Time lastTime_{};
  DriveState lastState_ = DriveState::NotReadyToSwitchOn;
  Time since_{};
  std::uint64_t syncsAtRestart_ = 0, tpdos_ = 0, heartbeats_ = 0;
  int accepted_ = 0;
};

}  // namespace vgt::can
