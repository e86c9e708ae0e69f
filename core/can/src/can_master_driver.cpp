#include "can_master_driver.hpp"

#include "vgt/can/bus_thread.hpp"
#include "vgt/can/can_device.hpp"

#include <QCanBusDevice>
#include <QCanBusFrame>
#include <QTimer>
#include <QVariant>

#include <algorithm>
#include <cmath>

namespace vgt::can {

using Clock = std::chrono::steady_clock;

CanMaster::CanMaster(const CanConfig& c, BusThread& t, SharedIo& io)
    : cfg_(c), thread_(t), core_(c, io, *this) {}

CanMaster::~CanMaster() = default;

Result<> CanMaster::sendFrame(std::uint32_t id, const std::uint8_t* data, int length) {
  if (!device_) return fail("no device");
  const QByteArray payload(reinterpret_cast<const char*>(data), length);
  if (!device_->writeFrame(QCanBusFrame(id, payload)))
    return fail(device_->errorString().toStdString());
  return {};
}

void CanMaster::sync() {
  if (!syncTimer_) return;
  if (core_.syncRunning() && !syncTimer_->isActive()) syncTimer_->start();
  if (!core_.syncRunning() && syncTimer_->isActive()) syncTimer_->stop();
  const auto due = core_.nextTimerDue();
  if (due == CanMasterCore::Time::max()) {
    sdoTimer_->stop();
    return;
  }
  const auto ms = std::chrono::ceil<std::chrono::milliseconds>(due - Clock::now()).count();
  sdoTimer_->start(static_cast<int>(std::clamp<long long>(ms, 0, 60000)));
}

Result<> CanMaster::open() {
  auto created = createCanDevice(cfg_.plugin, cfg_.interface, thread_.context());
  if (!created) return fail(created.error());
  device_ = *created;
  if (cfg_.setBitrate)
    device_->setConfigurationParameter(QCanBusDevice::BitRateKey, QVariant(cfg_.bitrate));
  if (cfg_.plugin != "virtualcan") {
    // Error frames tell us about bus-off and bus errors on a real controller.
    device_->setConfigurationParameter(
        QCanBusDevice::ErrorFilterKey,
        QVariant::fromValue(QCanBusFrame::FrameErrors(
            QCanBusFrame::BusOffError | QCanBusFrame::BusError | QCanBusFrame::TransceiverError)));
  }
  QObject::connect(device_, &QCanBusDevice::framesReceived, thread_.context(),
                   [this] { onFrames(); });
  QObject::connect(device_, &QCanBusDevice::errorOccurred, thread_.context(),
                   [this](QCanBusDevice::CanBusError e) {
                     if (e == QCanBusDevice::NoError || !device_) return;
                     core_.onBusError("CAN bus error on " + cfg_.interface + ": " +
                                          device_->errorString().toStdString(),
                                      Clock::now());
                     sync();
                   });
  QObject::connect(device_, &QCanBusDevice::stateChanged, thread_.context(),
                   [this](QCanBusDevice::CanBusDeviceState s) {
                     if (s == QCanBusDevice::ConnectedState) {
                       if (cfg_.plugin == "virtualcan") disableNagleOnProcessSockets();
                       core_.onConnected(Clock::now());
                     } else if (s == QCanBusDevice::UnconnectedState && !closing_) {
                       core_.onDeviceLost("CAN interface " + cfg_.interface + " (" + cfg_.plugin +
                                              ") disconnected",
                                          Clock::now());
                     }
                     sync();
                   });
  syncTimer_ = new QTimer(thread_.context());
  syncTimer_->setTimerType(Qt::PreciseTimer);
  syncTimer_->setInterval(std::max(1, static_cast<int>(std::lround(1000.0 / cfg_.controlRateHz))));
  QObject::connect(syncTimer_, &QTimer::timeout, thread_.context(), [this] { onTick(); });
  sdoTimer_ = new QTimer(thread_.context());
  sdoTimer_->setSingleShot(true);
  sdoTimer_->setTimerType(Qt::PreciseTimer);  // a coarse timer may fire 5 % early
  QObject::connect(sdoTimer_, &QTimer::timeout, thread_.context(), [this] {
    core_.onTimers(Clock::now());
    sync();
  });
  core_.opening();
  auto connected = connectCanDevice(*device_, cfg_.interface);
  if (!connected) {
    delete device_;
    device_ = nullptr;
    core_.close();
  }
  return connected;
}

void CanMaster::close() {
  if (!device_) return;
  closing_ = true;
  core_.close();
  syncTimer_->stop();
  sdoTimer_->stop();
  if (device_->state() == QCanBusDevice::ConnectedState) device_->disconnectDevice();
  delete device_;
  device_ = nullptr;
}

void CanMaster::reset() {
  core_.reset(Clock::now());
  sync();
}

void CanMaster::sdo(int node, bool upload, std::uint16_t index, std::uint8_t sub,
                    std::uint32_t value, int size, CanMasterCore::SdoCallback done) {
  core_.sdo(node, upload, index, sub, value, size, std::move(done), Clock::now());
  sync();
}

void CanMaster::onFrames() {
  if (!device_) return;
  const auto now = Clock::now();
  while (device_->framesAvailable()) {
    const QCanBusFrame f = device_->readFrame();
    if (f.frameType() == QCanBusFrame::ErrorFrame) {
      core_.onBusError("CAN error frame: " + device_->interpretErrorFrame(f).toStdString(), now);
      continue;
    }
    if (f.frameType() != QCanBusFrame::DataFrame || f.hasExtendedFrameFormat()) continue;
    const QByteArray p = f.payload();
    core_.onFrame(f.frameId(), reinterpret_cast<const std::uint8_t*>(p.constData()),
                  static_cast<int>(p.size()), now);
  }
  sync();
}

void CanMaster::onTick() {
  core_.tick(Clock::now());
  if (device_ && device_->hasBusStatus() && (core_.stats().syncs % 25) == 0) {
    const auto b = device_->busStatus();
    if (b == QCanBusDevice::CanBusStatus::BusOff)
      core_.onBusError("CAN controller is bus-off", Clock::now());
    else if (b == QCanBusDevice::CanBusStatus::Error)
      core_.onBusError("CAN controller is error passive", Clock::now());
  }
  sync();
}

}  // namespace vgt::can
