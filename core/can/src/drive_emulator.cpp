#include "vgt/can/drive_emulator.hpp"

#include "vgt/can/bus_thread.hpp"
#include "vgt/hardware/actuator_servo.hpp"

#include <QCanBus>
#include <QCanBusDevice>
#include <QCanBusFrame>
#include <QTimer>

#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <random>
#include <thread>

namespace vgt::can {

namespace {

using Clock = std::chrono::steady_clock;

constexpr Clock::time_point kNever = Clock::time_point::max();
// How long an enabled drive waits for the next SYNC before it stops by itself.
constexpr auto kSyncLossTimeout = std::chrono::milliseconds(100);

Clock::time_point after(Clock::time_point t, double seconds) {
  if (seconds < 0.0) return kNever;
  return t + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

std::uint32_t key(std::uint16_t index, std::uint8_t sub) {
  return (static_cast<std::uint32_t>(index) << 8) | sub;
}

struct OdEntry {
  std::uint32_t value = 0;
  std::uint8_t size = 1;  // bytes
  bool writable = false;
  bool rxMappable = false;  // may go in an RPDO
  bool txMappable = false;  // may go in a TPDO
};

enum class InjectionKind { HeartbeatLoss, DriveFault, Emcy, Stuck, BusSilence };

struct Injection {
  InjectionKind kind;
  int node;  // 0: every node
  double afterS, durationS;
  std::uint16_t code = 0;
  bool emcy = true;
  bool armed = false;
  Clock::time_point at{};
};

}  // namespace

class EmulatorBus {
 public:
  EmulatorBus(const CanConfig& c, const JointVector& start, BusThread& t)
      : cfg_(c), thread_(t), rng_(12345) {
    for (const auto& a : cfg_.axes) {
      Node n;
      n.axis = &a;
      n.id = a.nodeId;
      // The actuator powers up on a whole count: what the encoder reads is where it is.
      ServoParameters sp;
      sp.rateLimit = a.maxVelocity;
      sp.timeConstant = std::max(a.timeConstant, 1e-4);
      // No quantization in the servo: the drive's encoder is the conversion to whole counts.
      n.servo = ActuatorServo(sp, a.fromCounts(a.measuredCounts(start[a.jointIndex])));
      resetApplication(n);
      resetCommunication(n);
      nodes_.push_back(std::move(n));
    }
  }

  bool open(std::string* error) {
    QString err;
    device_ = QCanBus::instance()->createDevice(QString::fromStdString(cfg_.plugin),
                                                QString::fromStdString(cfg_.interface), &err);
    if (!device_) {
      if (error)
        *error = "cannot create CAN device '" + cfg_.interface + "' with plugin '" + cfg_.plugin +
                 "': " + err.toStdString();
      return false;
    }
    device_->setParent(thread_.context());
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
    QObject::connect(housekeeping_, &QTimer::timeout, thread_.context(),
                     [this] { housekeeping(); });
    if (!device_->connectDevice()) {
      if (error)
        *error = "cannot connect CAN device '" + cfg_.interface +
                 "': " + device_->errorString().toStdString();
      return false;
    }
    return true;
  }

  void close() {
    if (housekeeping_) housekeeping_->stop();
    if (device_) {
      if (device_->state() == QCanBusDevice::ConnectedState) device_->disconnectDevice();
      delete device_;
      device_ = nullptr;
    }
    connected_ = false;
  }

  bool connected() const { return connected_; }

  void inject(Injection i) {
    if (i.kind == InjectionKind::BusSilence) {
      i.node = 0;
    }
    pending_.push_back(i);
    armAndApply(Clock::now());
  }
  void setDrop(int node, double f) {
    if (f > 0.0) injectionTime_ = Clock::now();
    for (auto& n : nodes_)
      if (node == 0 || n.id == node) n.dropFraction = f;
  }
  void setLate(int node, int ms) {
    if (ms > 0) injectionTime_ = Clock::now();
    for (auto& n : nodes_)
      if (node == 0 || n.id == node) n.lateMs = ms;
  }
  void clearFaults() {
    pending_.clear();
    silentUntil_ = Clock::time_point{};
    for (auto& n : nodes_) {
      n.heartbeatLostUntil = Clock::time_point{};
      n.stuckUntil = Clock::time_point{};
      n.dropFraction = 0.0;
      n.lateMs = 0;
    }
  }

