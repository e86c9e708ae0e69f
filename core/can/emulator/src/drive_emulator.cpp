#include "vgt/can/drive_emulator.hpp"

#include "emulator_bus.hpp"
#include "vgt/can/bus_thread.hpp"

#include <thread>

namespace vgt::can {

using emulator::EmulatorBus;
using emulator::Injection;
using emulator::InjectionKind;

DriveEmulator::DriveEmulator(CanConfig config, const JointVector& start)
    : config_(std::move(config)), start_(start) {}

DriveEmulator::~DriveEmulator() {
  stop();
}

Result<> DriveEmulator::start(int timeoutMs) {
  if (thread_) return {};
  thread_ = std::make_unique<BusThread>("vgt-drive-emulator");
  if (config_.realtimePriority > 0) thread_->setRealtimePriority(config_.realtimePriority);
  Result<> opened;
  thread_->call([&] {
    bus_ = new EmulatorBus(config_, start_, *thread_);
    opened = bus_->open();
  });
  const auto deadline = Clock::now() + std::chrono::milliseconds(timeoutMs);
  bool connected = false;
  while (opened && Clock::now() < deadline) {
    thread_->call([&] { connected = bus_->connected(); });
    if (connected) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  if (opened && !connected)
    opened = fail("CAN device '" + config_.interface + "' did not connect within " +
                  std::to_string(timeoutMs) + " ms");
  if (!opened) stop();
  return opened;
}

void DriveEmulator::stop() {
  if (!thread_) return;
  EmulatorBus* b = bus_;
  thread_->call([b] {
    if (!b) return;
    b->close();
    delete b;
  });
  bus_ = nullptr;
  thread_.reset();
}

namespace {
Injection make(InjectionKind k, int node, double afterS, double durationS) {
  Injection i;
  i.kind = k;
  i.node = node;
  i.afterS = afterS;
  i.durationS = durationS;
  return i;
}
}  // namespace

void DriveEmulator::injectHeartbeatLoss(int node, double afterS, double durationS) {
  if (!thread_) return;
  thread_->call([&] { bus_->inject(make(InjectionKind::HeartbeatLoss, node, afterS, durationS)); });
}
void DriveEmulator::injectDriveFault(int node, double afterS, std::uint16_t code, bool emcy) {
  if (!thread_) return;
  Injection i = make(InjectionKind::DriveFault, node, afterS, -1.0);
  i.code = code;
  i.emcy = emcy;
  thread_->call([&] { bus_->inject(i); });
}
void DriveEmulator::injectEmcy(int node, double afterS, std::uint16_t code) {
  if (!thread_) return;
  Injection i = make(InjectionKind::Emcy, node, afterS, -1.0);
  i.code = code;
  thread_->call([&] { bus_->inject(i); });
}
void DriveEmulator::injectStuck(int node, double afterS, double durationS) {
  if (!thread_) return;
  thread_->call([&] { bus_->inject(make(InjectionKind::Stuck, node, afterS, durationS)); });
}
void DriveEmulator::setDropTpdo(int node, double fraction) {
  if (!thread_) return;
  thread_->call([&] { bus_->setDrop(node, fraction); });
}
void DriveEmulator::setLateTpdo(int node, int delayMs) {
  if (!thread_) return;
  thread_->call([&] { bus_->setLate(node, delayMs); });
}
void DriveEmulator::setEnableDelay(int node, int delayMs) {
  if (!thread_) return;
  thread_->call([&] { bus_->setEnableDelay(node, delayMs); });
}
void DriveEmulator::injectBusSilence(double afterS, double durationS) {
  if (!thread_) return;
  thread_->call([&] { bus_->inject(make(InjectionKind::BusSilence, 0, afterS, durationS)); });
}
void DriveEmulator::clearFaults() {
  if (!thread_) return;
  thread_->call([&] { bus_->clearFaults(); });
}

std::vector<DriveEmulator::NodeSnapshot> DriveEmulator::snapshot() const {
  std::vector<NodeSnapshot> s;
  if (thread_) thread_->call([&] { s = bus_->snapshot(); });
  return s;
}
DriveEmulator::Clock::time_point DriveEmulator::injectionTime() const {
  Clock::time_point t{};
  if (thread_) thread_->call([&] { t = bus_->injectionTime(); });
  return t;
}
bool DriveEmulator::allEnabled() const {
  bool e = false;
  if (thread_) thread_->call([&] { e = bus_->allEnabled(); });
  return e;
}

}  // namespace vgt::can
