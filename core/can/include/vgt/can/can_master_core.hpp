#pragma once
// The CANopen master: NMT, SYNC, supervision and the RPDO/TPDO flow of every drive, separated
// from I/O: frames come in as (id, bytes, time), the SYNC is tick(time), and every frame goes out
// through a FrameSink. It uses the SdoClient, a DriveConfigurator (the SDO configuration of each
// drive) and one Cia402Axis per drive (its device state machine). The Qt driver on the bus
// thread (can_master_driver.cpp) feeds it from a QCanBusDevice and QTimers; the fuzz harness
// feeds it in virtual time. Every 0x607A target passes TargetGuard before it reaches the sink.

#include "vgt/can/can_config.hpp"
#include "vgt/can/canopen.hpp"
#include "vgt/can/cia402_axis.hpp"
#include "vgt/can/drive_configurator.hpp"
#include "vgt/can/feedback_check.hpp"
#include "vgt/can/master_io.hpp"
#include "vgt/can/sdo_client.hpp"
#include "vgt/can/target_guard.hpp"
#include "vgt/result.hpp"

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace vgt::can {

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  // Fails, with the reason, if the frame could not be queued for the bus.
  virtual Result<> sendFrame(std::uint32_t id, const std::uint8_t* data, int length) = 0;
};

class CanMasterCore {
 public:
  using Clock = std::chrono::steady_clock;
  using Time = Clock::time_point;
  using SdoCallback = SdoClient::Done;

  CanMasterCore(const CanConfig& config, SharedIo& io, FrameSink& sink);

  // The device is being opened: the backend shows Connecting.
  void opening() { setState(BackendState::Connecting); }
  // The device is connected: configure every drive, then NMT start and enable.
  void onConnected(Time now);
  // The device went away, or reported an error (bus-off, error frame): a latched bus fault.
  void onDeviceLost(const std::string& why, Time now);
  void onBusError(const std::string& why, Time now);
  // Every frame read from the bus (standard 11-bit data frames).
  void onFrame(std::uint32_t id, const std::uint8_t* data, int length, Time now);
  // The SYNC period has elapsed.
  void tick(Time now);
  // SDO deadlines: call onTimers once nextTimerDue() has passed.
  void onTimers(Time now);
  Time nextTimerDue() const { return sdo_.nextDue(); }
  // Whether the driver should run the SYNC timer.
  bool syncRunning() const { return syncRunning_; }
  // The operator's reset: fault reset and the enable sequence again, or the whole configuration.
  void reset(Time now);
  // Leaves the drives holding: quick stop, then NMT stop.
  void close();
  // Diagnostics SDO (any node id). Writes that would bypass TargetGuard are refused.
  void sdo(int node, bool upload, std::uint16_t index, std::uint8_t sub, std::uint32_t value,
           int size, SdoCallback done, Time now);

  const CanBackend::Stats& stats() const { return stats_; }

 private:
  enum class Phase { Idle, Configuring, Enabling, Running, Fault };
  struct Node {
    const AxisConfig* axis = nullptr;
    std::size_t index = 0;  // into nodes_, guard_ and checks_
    int id = 0;
    bool configured = false;
    NmtState nmt = NmtState::PreOperational;
    Time lastHeartbeat{};
    Cia402Axis cia402;
    std::int32_t actual = 0;
    bool haveActual = false;
    bool tpdoThisCycle = false;
    bool rebased = false;  // the target reference was taken from validated feedback this phase
    int missingCycles = 0;
    std::int32_t target = 0;  // what the RPDO carries: always the guard's last admitted target
    int followCycles = 0;
  };

  std::string who(const Node& n) const;
  static std::string value(const Node& n, double core);

  bool send(std::uint32_t id, const std::uint8_t* data, int length);
  bool sendNmt(NmtCommand c, int node);
  // The one path of every RPDO: the guard admits the target, or the master faults and sends
  // the last admitted one.
  void sendRpdo(Node& n, std::uint16_t controlword, std::int32_t target);
  // Sets n.target from validated feedback (rebase) or refuses with a fault. True if set.
  bool rebaseTarget(Node& n, Time now);
  bool recoveryPermitted(const Node& n);
  void publishRecovery();

  void onHeartbeat(Node& n, const std::uint8_t* d, int len, Time now);
  void onEmcy(Node& n, std::uint16_t code, std::uint8_t reg);
  void onTpdo(Node& n, const std::uint8_t* d, int len, Time now);
  void onUnknownTpdo(int nodeId);

  void startConfiguration(Time now);
  void onConfigStep(Node& n, const DriveConfigurator::Step& step, const Result<std::uint32_t>& r,
                    Time now);
  void failConfiguration(Node& n, const std::string& why);
  void startNodes(Time now);
  void beginEnable(Time now);
  void latch(BackendFault f, int joint, const std::string& message, Time now);
  // The latch for a drive measured outside its limits: also publishes that position
  // (BackendStatus::faultPosition).
  void latchOutside(const Node& n, double pos, const std::string& message, Time now);
  void setState(BackendState s);
  void applyCommand(const JointVector& cmd);
  void chaseCommand();
  void supervise(Time now, bool late);
  void publish(bool newFeedback);
  std::string outsideMessage(const Node& n, double pos) const;

  const CanConfig& cfg_;
  SharedIo& io_;
  FrameSink& sink_;
  SdoClient sdo_;
  DriveConfigurator configurator_;
  TargetGuard guard_;
  std::vector<FeedbackCheck> checks_;
  std::vector<Node> nodes_;
  std::map<int, std::size_t> nodeOfId_;
  JointVector command_;  // the runtime's latest command, which the targets chase
  bool haveCommand_ = false;
  bool connected_ = false, latched_ = false, firstCommand_ = false, syncRunning_ = false;
  Phase phase_ = Phase::Idle;
  int nodesConfigured_ = 0, tpdosThisCycle_ = 0, lateRun_ = 0;
  std::uint64_t syncsInPhase_ = 0, syncsSent_ = 0;
  Time enableDeadline_{}, lastTick_{};
  Time now_{};  // the time of the event being handled: every decision uses it, never a clock
  CanBackend::Stats stats_;
};

}  // namespace vgt::can
