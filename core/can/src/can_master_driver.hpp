#pragma once
// The Qt side of the CAN master: a QCanBusDevice and the SYNC and SDO timers on the bus thread,
// feeding CanMasterCore, which holds every protocol decision. Nothing here decides anything
// about targets or faults; it only moves frames and time.

#include "vgt/can/can_master_core.hpp"

#include <QObject>

#include <memory>
#include <string>

class QCanBusDevice;
class QTimer;

namespace vgt::can {

class BusThread;

class CanMaster final : public FrameSink {
 public:
  CanMaster(const CanConfig& config, BusThread& thread, SharedIo& io);
  ~CanMaster() override;

  // --- called on the bus thread ----------------------------------------------------------------
  Result<> open();
  void close();
  void reset();
  void sdo(int node, bool upload, std::uint16_t index, std::uint8_t sub, std::uint32_t value,
           int size, CanMasterCore::SdoCallback done);

  Result<> sendFrame(std::uint32_t id, const std::uint8_t* data, int length) override;

 private:
  // After every call into the core: the timers follow what it wants.
  void sync();
  void onFrames();
  void onTick();

  const CanConfig& cfg_;
  BusThread& thread_;
  CanMasterCore core_;
  QCanBusDevice* device_ = nullptr;
  QTimer* syncTimer_ = nullptr;
  QTimer* sdoTimer_ = nullptr;
  bool closing_ = false;
};

}  // namespace vgt::can