  std::vector<DriveEmulator::NodeSnapshot> snapshot() const {
    std::vector<DriveEmulator::NodeSnapshot> out;
    for (const auto& n : nodes_) {
      DriveEmulator::NodeSnapshot s;
      s.nodeId = n.id;
      s.nmt = n.nmt;
      s.state = n.state;
      s.mode = static_cast<std::int8_t>(get(n, od::kModesOfOperation, 0));
      s.actual = static_cast<std::int32_t>(get(n, od::kPositionActual, 0));
      s.target = static_cast<std::int32_t>(get(n, od::kTargetPosition, 0));
      s.position = n.axis->fromCounts(s.actual);
      s.anyTarget = n.anyTarget;
      s.minTarget = n.minTarget;
      s.maxTarget = n.maxTarget;
      s.maxEnableJump = n.maxEnableJump;
      s.syncs = n.syncs;
      s.rpdos = n.rpdos;
      s.tpdos = n.tpdos;
      s.enables = n.enables;
      out.push_back(s);
    }
    return out;
  }
  Clock::time_point injectionTime() const { return injectionTime_; }
  bool allEnabled() const {
    for (const auto& n : nodes_)
      if (n.state != DriveState::OperationEnabled) return false;
    return !nodes_.empty();
  }

 private:
  struct Node {
    const AxisConfig* axis = nullptr;
    int id = 0;
    std::map<std::uint32_t, OdEntry> od;
    NmtState nmt = NmtState::BootUp;
    DriveState state = DriveState::NotReadyToSwitchOn;
    ActuatorServo servo;  // the physical actuator, core units (the sim backend's model)
    bool prevResetBit = false;
    bool haveLastSync = false;
    Clock::time_point lastSync{};
    Clock::time_point nextHeartbeat = kNever;
    bool rpdoPending = false;
    QByteArray rpdo;
    std::uint32_t syncCount = 0;
    // injected conditions
    Clock::time_point heartbeatLostUntil{}, stuckUntil{};
    double dropFraction = 0.0;
    int lateMs = 0;
    // records for the tests
    bool anyTarget = false;
    double minTarget = 0.0, maxTarget = 0.0, maxEnableJump = 0.0;
    std::uint64_t syncs = 0, rpdos = 0, tpdos = 0, enables = 0;
  };

  // --- object dictionary -------------------------------------------------------------------------
  static void def(Node& n, std::uint16_t index, std::uint8_t sub, std::uint32_t v,
                  std::uint8_t size, bool w, bool rx = false, bool tx = false) {
    n.od[key(index, sub)] = OdEntry{v, size, w, rx, tx};
  }
  static std::uint32_t get(const Node& n, std::uint16_t index, std::uint8_t sub) {
    auto it = n.od.find(key(index, sub));
    return it == n.od.end() ? 0 : it->second.value;
  }
  static void set(Node& n, std::uint16_t index, std::uint8_t sub, std::uint32_t v) {
    auto it = n.od.find(key(index, sub));
    if (it != n.od.end()) it->second.value = v;
  }

