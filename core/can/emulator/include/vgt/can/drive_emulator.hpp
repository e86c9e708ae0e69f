#pragma once
// Emulated CiA 402 drives on a CAN bus: one CANopen node per actuator, as vgt-drive-sim runs
// them and as the tests run them in-process. A test tool, in its own library (vgt_can_emulator),
// not in the product's. Each node has the NMT state machine, an expedited SDO server for the
// objects the master uses, a heartbeat producer, TPDO1 on SYNC and RPDO1 with the PDO mapping
// written over SDO, the CiA 402 state machine and cyclic synchronous position mode with a servo
// model: rate limit, first-order lag, quantization to whole encoder counts. Faults can be
// injected to exercise the master's supervision.
//
// The emulator runs on its own Qt thread; every public method may be called from any thread.

#include "vgt/can/can_config.hpp"
#include "vgt/can/canopen.hpp"
#include "vgt/result.hpp"

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace vgt::can {

class BusThread;
namespace emulator {
class EmulatorBus;
}

class DriveEmulator {
 public:
  using Clock = std::chrono::steady_clock;

  // `start` holds one position per real joint (core units), where the actuators are at power-up.
  DriveEmulator(CanConfig config, const JointVector& start);
  ~DriveEmulator();
  DriveEmulator(const DriveEmulator&) = delete;
  DriveEmulator& operator=(const DriveEmulator&) = delete;

  // Connects to config.plugin / config.interface; the nodes boot (boot-up message) once the
  // device is connected. Waits up to timeoutMs for the connection.
  Result<> start(int timeoutMs = 3000);
  void stop();

  // --- fault injection. `afterS` counts from the moment the node is Operation enabled (or from
  // the call if it already is); node 0 means every node. A duration < 0 lasts until clearFaults().
  void injectHeartbeatLoss(int node, double afterS, double durationS = -1.0);
  // The drive enters Fault; with `emcy` it sends an EMCY with `code` first (a real drive does).
  void injectDriveFault(int node, double afterS, std::uint16_t code = 0x2310, bool emcy = true);
  // An EMCY alone (e.g. an over-temperature warning); the drive stays enabled.
  void injectEmcy(int node, double afterS, std::uint16_t code = 0x4210);
  // The actuator stops moving (a jammed screw): the master must see a following error.
  void injectStuck(int node, double afterS, double durationS = -1.0);
  // Drops this fraction of the node's TPDOs (1 = all).
  void setDropTpdo(int node, double fraction);
  // Delays the node's TPDOs by delayMs.
  void setLateTpdo(int node, int delayMs);
  // The node reaches Operation enabled only after the enable command has held for delayMs, as
  // a drive that first releases its brake (node 0: every node). Not a fault: clearFaults keeps it.
  void setEnableDelay(int node, int delayMs);
  // No node sends anything (nor listens) for the duration: a cut bus.
  void injectBusSilence(double afterS, double durationS = -1.0);
  // Ends every injected condition (a drive in Fault still needs its fault reset).
  void clearFaults();

  struct NodeSnapshot {
    int nodeId = 0;
    NmtState nmt = NmtState::BootUp;
    DriveState state = DriveState::NotReadyToSwitchOn;
    std::int8_t mode = 0;
    std::int32_t actual = 0, target = 0;
    double position = 0.0;  // core units
    // Every target the drive applied while Operation enabled, as bounds, in core units.
    double minTarget = 0.0, maxTarget = 0.0;
    bool anyTarget = false;
    // Largest |target - actual| when the drive entered Operation enabled (a jump, if not 0).
    double maxEnableJump = 0.0;
    std::uint64_t syncs = 0, rpdos = 0, tpdos = 0, enables = 0;
  };
  std::vector<NodeSnapshot> snapshot() const;
  // When the last injected fault took effect (steady clock); epoch if none has yet.
  Clock::time_point injectionTime() const;
  // True when every node is Operation enabled.
  bool allEnabled() const;

  const CanConfig& config() const { return config_; }

 private:
  CanConfig config_;
  JointVector start_;
  std::unique_ptr<BusThread> thread_;
  emulator::EmulatorBus* bus_ = nullptr;  // lives on thread_
};

}  // namespace vgt::can
