#include "emulator_bus.hpp"

#include "vgt/can/bus_thread.hpp"
#include "vgt/can/can_device.hpp"

#include <QCanBusDevice>
#include <QCanBusFrame>
#include <QTimer>

namespace vgt::can::emulator {

EmulatorBus::EmulatorBus(const CanConfig& c, const JointVector& start, BusThread& t)
    : cfg_(c), thread_(t), rng_(12345) {
  drives_.reserve(cfg_.axes.size());
  for (const auto& a : cfg_.axes)
    drives_.emplace_back(
        a, start[a.jointIndex],
        [this](std::uint32_t id, const std::uint8_t* d, int len) { send(id, d, len); });
}

Result<> EmulatorBus::open() {
  auto created = createCanDevice(cfg_.plugin, cfg_.interface, thread_.context());
  if (!created) return fail(created.error());
  device_ = *created;
  QObject::connect(device_, &QCanBusDevice::framesReceived, thread_.context(),
                   [this] { onFrames(); });
  QObject::connect(device_, &QCanBusDevice::stateChanged, thread_.context(),
                   [this](QCanBusDevice::CanBusDeviceState s) {
                     if (s == QCanBusDevice::ConnectedState) {
                       if (cfg_.plugin == "virtualcan") disableNagleOnProcessSockets();
                       boot();
                     }
                     connected_ = s == QCanBusDevice::ConnectedState;
                   });
  housekeeping_ = new QTimer(thread_.context());
  housekeeping_->setTimerType(Qt::PreciseTimer);
  housekeeping_->setInterval(1);
  QObject::connect(housekeeping_, &QTimer::timeout, thread_.context(), [this] { housekeeping(); });
  return connectCanDevice(*device_, cfg_.interface);
}

void EmulatorBus::close() {
  if (housekeeping_) housekeeping_->stop();
  if (device_) {
    if (device_->state() == QCanBusDevice::ConnectedState) device_->disconnectDevice();
    delete device_;
    device_ = nullptr;
  }
  connected_ = false;
}

// --- frames --------------------------------------------------------------------------------------

void EmulatorBus::send(std::uint32_t id, const QByteArray& payload) {
  if (!device_ || !connected_ || silent(Clock::now())) return;
  device_->writeFrame(QCanBusFrame(id, payload));
}

void EmulatorBus::send(std::uint32_t id, const std::uint8_t* data, int len) {
  send(id, QByteArray(reinterpret_cast<const char*>(data), len));
}

void EmulatorBus::boot() {
  const auto now = Clock::now();
  for (auto& d : drives_) d.boot(now);
  housekeeping_->start();
}

void EmulatorBus::onFrames() {
  if (!device_) return;
  const auto now = Clock::now();
  while (device_->framesAvailable()) {
    const QCanBusFrame f = device_->readFrame();
    if (f.frameType() != QCanBusFrame::DataFrame || f.hasExtendedFrameFormat()) continue;
    if (silent(now)) continue;  // a cut bus: nothing arrives either
    const std::uint32_t id = f.frameId();
    const QByteArray p = f.payload();
    const auto* d = reinterpret_cast<const std::uint8_t*>(p.constData());
    const int len = static_cast<int>(p.size());
    if (id == kCobNmt) {
      if (len >= 2)
        for (auto& drive : drives_)
          if (d[1] == 0 || d[1] == drive.id()) drive.onNmt(static_cast<NmtCommand>(d[0]), now);
    } else if (id == kCobSync) {
      onSync(now);
    } else {
      for (auto& drive : drives_) {
        if (id == cobSdoRx(drive.id()))
          drive.onSdo(d, len);
        else
          drive.onRpdo(id, d, len);
      }
    }
  }
}

void EmulatorBus::onSync(Clock::time_point now) {
  for (auto& drive : drives_) {
    const auto tpdo = drive.onSync(now);
    if (!tpdo) continue;
    const NodeConditions& c = drive.conditions();
    if (c.dropFraction > 0.0 &&
        std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < c.dropFraction)
      continue;
    const QByteArray payload(reinterpret_cast<const char*>(tpdo->data.data()), tpdo->length);
    drive.countTpdo();
    if (c.lateMs > 0) {
      late_.push_back({now + std::chrono::milliseconds(c.lateMs), tpdo->cob, payload});
      continue;
    }
    send(tpdo->cob, payload);
  }
}

// --- time: heartbeats, late frames, injected faults ----------------------------------------------

void EmulatorBus::housekeeping() {
  const auto now = Clock::now();
  // New virtualcan connections (a master connecting to a server this process hosts) get
  // TCP_NODELAY too; checking twice a second is plenty.
  if (cfg_.plugin == "virtualcan" && now >= nextNagleCheck_) {
    disableNagleOnProcessSockets();
    nextNagleCheck_ = now + std::chrono::milliseconds(500);
  }
  applyDue(now);
  while (!late_.empty() && late_.front().due <= now) {
    send(late_.front().cob, late_.front().payload);
    late_.pop_front();
  }
  for (auto& drive : drives_) drive.superviseSync(now);
  for (auto& drive : drives_) {
    if (!drive.heartbeatDue(now)) continue;
    if (now < drive.conditions().heartbeatLostUntil) continue;
    const auto s = static_cast<std::uint8_t>(drive.nmt());
    send(cobHeartbeat(drive.id()), &s, 1);
  }
}

void EmulatorBus::inject(const Injection& i) {
  faults_.add(i);
  applyDue(Clock::now());
}

void EmulatorBus::applyDue(Clock::time_point now) {
  faults_.takeDue(
      now, [this](int node) { return node == 0 ? allEnabled() : nodeEnabled(node); },
      [this, now](const Injection& i) { apply(i, now); });
}

bool EmulatorBus::nodeEnabled(int id) const {
  for (const auto& d : drives_)
    if (d.id() == id) return d.enabled();
  return false;
}

bool EmulatorBus::allEnabled() const {
  for (const auto& d : drives_)
    if (!d.enabled()) return false;
  return !drives_.empty();
}

void EmulatorBus::apply(const Injection& i, Clock::time_point now) {
  injectionTime_ = now;
  if (i.kind == InjectionKind::BusSilence) {
    silentUntil_ = after(now, i.durationS);
    return;
  }
  for (auto& d : drives_) {
    if (i.node != 0 && i.node != d.id()) continue;
    switch (i.kind) {
      case InjectionKind::HeartbeatLoss:
        d.conditions().heartbeatLostUntil = after(now, i.durationS);
        break;
      case InjectionKind::Stuck:
        d.conditions().stuckUntil = after(now, i.durationS);
        break;
      case InjectionKind::Emcy:
        d.sendEmcy(i.code, 0x01);
        break;
      case InjectionKind::DriveFault:
        d.fault(i.code, i.emcy);
        break;
      case InjectionKind::BusSilence:
        break;
    }
  }
}

void EmulatorBus::setDrop(int node, double f) {
  if (f > 0.0) injectionTime_ = Clock::now();
  for (auto& d : drives_)
    if (node == 0 || d.id() == node) d.conditions().dropFraction = f;
}

void EmulatorBus::setLate(int node, int ms) {
  if (ms > 0) injectionTime_ = Clock::now();
  for (auto& d : drives_)
    if (node == 0 || d.id() == node) d.conditions().lateMs = ms;
}

void EmulatorBus::setEnableDelay(int node, int ms) {
  for (auto& d : drives_)
    if (node == 0 || d.id() == node) d.setEnableDelay(ms);
}

void EmulatorBus::clearFaults() {
  faults_.clear();
  silentUntil_ = Clock::time_point{};
  for (auto& d : drives_) d.conditions() = NodeConditions{};
}

std::vector<DriveEmulator::NodeSnapshot> EmulatorBus::snapshot() const {
  std::vector<DriveEmulator::NodeSnapshot> out;
  for (const auto& d : drives_) out.push_back(d.snapshot());
  return out;
}

}  // namespace vgt::can::emulator