  // CiA 301 "reset application": the manufacturer and device profile areas to defaults.
  void resetApplication(Node& n) {
    const auto counts = static_cast<std::uint32_t>(n.axis->measuredCounts(n.servo.position()));
    def(n, od::kErrorCode, 0, 0, 2, false);
    def(n, od::kControlword, 0, 0, 2, true, true, false);
    def(n, od::kStatusword, 0, 0, 2, false, false, true);
    def(n, od::kQuickStopOption, 0, 2, 2, true);
    def(n, od::kModesOfOperation, 0, 0, 1, true, true, false);
    def(n, od::kModesDisplay, 0, 0, 1, false, false, true);
    def(n, od::kPositionActual, 0, counts, 4, false, false, true);
    def(n, od::kFollowingErrorWindow, 0,
        static_cast<std::uint32_t>(std::lround(n.axis->followingError * n.axis->countsPerUnit)), 4,
        true);
    def(n, od::kTargetPosition, 0, counts, 4, true, true, false);
    def(n, od::kInterpolationPeriod, 0, 2, 1, false);
    def(n, od::kInterpolationPeriod, 1, 4, 1, true);
    def(n, od::kInterpolationPeriod, 2, static_cast<std::uint8_t>(-3), 1, true);
    n.state = DriveState::SwitchOnDisabled;
    n.prevResetBit = false;
    updateStatusword(n);
  }
  // CiA 301 "reset communication": the communication area (0x1000-0x1FFF) to defaults.
  void resetCommunication(Node& n) {
    def(n, od::kDeviceType, 0, od::kDeviceTypeServo402, 4, false);
    def(n, od::kErrorRegister, 0, 0, 1, false);
    def(n, od::kProducerHeartbeat, 0, 100, 2, true);
    def(n, od::kIdentity, 0, 1, 1, false);
    def(n, od::kIdentity, 1, 0x00000ABC, 4, false);
    def(n, od::kRpdo1Comm, 0, 2, 1, false);
    def(n, od::kRpdo1Comm, 1, cobRpdo1(n.id), 4, true);
    def(n, od::kRpdo1Comm, 2, 255, 1, true);
    def(n, od::kRpdo1Map, 0, 2, 1, true);
    def(n, od::kRpdo1Map, 1, od::mapEntry(od::kControlword, 0, 16), 4, true);
    def(n, od::kRpdo1Map, 2, od::mapEntry(od::kTargetPosition, 0, 32), 4, true);
    def(n, od::kRpdo1Map, 3, 0, 4, true);
    def(n, od::kRpdo1Map, 4, 0, 4, true);
    def(n, od::kTpdo1Comm, 0, 2, 1, false);
    def(n, od::kTpdo1Comm, 1, cobTpdo1(n.id), 4, true);
    def(n, od::kTpdo1Comm, 2, 1, 1, true);
    def(n, od::kTpdo1Map, 0, 2, 1, true);
    def(n, od::kTpdo1Map, 1, od::mapEntry(od::kStatusword, 0, 16), 4, true);
    def(n, od::kTpdo1Map, 2, od::mapEntry(od::kPositionActual, 0, 32), 4, true);
    def(n, od::kTpdo1Map, 3, 0, 4, true);
    def(n, od::kTpdo1Map, 4, 0, 4, true);
    n.haveLastSync = false;
    n.rpdoPending = false;
  }

  // --- frames ----------------------------------------------------------------------------------
  bool silent(Clock::time_point now) const { return now < silentUntil_; }

  void send(std::uint32_t id, const QByteArray& payload) {
    if (!device_ || !connected_ || silent(Clock::now())) return;
    device_->writeFrame(QCanBusFrame(id, payload));
  }
  void send(std::uint32_t id, const std::uint8_t* data, int len) {
    send(id, QByteArray(reinterpret_cast<const char*>(data), len));
  }

  void boot() {
    const auto now = Clock::now();
    for (auto& n : nodes_) bootNode(n, now);
    housekeeping_->start();
  }
  void bootNode(Node& n, Clock::time_point now) {
    const std::uint8_t b = 0x00;
    send(cobHeartbeat(n.id), &b, 1);  // boot-up message
    n.nmt = NmtState::PreOperational;
    const auto hb = get(n, od::kProducerHeartbeat, 0);
    n.nextHeartbeat = hb ? now + std::chrono::milliseconds(hb) : kNever;
  }

