#pragma once
// One emulated CANopen node: a CiA 402 drive with its object dictionary, NMT state, expedited
// SDO server, RPDO1/TPDO1 as mapped over SDO, the device state machine and cyclic synchronous
// position with a servo model (vgt::ActuatorServo). No Qt and no bus: frames come in as bytes
// and go out through a function; the bus side (EmulatorBus) decides what reaches the wire.

#include "fault_injection.hpp"
#include "vgt/can/can_config.hpp"
#include "vgt/can/canopen.hpp"
#include "vgt/can/drive_emulator.hpp"
#include "vgt/hardware/actuator_servo.hpp"

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>

namespace vgt::can::emulator {

class EmulatedDrive {
 public:
  using Send = std::function<void(std::uint32_t id, const std::uint8_t* data, int length)>;

  struct Tpdo {
    std::uint32_t cob = 0;
    std::array<std::uint8_t, 8> data{};
    int length = 0;
  };

  // `position`: where the actuator is at power-up (core units).
  EmulatedDrive(const AxisConfig& axis, double position, Send send);

  int id() const { return id_; }
  NmtState nmt() const { return nmt_; }
  bool enabled() const { return state_ == DriveState::OperationEnabled; }
  NodeConditions& conditions() { return conditions_; }
  void setEnableDelay(int ms) { enableDelay_ = std::chrono::milliseconds(ms); }

  // Boot-up message, and the heartbeat from now on.
  void boot(Clock::time_point now);
  void onNmt(NmtCommand command, Clock::time_point now);
  void onSdo(const std::uint8_t* data, int length);
  // True if `id` is this node's RPDO1 and was taken.
  bool onRpdo(std::uint32_t id, const std::uint8_t* data, int length);
  // The servo moves over the interval that ended, the pending RPDO applies, and the TPDO1 with
  // the state after this SYNC is returned when its transmission type says so.
  std::optional<Tpdo> onSync(Clock::time_point now);
  void countTpdo() { ++tpdos_; }
  // An enabled drive that stops hearing SYNC has lost its master: it stops where it is.
  void superviseSync(Clock::time_point now);
  // True when a heartbeat is due now (the next one is scheduled).
  bool heartbeatDue(Clock::time_point now);

  // Injected: the drive enters Fault, with an EMCY first if `emcy` (a real drive sends one).
  void fault(std::uint16_t code, bool emcy);
  void sendEmcy(std::uint16_t code, std::uint8_t errorRegister);

  DriveEmulator::NodeSnapshot snapshot() const;

 private:
  struct OdEntry {
    std::uint32_t value = 0;
    std::uint8_t size = 1;  // bytes
    bool writable = false;
    bool rxMappable = false;  // may go in an RPDO
    bool txMappable = false;  // may go in a TPDO
  };

  // --- object dictionary
  void def(std::uint16_t index, std::uint8_t sub, std::uint32_t v, std::uint8_t size, bool w,
           bool rx = false, bool tx = false);
  std::uint32_t get(std::uint16_t index, std::uint8_t sub) const;
  void set(std::uint16_t index, std::uint8_t sub, std::uint32_t v);
  void resetApplication();
  void resetCommunication();

  // --- SDO server
  std::uint32_t check(std::uint16_t index, std::uint8_t sub) const;
  std::uint32_t download(const sdo::Message& m);
  std::uint32_t checkMapping(std::uint16_t mapIndex, std::uint32_t count) const;

  // --- CiA 402 and the servo
  void applyRpdo();
  void onControlword();
  void enterEnabled();
  // Enable operation asked: Operation enabled once it has been asked for enableDelay_.
  void askEnabled();
  void loseMaster();
  void updateStatusword();
  void servo(std::int64_t dtNs, Clock::time_point now);
  double countsOf() const;

  const AxisConfig* axis_;
  int id_;
  Send send_;
  std::map<std::uint32_t, OdEntry> od_;
  NmtState nmt_ = NmtState::BootUp;
  DriveState state_ = DriveState::NotReadyToSwitchOn;
  ActuatorServo servo_;  // the physical actuator, core units (the sim backend's model)
  bool prevResetBit_ = false;
  bool haveLastSync_ = false;
  Clock::time_point lastSync_{};
  Clock::time_point nextHeartbeat_ = kNever;
  bool rpdoPending_ = false;
  std::array<std::uint8_t, 8> rpdo_{};
  int rpdoLength_ = 0;
  std::uint32_t syncCount_ = 0;
  NodeConditions conditions_;
  std::chrono::milliseconds enableDelay_{0};
  Clock::time_point enableAskedAt_ = kNever;  // kNever: not being asked
  // records for the tests
  bool anyTarget_ = false;
  double minTarget_ = 0.0, maxTarget_ = 0.0, maxEnableJump_ = 0.0;
  std::uint64_t syncs_ = 0, rpdos_ = 0, tpdos_ = 0, enables_ = 0;
};

}  // namespace vgt::can::emulator
