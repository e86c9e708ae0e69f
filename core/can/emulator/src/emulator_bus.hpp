#pragma once
// The bus side of the drive emulator, on its bus thread: the QCanBusDevice, the frames in and
// out of the emulated drives, heartbeats, and the injected faults of the bus (silence, dropped
// or late TPDOs) and of the drives.

#include "emulated_drive.hpp"
#include "fault_injection.hpp"
#include "vgt/can/can_config.hpp"
#include "vgt/can/drive_emulator.hpp"
#include "vgt/result.hpp"

#include <QByteArray>

#include <deque>
#include <random>
#include <vector>

class QCanBusDevice;
class QTimer;

namespace vgt::can {
class BusThread;
}

namespace vgt::can::emulator {

class EmulatorBus {
 public:
  EmulatorBus(const CanConfig& config, const JointVector& start, BusThread& thread);

  Result<> open();
  void close();
  bool connected() const { return connected_; }

  void inject(const Injection& i);
  void setDrop(int node, double fraction);
  void setLate(int node, int ms);
  void setEnableDelay(int node, int ms);
  void clearFaults();

  std::vector<DriveEmulator::NodeSnapshot> snapshot() const;
  Clock::time_point injectionTime() const { return injectionTime_; }
  bool allEnabled() const;

 private:
  bool silent(Clock::time_point now) const { return now < silentUntil_; }
  void send(std::uint32_t id, const QByteArray& payload);
  void send(std::uint32_t id, const std::uint8_t* data, int length);
  void boot();
  void onFrames();
  void onSync(Clock::time_point now);
  void housekeeping();
  void applyDue(Clock::time_point now);
  bool nodeEnabled(int id) const;
  void apply(const Injection& i, Clock::time_point now);

  struct LateFrame {
    Clock::time_point due;
    std::uint32_t cob;
    QByteArray payload;
  };

  const CanConfig& cfg_;
  BusThread& thread_;
  std::vector<EmulatedDrive> drives_;
  QCanBusDevice* device_ = nullptr;
  QTimer* housekeeping_ = nullptr;
  bool connected_ = false;
  FaultSchedule faults_;
  std::deque<LateFrame> late_;
  Clock::time_point silentUntil_{}, injectionTime_{}, nextNagleCheck_{};
  std::mt19937 rng_;
};

}  // namespace vgt::can::emulator