  void onFrames() {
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
        if (len >= 2) onNmt(static_cast<NmtCommand>(d[0]), d[1], now);
      } else if (id == kCobSync) {
        onSync(now);
      } else {
        for (auto& n : nodes_) {
          if (id == cobSdoRx(n.id)) {
            onSdo(n, d, len);
          } else if (n.nmt == NmtState::Operational &&
                     !(get(n, od::kRpdo1Comm, 1) & od::kCobIdInvalid) &&
                     id == (get(n, od::kRpdo1Comm, 1) & 0x7FF)) {
            ++n.rpdos;
            n.rpdo = p;
            n.rpdoPending = true;
            const auto type = get(n, od::kRpdo1Comm, 2);
            if (type >= 254) applyRpdo(n);  // event-driven: applied at once
          }
        }
      }
    }
  }

  void onNmt(NmtCommand cs, int target, Clock::time_point now) {
    for (auto& n : nodes_) {
      if (target != 0 && target != n.id) continue;
      const NmtState before = n.nmt;
      switch (cs) {
        case NmtCommand::Start:
          n.nmt = NmtState::Operational;
          break;
        case NmtCommand::Stop:
          n.nmt = NmtState::Stopped;
          break;
        case NmtCommand::EnterPreOperational:
          n.nmt = NmtState::PreOperational;
          break;
        case NmtCommand::ResetNode:
          resetApplication(n);
          resetCommunication(n);
          bootNode(n, now);
          break;
        case NmtCommand::ResetCommunication:
          resetCommunication(n);
          bootNode(n, now);
          break;
      }
      // Losing NMT operational while enabled means losing the master: stop (CiA 402 0x6007).
      if (before == NmtState::Operational && n.nmt != NmtState::Operational &&
          n.state == DriveState::OperationEnabled) {
        n.state = DriveState::QuickStopActive;
        // An RPDO that waits for a SYNC from before the loss is stale: its "enable operation"
        // would take the drive straight back out of the quick stop (transition 16) towards an
        // old target when the bus returns.
        n.rpdoPending = false;
        updateStatusword(n);
      }
    }
  }

  void applyRpdo(Node& n) {
    n.rpdoPending = false;
    const auto count = get(n, od::kRpdo1Map, 0);
    int offset = 0;
    const auto* d = reinterpret_cast<const std::uint8_t*>(n.rpdo.constData());
    for (std::uint8_t i = 1; i <= count; ++i) {
      const std::uint32_t e = get(n, od::kRpdo1Map, i);
      const int bytes = static_cast<int>(e & 0xFF) / 8;
      if (offset + bytes > n.rpdo.size()) return;  // too short: not processed (CiA 301)
      set(n, static_cast<std::uint16_t>(e >> 16), static_cast<std::uint8_t>(e >> 8),
          readLe(d + offset, bytes));
      offset += bytes;
    }
    onControlword(n);
  }

  void onSync(Clock::time_point now) {
    for (auto& n : nodes_) {
      ++n.syncs;
      // 1. The servo moves over the interval that has just ended, towards the target it had.
      const std::int64_t nominalNs =
          static_cast<std::int64_t>(get(n, od::kInterpolationPeriod, 1)) * 1000000;
      std::int64_t dtNs =
          n.haveLastSync
              ? std::chrono::duration_cast<std::chrono::nanoseconds>(now - n.lastSync).count()
              : nominalNs;
      dtNs = std::clamp<std::int64_t>(dtNs, 0, 100000000);  // a long gap is not a reason to leap
      n.lastSync = now;
      n.haveLastSync = true;
      servo(n, dtNs, now);
      if (n.nmt != NmtState::Operational) continue;
      // 2. The RPDO received since the last SYNC takes effect now (synchronous RPDO).
      if (n.rpdoPending) applyRpdo(n);
      if (n.state == DriveState::OperationEnabled) {
        const double t =
            n.axis->fromCounts(static_cast<std::int32_t>(get(n, od::kTargetPosition, 0)));
        if (!n.anyTarget) n.minTarget = n.maxTarget = t;
        n.anyTarget = true;
        n.minTarget = std::min(n.minTarget, t);
        n.maxTarget = std::max(n.maxTarget, t);
      }
      updateStatusword(n);
      // 3. TPDO1 with the state after this SYNC.
      const auto cob = get(n, od::kTpdo1Comm, 1);
      const auto type = get(n, od::kTpdo1Comm, 2);
      ++n.syncCount;
      if ((cob & od::kCobIdInvalid) || type == 0 || type > 240 || (n.syncCount % type) != 0)
        continue;
      sendTpdo(n, cob & 0x7FF, now);
    }
  }

