#include "bus_tap.hpp"

#include "can_test_support.hpp"

#include "vgt/can/bus_thread.hpp"
#include "vgt/can/can_config.hpp"
#include "vgt/can/canopen.hpp"

#include <QCanBus>
#include <QCanBusDevice>
#include <QCanBusFrame>

#include <cmath>
#include <future>
#include <sstream>

namespace vgt::can::test {

BusTap::BusTap(const std::string& interface)
    : interface_(interface), thread_(std::make_unique<BusThread>("vgt-test-tap")) {
  // As the bus threads it listens to: it must see every frame and answer right after a SYNC.
  if (testRealtimePriority() > 0) thread_->setRealtimePriority(testRealtimePriority());
}

BusTap::~BusTap() {
  thread_->call([this] {
    for (QCanBusDevice* d : {listener_, attacker_}) {
      if (!d) continue;
      d->disconnectDevice();
      delete d;
    }
    listener_ = attacker_ = nullptr;
  });
}

bool BusTap::start(std::string* error) {
  // Shared with the signal handlers, which outlive this call.
  auto connected = std::make_shared<std::promise<bool>>();
  auto pending = std::make_shared<int>(2);
  auto done = connected->get_future();
  bool ok = true;
  thread_->call([&] {
    for (QCanBusDevice** slot : {&listener_, &attacker_}) {
      QString err;
      QCanBusDevice* d =
          QCanBus::instance()->createDevice("virtualcan", QString::fromStdString(interface_), &err);
      if (!d) {
        if (error) *error = err.toStdString();
        ok = false;
        return;
      }
      d->setParent(thread_->context());
      *slot = d;
      QObject::connect(d, &QCanBusDevice::stateChanged, thread_->context(),
                       [connected, pending](QCanBusDevice::CanBusDeviceState s) {
                         if (s == QCanBusDevice::ConnectedState && --*pending == 0)
                           connected->set_value(true);
                       });
    }
    QObject::connect(listener_, &QCanBusDevice::framesReceived, thread_->context(), [this] {
      std::vector<TapFrame> out;
      while (listener_->framesAvailable()) {
        const QCanBusFrame f = listener_->readFrame();
        if (f.frameType() != QCanBusFrame::DataFrame) continue;
        TapFrame t{f.frameId(), f.payload(), std::chrono::steady_clock::now()};
        Reaction r;
        {
          std::lock_guard lock(mutex_);
          frames_.push_back(t);
          r = reaction_;
        }
        if (r) r(t, out);
      }
      for (const auto& f : out) {
        attacker_->writeFrame(QCanBusFrame(f.id, f.payload));
        std::lock_guard lock(mutex_);
        ++sent_;
      }
    });
    listener_->connectDevice();
    attacker_->connectDevice();
  });
  if (!ok) return false;
  if (done.wait_for(std::chrono::seconds(5)) != std::future_status::ready || !done.get()) {
    if (error && error->empty()) *error = "tap devices did not connect";
    return false;
  }
  disableNagleOnProcessSockets();
  return true;
}

std::vector<TapFrame> BusTap::frames() const {
  std::lock_guard lock(mutex_);
  return frames_;
}

void BusTap::setReaction(Reaction r) {
  std::lock_guard lock(mutex_);
  reaction_ = std::move(r);
}

void BusTap::send(std::vector<TapFrame> frames) {
  thread_->post([this, frames = std::move(frames)] {
    for (const auto& f : frames) {
      attacker_->writeFrame(QCanBusFrame(f.id, f.payload));
      std::lock_guard lock(mutex_);
      ++sent_;
    }
  });
}

std::uint64_t BusTap::sent() const {
  std::lock_guard lock(mutex_);
  return sent_;
}

std::int32_t countsOf(const AxisConfig& a, double position) {
  return static_cast<std::int32_t>(
      std::lround((position - a.offset) * a.countsPerUnit * a.direction));
}

TapFrame tpdo1(int node, std::uint16_t statusword, std::int32_t counts) {
  std::uint8_t b[6];
  writeLe(b, statusword, 2);
  writeLe(b + 2, static_cast<std::uint32_t>(counts), 4);
  return {cobTpdo1(node), QByteArray(reinterpret_cast<const char*>(b), 6), {}};
}

TapFrame heartbeat(int node, std::uint8_t state) {
  return {cobHeartbeat(node), QByteArray(1, static_cast<char>(state)), {}};
}

namespace {
double positionOf(const AxisConfig& a, std::int32_t counts) {
  return a.offset +
         static_cast<double>(a.direction) * static_cast<double>(counts) / a.countsPerUnit;
}
}  // namespace

std::string firstTargetOutsideLimits(const std::vector<TapFrame>& frames, const CanConfig& config) {
  for (const auto& f : frames) {
    if ((f.id & 0x780) != 0x200 || f.payload.size() != 6) continue;
    const AxisConfig* a = config.axisOfNode(static_cast<int>(f.id & 0x7F));
    if (!a) continue;
    const auto* d = reinterpret_cast<const std::uint8_t*>(f.payload.constData());
    const double p = positionOf(*a, static_cast<std::int32_t>(readLe(d + 2, 4)));
    if (p < a->minPosition - 1e-9 || p > a->maxPosition + 1e-9) {
      std::ostringstream s;
      s << "RPDO to node " << a->nodeId << " (" << a->joint << ") carries " << p << ", outside ["
        << a->minPosition << ", " << a->maxPosition << "]";
      return s.str();
    }
  }
  return {};
}

std::vector<double> targetsOf(const std::vector<TapFrame>& frames, const CanConfig& config,
                              int node) {
  std::vector<double> out;
  const AxisConfig* a = config.axisOfNode(node);
  if (!a) return out;
  for (const auto& f : frames) {
    if (f.id != cobRpdo1(node) || f.payload.size() != 6) continue;
    const auto* d = reinterpret_cast<const std::uint8_t*>(f.payload.constData());
    out.push_back(positionOf(*a, static_cast<std::int32_t>(readLe(d + 2, 4))));
  }
  return out;
}

}  // namespace vgt::can::test