  void sendTpdo(Node& n, std::uint32_t cob, Clock::time_point now) {
    std::uint8_t buf[8] = {};
    int offset = 0;
    const auto count = get(n, od::kTpdo1Map, 0);
    for (std::uint8_t i = 1; i <= count; ++i) {
      const std::uint32_t e = get(n, od::kTpdo1Map, i);
      const int bytes = static_cast<int>(e & 0xFF) / 8;
      writeLe(buf + offset,
              get(n, static_cast<std::uint16_t>(e >> 16), static_cast<std::uint8_t>(e >> 8)),
              bytes);
      offset += bytes;
    }
    if (n.dropFraction > 0.0 &&
        std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < n.dropFraction)
      return;
    const QByteArray payload(reinterpret_cast<const char*>(buf), offset);
    ++n.tpdos;
    if (n.lateMs > 0) {
      late_.push_back({now + std::chrono::milliseconds(n.lateMs), cob, payload});
      return;
    }
    send(cob, payload);
  }

  void servo(Node& n, std::int64_t dtNs, Clock::time_point now) {
    const bool following =
        n.state == DriveState::OperationEnabled &&
        static_cast<std::int8_t>(get(n, od::kModesOfOperation, 0)) == od::kModeCyclicSyncPosition;
    // Anywhere but Operation enabled the drive holds (quick stop modelled as an instant stop).
    if (following) {
      n.servo.setTarget(
          n.axis->fromCounts(static_cast<std::int32_t>(get(n, od::kTargetPosition, 0))));
    } else {
      n.servo.hold();
    }
    n.servo.setStuck(now < n.stuckUntil);
    n.servo.advanceNs(dtNs);
    set(n, od::kPositionActual, 0,
        static_cast<std::uint32_t>(n.axis->measuredCounts(n.servo.position())));
  }

  // The actuator's position in counts, not rounded: what the drive's own loop compares.
  static double countsOf(const Node& n) {
    return (n.servo.position() - n.axis->offset) * n.axis->countsPerUnit * n.axis->direction;
  }

  void updateStatusword(Node& n) {
    std::uint16_t s = statusBits(n.state) | sw::kRemote;
    const bool powered =
        n.state == DriveState::ReadyToSwitchOn || n.state == DriveState::SwitchedOn ||
        n.state == DriveState::OperationEnabled || n.state == DriveState::QuickStopActive;
    if (powered) s |= sw::kVoltageEnabled;
    if (n.state == DriveState::OperationEnabled) {
      const double target = static_cast<std::int32_t>(get(n, od::kTargetPosition, 0));
      const double err = std::abs(target - countsOf(n));
      s |= sw::kTargetFollowed;
      if (err > get(n, od::kFollowingErrorWindow, 0)) s |= sw::kFollowingError;
      if (err < 1.0) s |= sw::kTargetReached;
    }
    set(n, od::kStatusword, 0, s);
    set(n, od::kModesDisplay, 0, get(n, od::kModesOfOperation, 0));
  }

  void enterEnabled(Node& n) {
    n.state = DriveState::OperationEnabled;
    ++n.enables;
    const double jump =
        std::abs(static_cast<double>(static_cast<std::int32_t>(get(n, od::kTargetPosition, 0))) -
                 countsOf(n)) /
        n.axis->countsPerUnit;
    n.maxEnableJump = std::max(n.maxEnableJump, jump);
  }

  // CiA 402 device control: the transitions of the state machine (figure 8 of the profile).
  void onControlword(Node& n) {
    const auto c = static_cast<std::uint16_t>(get(n, od::kControlword, 0));
    const bool resetEdge = (c & cw::kFaultReset) && !n.prevResetBit;
    n.prevResetBit = c & cw::kFaultReset;
    const DriveCommand cmd = decodeControlword(c);
    switch (n.state) {
      case DriveState::Fault:
        if (resetEdge) {
          n.state = DriveState::SwitchOnDisabled;  // transition 15
          set(n, od::kErrorCode, 0, 0);
          set(n, od::kErrorRegister, 0, 0);
          const std::uint8_t e[8] = {0, 0, 0, 0, 0, 0, 0, 0};
          send(cobEmcy(n.id), e, 8);  // "error reset": the drive is healthy again
        }
        break;
      case DriveState::NotReadyToSwitchOn:
      case DriveState::FaultReactionActive:
        break;
      case DriveState::SwitchOnDisabled:
        if (cmd == DriveCommand::Shutdown) n.state = DriveState::ReadyToSwitchOn;
        break;
      case DriveState::ReadyToSwitchOn:
        if (cmd == DriveCommand::SwitchOn)
          n.state = DriveState::SwitchedOn;
        else if (cmd == DriveCommand::EnableOperation)
          enterEnabled(n);
        else if (cmd == DriveCommand::DisableVoltage || cmd == DriveCommand::QuickStop)
          n.state = DriveState::SwitchOnDisabled;
        break;
      case DriveState::SwitchedOn:
        if (cmd == DriveCommand::EnableOperation)
          enterEnabled(n);
        else if (cmd == DriveCommand::Shutdown)
          n.state = DriveState::ReadyToSwitchOn;
        else if (cmd == DriveCommand::DisableVoltage || cmd == DriveCommand::QuickStop)
          n.state = DriveState::SwitchOnDisabled;
        break;
      case DriveState::OperationEnabled:
        if (cmd == DriveCommand::SwitchOn)
          n.state = DriveState::SwitchedOn;
        else if (cmd == DriveCommand::Shutdown)
          n.state = DriveState::ReadyToSwitchOn;
        else if (cmd == DriveCommand::DisableVoltage)
          n.state = DriveState::SwitchOnDisabled;
        else if (cmd == DriveCommand::QuickStop)
          n.state = DriveState::QuickStopActive;
        break;
      case DriveState::QuickStopActive:
        if (cmd == DriveCommand::DisableVoltage)
          n.state = DriveState::SwitchOnDisabled;
        else if (cmd == DriveCommand::EnableOperation)
          enterEnabled(n);  // transition 16
        break;
    }
    updateStatusword(n);
  }

  // --- SDO server --------------------------------------------------------------------------------
  void onSdo(Node& n, const std::uint8_t* d, int len) {
    const auto m = sdo::decode(d, len, false);
    if (!m) return;
    sdo::Frame reply{};
    switch (m->kind) {
      case sdo::Message::Kind::Abort:
        return;  // the client gave up; nothing is pending here
      case sdo::Message::Kind::UploadRequest: {
        const std::uint32_t code = check(n, m->index, m->sub);
        if (code) {
          reply = sdo::abort(m->index, m->sub, code);
        } else {
          const OdEntry& e = n.od.at(key(m->index, m->sub));
          reply = sdo::uploadResponse(m->index, m->sub, e.value, e.size);
        }
        break;
      }
      case sdo::Message::Kind::DownloadRequest: {
        const std::uint32_t code = download(n, *m);
        reply = code ? sdo::abort(m->index, m->sub, code) : sdo::downloadResponse(m->index, m->sub);
        break;
      }
      default:
        reply =
            sdo::abort(m->index, m->sub, sdo::kAbortCommandSpecifier);  // segmented/block: not here
        break;
    }
    send(cobSdoTx(n.id), reply.data(), 8);
  }

  std::uint32_t check(const Node& n, std::uint16_t index, std::uint8_t sub) const {
    if (n.od.count(key(index, sub))) return 0;
    for (const auto& [k, e] : n.od)
      if ((k >> 8) == index) return sdo::kAbortNoSubindex;
    return sdo::kAbortNoObject;
  }

  std::uint32_t download(Node& n, const sdo::Message& m) {
    if (const std::uint32_t code = check(n, m.index, m.sub)) return code;
    OdEntry& e = n.od.at(key(m.index, m.sub));
    if (!e.writable) return sdo::kAbortReadOnly;
    if (m.size != 0 && m.size != e.size) return sdo::kAbortLength;
    const std::uint32_t v = e.size == 4 ? m.value : (m.value & ((1u << (8 * e.size)) - 1));
    if (m.index == od::kModesOfOperation &&
        static_cast<std::int8_t>(v) != od::kModeCyclicSyncPosition && v != 0) {
      return sdo::kAbortValueRange;  // this drive does cyclic synchronous position only
    }
    const bool mapping = m.index == od::kRpdo1Map || m.index == od::kTpdo1Map;
    if (mapping && m.sub == 0) {
      if (const std::uint32_t code = checkMapping(n, m.index, v)) return code;
    } else if (mapping && get(n, m.index, 0) != 0) {
      return sdo::kAbortDeviceState;  // CiA 301: disable the mapping (sub 0 = 0) before changing it
    }
    e.value = v;
    if (m.index == od::kProducerHeartbeat)
      n.nextHeartbeat = v ? Clock::now() + std::chrono::milliseconds(v) : kNever;
    if (m.index == od::kControlword) onControlword(n);
    updateStatusword(n);
    return 0;
  }

  std::uint32_t checkMapping(const Node& n, std::uint16_t mapIndex, std::uint32_t count) const {
    if (count > 4) return sdo::kAbortValueRange;
    const bool rx = mapIndex == od::kRpdo1Map;
    int bits = 0;
    for (std::uint8_t i = 1; i <= count; ++i) {
      const std::uint32_t e = get(n, mapIndex, i);
      auto it =
          n.od.find(key(static_cast<std::uint16_t>(e >> 16), static_cast<std::uint8_t>(e >> 8)));
      if (it == n.od.end() || (rx ? !it->second.rxMappable : !it->second.txMappable))
        return sdo::kAbortCannotMap;
      if (static_cast<int>(e & 0xFF) != 8 * it->second.size) return sdo::kAbortCannotMap;
      bits += static_cast<int>(e & 0xFF);
    }
    return bits > 64 ? sdo::kAbortPdoLength : 0;
  }

  // --- time: heartbeats, late frames, injected faults --------------------------------------------
  void housekeeping() {
    const auto now = Clock::now();
    // New virtualcan connections (a master connecting to a server this process hosts) get
    // TCP_NODELAY too; checking twice a second is plenty.
    if (cfg_.plugin == "virtualcan" && now >= nextNagleCheck_) {
      disableNagleOnProcessSockets();
      nextNagleCheck_ = now + std::chrono::milliseconds(500);
    }
    armAndApply(now);
    while (!late_.empty() && late_.front().due <= now) {
      send(late_.front().cob, late_.front().payload);
      late_.pop_front();
    }
    for (auto& n : nodes_) {
      // A drive that stops hearing SYNC while enabled has lost its master: it stops where it is
      // (CiA 402 0x6007 abort connection option, "quick stop"), rather than hold a stale target.
      if (n.state == DriveState::OperationEnabled && n.haveLastSync &&
          now - n.lastSync > kSyncLossTimeout) {
        n.state = DriveState::QuickStopActive;
        // An RPDO that waits for a SYNC from before the loss is stale: its "enable operation"
        // would take the drive straight back out of the quick stop (transition 16) towards an
        // old target when the bus returns.
        n.rpdoPending = false;
        updateStatusword(n);
      }
    }
    for (auto& n : nodes_) {
      if (n.nextHeartbeat > now) continue;
      const auto hb = get(n, od::kProducerHeartbeat, 0);
      n.nextHeartbeat =
          hb ? std::max(n.nextHeartbeat + std::chrono::milliseconds(hb), now) : kNever;
      if (now < n.heartbeatLostUntil) continue;
      const auto s = static_cast<std::uint8_t>(n.nmt);
      send(cobHeartbeat(n.id), &s, 1);
    }
  }

  void armAndApply(Clock::time_point now) {
    for (auto it = pending_.begin(); it != pending_.end();) {
      Injection& i = *it;
      if (!i.armed) {
        const bool ready = i.node == 0 ? allEnabled() : nodeEnabled(i.node);
        if (ready) {
          i.armed = true;
          i.at = after(now, i.afterS);
        }
      }
      if (i.armed && now >= i.at) {
        apply(i, now);
        it = pending_.erase(it);
      } else {
        ++it;
      }
    }
  }
  bool nodeEnabled(int id) const {
    for (const auto& n : nodes_)
      if (n.id == id) return n.state == DriveState::OperationEnabled;
    return false;
  }

  void apply(const Injection& i, Clock::time_point now) {
    injectionTime_ = now;
    if (i.kind == InjectionKind::BusSilence) {
      silentUntil_ = after(now, i.durationS);
      return;
    }
    for (auto& n : nodes_) {
      if (i.node != 0 && i.node != n.id) continue;
      switch (i.kind) {
        case InjectionKind::HeartbeatLoss:
          n.heartbeatLostUntil = after(now, i.durationS);
          break;
        case InjectionKind::Stuck:
          n.stuckUntil = after(now, i.durationS);
          break;
        case InjectionKind::Emcy:
          sendEmcy(n, i.code, 0x01);
          break;
        case InjectionKind::DriveFault:
          if (i.emcy) sendEmcy(n, i.code, 0x03);
          set(n, od::kErrorCode, 0, i.code);
          set(n, od::kErrorRegister, 0, 0x03);
          n.state = DriveState::Fault;
          updateStatusword(n);
          break;
        case InjectionKind::BusSilence:
          break;
      }
    }
  }

  void sendEmcy(Node& n, std::uint16_t code, std::uint8_t reg) {
    std::uint8_t e[8] = {};
    writeLe(e, code, 2);
    e[2] = reg;
    send(cobEmcy(n.id), e, 8);
  }

  struct LateFrame {
    Clock::time_point due;
    std::uint32_t cob;
    QByteArray payload;
  };

  const CanConfig& cfg_;
  BusThread& thread_;
  std::vector<Node> nodes_;
  QCanBusDevice* device_ = nullptr;
  QTimer* housekeeping_ = nullptr;
  bool connected_ = false;
  std::vector<Injection> pending_;
  std::deque<LateFrame> late_;
  Clock::time_point silentUntil_{}, injectionTime_{}, nextNagleCheck_{};
  std::mt19937 rng_;
};

// ------------------------------------------------------------------------------------------------

DriveEmulator::DriveEmulator(CanConfig config, const JointVector& start)
    : config_(std::move(config)), start_(start) {}

DriveEmulator::~DriveEmulator() {
  stop();
}

bool DriveEmulator::start(std::string* error, int timeoutMs) {
  if (thread_) return true;
  thread_ = std::make_unique<BusThread>("vgt-drive-emulator");
  if (config_.realtimePriority > 0) thread_->setRealtimePriority(config_.realtimePriority);
  bool ok = false;
  std::string err;
  thread_->call([&] {
    bus_ = new EmulatorBus(config_, start_, *thread_);
    ok = bus_->open(&err);
  });
  const auto deadline = Clock::now() + std::chrono::milliseconds(timeoutMs);
  bool connected = false;
  while (ok && Clock::now() < deadline) {
    thread_->call([&] { connected = bus_->connected(); });
    if (connected) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  if (ok && !connected)
    err = "CAN device '" + config_.interface + "' did not connect within " +
          std::to_string(timeoutMs) + " ms";
  if (!ok || !connected) {
    if (error) *error = err;
    stop();
    return false;
  }
  return true;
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
  Injection i{k, node, afterS, durationS};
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
