#include "vgt/can/can_backend.hpp"

#include "vgt/can/bus_load.hpp"
#include "vgt/can/bus_thread.hpp"
#include "vgt/can/canopen.hpp"

#include <QCanBus>
#include <QCanBusDevice>
#include <QCanBusFrame>
#include <QTimer>
#include <QVariant>

#include <atomic>
#include <cmath>
#include <deque>
#include <functional>
#include <future>
#include <mutex>

#include <pthread.h>
#include <map>
#include <sstream>
#include <thread>

namespace vgt::can {

using Clock = std::chrono::steady_clock;

namespace {

std::string fmt(double v, int precision = 3) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(precision);
  s << v;
  return s.str();
}

double msSince(Clock::time_point t, Clock::time_point now) {
  return std::chrono::duration<double, std::milli>(now - t).count();
}

}  // namespace

// A mutex with priority inheritance. The bus thread may run SCHED_FIFO while the control
// thread does not: with a plain mutex, a control thread preempted inside readMeasured() held
// the bus thread (and so the SYNC) for 100 ms on a loaded machine. With inheritance the holder
// runs at the waiter's priority until it unlocks, which takes microseconds.
class PiMutex {
 public:
  PiMutex() {
    pthread_mutexattr_t a;
    pthread_mutexattr_init(&a);
    pthread_mutexattr_setprotocol(&a, PTHREAD_PRIO_INHERIT);
    pthread_mutex_init(&m_, &a);
    pthread_mutexattr_destroy(&a);
  }
  ~PiMutex() { pthread_mutex_destroy(&m_); }
  PiMutex(const PiMutex&) = delete;
  PiMutex& operator=(const PiMutex&) = delete;
  void lock() { pthread_mutex_lock(&m_); }
  void unlock() { pthread_mutex_unlock(&m_); }

 private:
  pthread_mutex_t m_;
};

// The buffer between the control thread and the bus thread. Both sides only copy under the
// mutex; no frame is ever sent or received while it is held.
struct SharedIo {
  PiMutex m;
  JointVector measured;
  bool haveMeasured = false;
  BackendStatus status;
  Clock::time_point faultTime{};
  JointVector command;
  bool commandNew = false;
  bool refused = false;
  int refusedJoint = -1;
  std::string refusedMessage;
  CanBackend::Stats stats;
};

using SdoCallback = std::function<void(bool ok, std::uint32_t value, std::uint32_t abortCode)>;

class CanMaster {
 public:
  CanMaster(const CanConfig& c, BusThread& t, SharedIo& io) : cfg_(c), thread_(t), io_(io) {
    for (const auto& a : cfg_.axes) {
      Node n;
      n.axis = &a;
      n.id = a.nodeId;
      nodeOfId_[a.nodeId] = static_cast<int>(nodes_.size());
      nodes_.push_back(n);
    }
  }

  // --- called on the bus thread --------------------------------------------------------------
  bool open(std::string* error) {
    QString err;
    device_ = QCanBus::instance()->createDevice(QString::fromStdString(cfg_.plugin),
                                                QString::fromStdString(cfg_.interface), &err);
    if (!device_) {
      if (error) *error = "cannot create CAN device '" + cfg_.interface + "' with plugin '" + cfg_.plugin + "': " + err.toStdString();
      return false;
    }
    device_->setParent(thread_.context());
    if (cfg_.setBitrate) device_->setConfigurationParameter(QCanBusDevice::BitRateKey, QVariant(cfg_.bitrate));
    if (cfg_.plugin != "virtualcan") {
      // Error frames tell us about bus-off and bus errors on a real controller.
      device_->setConfigurationParameter(
          QCanBusDevice::ErrorFilterKey,
          QVariant::fromValue(QCanBusFrame::FrameErrors(QCanBusFrame::BusOffError | QCanBusFrame::BusError |
                                                        QCanBusFrame::TransceiverError)));
    }
    QObject::connect(device_, &QCanBusDevice::framesReceived, thread_.context(), [this] { onFrames(); });
    QObject::connect(device_, &QCanBusDevice::errorOccurred, thread_.context(), [this](QCanBusDevice::CanBusError e) {
      if (e == QCanBusDevice::NoError || !device_) return;
      latch(BackendFault::BusError, -1, "CAN bus error on " + cfg_.interface + ": " + device_->errorString().toStdString());
    });
    QObject::connect(device_, &QCanBusDevice::stateChanged, thread_.context(), [this](QCanBusDevice::CanBusDeviceState s) {
      if (s == QCanBusDevice::ConnectedState) {
        if (cfg_.plugin == "virtualcan") disableNagleOnProcessSockets();
        startConfiguration();
      } else if (s == QCanBusDevice::UnconnectedState && !closing_) {
        latch(BackendFault::BusError, -1, "CAN interface " + cfg_.interface + " (" + cfg_.plugin + ") disconnected");
        connected_ = false;
        syncTimer_->stop();  // nothing more can be sent; the status keeps the reason
      }
    });
    syncTimer_ = new QTimer(thread_.context());
    syncTimer_->setTimerType(Qt::PreciseTimer);
    syncTimer_->setInterval(std::max(1, static_cast<int>(std::lround(1000.0 / cfg_.controlRateHz))));
    QObject::connect(syncTimer_, &QTimer::timeout, thread_.context(), [this] { tick(); });
    for (auto& n : nodes_) {
      n.sdoTimer = new QTimer(thread_.context());
      n.sdoTimer->setSingleShot(true);
      n.sdoTimer->setTimerType(Qt::PreciseTimer);  // a coarse timer may fire 5 % early
      Node* np = &n;
      QObject::connect(n.sdoTimer, &QTimer::timeout, thread_.context(), [this, np] { onSdoTimeout(*np); });
    }
    setState(BackendState::Connecting);
    if (!device_->connectDevice()) {
      if (error) *error = "cannot connect CAN device '" + cfg_.interface + "': " + device_->errorString().toStdString();
      delete device_;
      device_ = nullptr;
      setState(BackendState::Disconnected);
      return false;
    }
    return true;
  }

  void close() {
    if (!device_) return;
    closing_ = true;
    if (connected_) {
      // Leave the drives holding: quick stop, then NMT stop (no more PDOs).
      for (auto& n : nodes_) sendRpdo(n, cw::kQuickStop, n.haveActual ? n.actual : n.target);
      for (auto& n : nodes_) send(kCobNmt, {static_cast<std::uint8_t>(NmtCommand::Stop), static_cast<std::uint8_t>(n.id)});
    }
    syncTimer_->stop();
    if (device_->state() == QCanBusDevice::ConnectedState) device_->disconnectDevice();
    delete device_;
    device_ = nullptr;
    connected_ = false;
    phase_ = Phase::Idle;
    setState(BackendState::Disconnected);
  }

  void sdo(int nodeId, bool upload, std::uint16_t index, std::uint8_t sub, std::uint32_t value, int size, SdoCallback done) {
    auto it = nodeOfId_.find(nodeId);
    if (it == nodeOfId_.end()) {
      // A node the configuration does not know: still allowed (diagnostics), with its own queue.
      Node n;
      n.id = nodeId;
      n.external = true;
      externals_.push_back(std::make_unique<Node>(n));
      Node* np = externals_.back().get();
      np->sdoTimer = new QTimer(thread_.context());
      np->sdoTimer->setSingleShot(true);
      np->sdoTimer->setTimerType(Qt::PreciseTimer);
      QObject::connect(np->sdoTimer, &QTimer::timeout, thread_.context(), [this, np] { onSdoTimeout(*np); });
      externalOfId_[nodeId] = np;
      queueSdo(*np, upload, index, sub, value, size, std::move(done));
      return;
    }
    queueSdo(nodes_[static_cast<std::size_t>(it->second)], upload, index, sub, value, size, std::move(done));
  }

  std::atomic<bool> quickStopRequested{false};

  // The operator's reset, on the bus thread: fault reset and the enable sequence again, or the
  // whole configuration if it never finished.
  void reset() {
    if (phase_ != Phase::Fault) {
      // Nothing latched: show the state as it is (resetFault showed Connecting).
      setState(phase_ == Phase::Running ? BackendState::Ready
                                        : phase_ == Phase::Idle ? BackendState::Disconnected : BackendState::Connecting);
      return;
    }
    if (!connected_) {
      latched_ = false;
      latch(BackendFault::BusError, -1, "cannot reset: CAN interface " + cfg_.interface + " is not connected");
      return;
    }
    if (nodesConfigured_ < static_cast<int>(nodes_.size())) {
      latched_ = false;
      startConfiguration();
      return;
    }
    beginEnable(Clock::now());
  }

 private:
  enum class Phase { Idle, Configuring, Enabling, Running, Fault };
  struct SdoRequest {
    bool upload;
    std::uint16_t index;
    std::uint8_t sub;
    std::uint32_t value;
    int size;
    SdoCallback done;
  };
  struct Node {
    const AxisConfig* axis = nullptr;
    int id = 0;
    bool external = false;
    std::deque<SdoRequest> sdoQueue;
    bool sdoActive = false;
    QTimer* sdoTimer = nullptr;
    bool configured = false;
    NmtState nmt = NmtState::PreOperational;
    Clock::time_point lastHeartbeat{};
    std::uint16_t statusword = 0;
    DriveState state = DriveState::NotReadyToSwitchOn;
    std::int32_t actual = 0;
    bool haveActual = false;
    bool tpdoThisCycle = false;
    int missingCycles = 0;
    std::int32_t target = 0;  // what the RPDO carries
    int followCycles = 0;
    bool faultResetHigh = false;
    std::uint16_t lastEmcy = 0;
  };

  std::string who(const Node& n) const {
    return "node " + std::to_string(n.id) + (n.axis ? " (" + n.axis->joint + ")" : std::string());
  }
  // Operator-facing values: degrees for revolute joints, inches for actuators.
  static std::string value(const Node& n, double core) {
    const bool angle = n.axis && n.axis->angle;
    return fmt(angle ? radToDeg(core) : core) + (angle ? " deg" : " in");
  }

  // --- frames ---------------------------------------------------------------------------------
  bool send(std::uint32_t id, std::initializer_list<std::uint8_t> bytes) {
    return send(id, QByteArray(reinterpret_cast<const char*>(std::data(bytes)), static_cast<int>(bytes.size())));
  }
  bool send(std::uint32_t id, const QByteArray& payload) {
    if (!device_ || !connected_) return false;
    if (!device_->writeFrame(QCanBusFrame(id, payload))) {
      latch(BackendFault::BusError, -1, "cannot write to " + cfg_.interface + ": " + device_->errorString().toStdString());
      return false;
    }
    return true;
  }
  void sendRpdo(Node& n, std::uint16_t controlword, std::int32_t target) {
    std::uint8_t b[6];
    writeLe(b, controlword, 2);
    writeLe(b + 2, static_cast<std::uint32_t>(target), 4);
    if (send(cobRpdo1(n.id), QByteArray(reinterpret_cast<const char*>(b), 6))) ++stats_.rpdos;
  }

  void onFrames() {
    if (!device_) return;
    const auto now = Clock::now();
    while (device_->framesAvailable()) {
      const QCanBusFrame f = device_->readFrame();
      if (f.frameType() == QCanBusFrame::ErrorFrame) {
        latch(BackendFault::BusError, -1, "CAN error frame: " + device_->interpretErrorFrame(f).toStdString());
        continue;
      }
      if (f.frameType() != QCanBusFrame::DataFrame || f.hasExtendedFrameFormat()) continue;
      const std::uint32_t id = f.frameId();
      const QByteArray p = f.payload();
      const auto* d = reinterpret_cast<const std::uint8_t*>(p.constData());
      const int len = static_cast<int>(p.size());
      const int nodeId = static_cast<int>(id & 0x7F);
      const std::uint32_t function = id & 0x780;
      if (function == 0x580) {
        if (Node* n = anyNode(nodeId)) onSdo(*n, d, len);
        continue;
      }
      Node* np = node(nodeId);
      if (!np) continue;
      Node& n = *np;
      if (function == 0x700 && len >= 1) {
        onHeartbeat(n, static_cast<NmtState>(d[0] & 0x7F), now);
      } else if (function == 0x080 && nodeId != 0 && len >= 3) {
        onEmcy(n, static_cast<std::uint16_t>(readLe(d, 2)), d[2]);
      } else if (function == 0x180 && len >= 6) {
        onTpdo(n, static_cast<std::uint16_t>(readLe(d, 2)), static_cast<std::int32_t>(readLe(d + 2, 4)));
      }
    }
  }

  void onHeartbeat(Node& n, NmtState s, Clock::time_point now) {
    n.lastHeartbeat = now;
    const NmtState before = n.nmt;
    n.nmt = s;
    if (phase_ == Phase::Running || phase_ == Phase::Enabling) {
      if (s == NmtState::BootUp) {
        latch(BackendFault::DriveFault, n.axis->jointIndex, who(n) + ": drive rebooted (boot-up message)");
      } else if (s != NmtState::Operational && before == NmtState::Operational) {
        latch(BackendFault::DriveFault, n.axis->jointIndex,
              who(n) + ": drive left NMT operational (now " + nmtStateName(s) + ")");
      }
    }
  }

  void onEmcy(Node& n, std::uint16_t code, std::uint8_t reg) {
    ++stats_.emcys;
    if (code == 0) return;  // "error reset or no error": a drive announcing it is healthy again
    n.lastEmcy = code;
    if (phase_ == Phase::Idle) return;
    latch(BackendFault::Emergency, n.axis->jointIndex,
          who(n) + ": EMCY " + emcyText(code) + " (error register " + hex(reg, 2) + ")");
  }

  void onTpdo(Node& n, std::uint16_t statusword, std::int32_t actual) {
    ++stats_.tpdos;
    n.statusword = statusword;
    n.state = decodeStatusword(statusword);
    n.actual = actual;
    n.haveActual = true;
    if (!n.tpdoThisCycle) {
      n.tpdoThisCycle = true;
      ++tpdosThisCycle_;
    }
    if (phase_ == Phase::Running) {
      if (n.state == DriveState::Fault || n.state == DriveState::FaultReactionActive) {
        latch(BackendFault::DriveFault, n.axis->jointIndex,
              who(n) + ": drive in " + driveStateName(n.state) + " state (statusword " + hex(statusword, 4) + ")" +
                  (n.lastEmcy ? ", last EMCY " + emcyText(n.lastEmcy) : std::string()));
      } else if (n.state != DriveState::OperationEnabled) {
        latch(BackendFault::DriveFault, n.axis->jointIndex,
              who(n) + ": drive left Operation enabled (now " + driveStateName(n.state) + ")");
      } else if (statusword & sw::kFollowingError) {
        latch(BackendFault::FollowingError, n.axis->jointIndex,
              who(n) + ": the drive reports a following error at " + value(n, n.axis->fromCounts(actual)) +
                  " (target " + value(n, n.axis->fromCounts(n.target)) + ")");
      }
    }
    // Publish as soon as every drive has answered this SYNC: the freshest data, once a cycle.
    if (tpdosThisCycle_ == static_cast<int>(nodes_.size())) publish(true);
  }

  // --- SDO client ------------------------------------------------------------------------------
  Node* node(int id) {
    auto it = nodeOfId_.find(id);
    return it == nodeOfId_.end() ? nullptr : &nodes_[static_cast<std::size_t>(it->second)];
  }
  Node* anyNode(int id) {
    if (Node* n = node(id)) return n;
    auto it = externalOfId_.find(id);
    return it == externalOfId_.end() ? nullptr : it->second;
  }

  void queueSdo(Node& n, bool upload, std::uint16_t index, std::uint8_t sub, std::uint32_t v, int size, SdoCallback done) {
    n.sdoQueue.push_back({upload, index, sub, v, size, std::move(done)});
    nextSdo(n);
  }
  void nextSdo(Node& n) {
    if (n.sdoActive || n.sdoQueue.empty()) return;
    const SdoRequest& r = n.sdoQueue.front();
    const sdo::Frame f = r.upload ? sdo::uploadRequest(r.index, r.sub) : sdo::downloadRequest(r.index, r.sub, r.value, r.size);
    n.sdoActive = true;
    n.sdoTimer->start(cfg_.sdoTimeoutMs);
    if (!send(cobSdoRx(n.id), QByteArray(reinterpret_cast<const char*>(f.data()), 8))) {
      finishSdo(n, false, 0, sdo::kAbortGeneral);
    }
  }
  void finishSdo(Node& n, bool ok, std::uint32_t v, std::uint32_t code) {
    n.sdoTimer->stop();
    SdoRequest r = std::move(n.sdoQueue.front());
    n.sdoQueue.pop_front();
    n.sdoActive = false;
    if (r.done) r.done(ok, v, code);
    nextSdo(n);
  }
  void onSdo(Node& n, const std::uint8_t* d, int len) {
    if (!n.sdoActive) return;
    const auto m = sdo::decode(d, len, true);
    if (!m) return;
    const SdoRequest& r = n.sdoQueue.front();
    if (m->index != r.index || m->sub != r.sub) return;  // an answer to someone else's request
    switch (m->kind) {
      case sdo::Message::Kind::Abort: finishSdo(n, false, 0, m->value); break;
      case sdo::Message::Kind::UploadResponse:
        if (r.upload) finishSdo(n, true, m->value, 0);
        break;
      case sdo::Message::Kind::DownloadResponse:
        if (!r.upload) finishSdo(n, true, 0, 0);
        break;
      default: break;
    }
  }
  void onSdoTimeout(Node& n) {
    if (!n.sdoActive) return;
    const SdoRequest& r = n.sdoQueue.front();
    // CiA 301: the client aborts a transfer it gives up on, so that the server forgets it too.
    const sdo::Frame f = sdo::abort(r.index, r.sub, sdo::kAbortTimeout);
    send(cobSdoRx(n.id), QByteArray(reinterpret_cast<const char*>(f.data()), 8));
    finishSdo(n, false, 0, sdo::kAbortTimeout);
  }

  // --- configuration (CiA 301 SDO), NMT start ---------------------------------------------------
  void startConfiguration() {
    connected_ = true;
    phase_ = Phase::Configuring;
    // Answers to an earlier, abandoned configuration must not count for this one: drop what
    // is still queued (the request on the wire finishes, and its callback sees the old
    // generation).
    ++configGeneration_;
    for (auto& n : nodes_)
      while (n.sdoQueue.size() > (n.sdoActive ? 1u : 0u)) n.sdoQueue.pop_back();
    setState(BackendState::Connecting);
    nodesConfigured_ = 0;
    const int periodMs = std::max(1, static_cast<int>(std::lround(1000.0 / cfg_.controlRateHz)));
    for (auto& n : nodes_) {
      n.configured = false;
      // Pre-operational first: PDOs stop while their mapping is rewritten.
      send(kCobNmt, {static_cast<std::uint8_t>(NmtCommand::EnterPreOperational), static_cast<std::uint8_t>(n.id)});
      Node* np = &n;
      const std::uint32_t rpdo = cobRpdo1(n.id), tpdo = cobTpdo1(n.id);
      const auto window = static_cast<std::uint32_t>(std::lround(n.axis->followingError * n.axis->countsPerUnit));
      struct Step {
        bool upload;
        std::uint16_t index;
        std::uint8_t sub;
        std::uint32_t value;
        int size;
      };
      const std::vector<Step> steps = {
          {true, od::kDeviceType, 0, 0, 4},
          {false, od::kProducerHeartbeat, 0, static_cast<std::uint32_t>(cfg_.heartbeatProducerMs), 2},
          {false, od::kModesOfOperation, 0, static_cast<std::uint8_t>(od::kModeCyclicSyncPosition), 1},
          {false, od::kInterpolationPeriod, 1, static_cast<std::uint32_t>(std::min(periodMs, 255)), 1},
          {false, od::kInterpolationPeriod, 2, static_cast<std::uint8_t>(-3), 1},
          {false, od::kFollowingErrorWindow, 0, window, 4},
          {false, od::kQuickStopOption, 0, 6, 2},  // slow down on the quick stop ramp and stay there
          {false, od::kRpdo1Comm, 1, od::kCobIdInvalid | rpdo, 4},
          {false, od::kRpdo1Comm, 2, 1, 1},  // synchronous: applied at the next SYNC
          {false, od::kRpdo1Map, 0, 0, 1},
          {false, od::kRpdo1Map, 1, od::mapEntry(od::kControlword, 0, 16), 4},
          {false, od::kRpdo1Map, 2, od::mapEntry(od::kTargetPosition, 0, 32), 4},
          {false, od::kRpdo1Map, 0, 2, 1},
          {false, od::kRpdo1Comm, 1, rpdo, 4},
          {false, od::kTpdo1Comm, 1, od::kCobIdInvalid | tpdo, 4},
          {false, od::kTpdo1Comm, 2, 1, 1},  // on every SYNC
          {false, od::kTpdo1Map, 0, 0, 1},
          {false, od::kTpdo1Map, 1, od::mapEntry(od::kStatusword, 0, 16), 4},
          {false, od::kTpdo1Map, 2, od::mapEntry(od::kPositionActual, 0, 32), 4},
          {false, od::kTpdo1Map, 0, 2, 1},
          {false, od::kTpdo1Comm, 1, tpdo, 4},
          {true, od::kStatusword, 0, 0, 2},
          {true, od::kPositionActual, 0, 0, 4},
      };
      const int gen = configGeneration_;
      for (const Step& s : steps) {
        queueSdo(n, s.upload, s.index, s.sub, s.value, s.size, [this, np, s, gen](bool ok, std::uint32_t v, std::uint32_t code) {
          if (gen == configGeneration_) onConfigStep(*np, s.upload, s.index, s.sub, ok, v, code);
        });
      }
    }
  }

  void onConfigStep(Node& n, bool upload, std::uint16_t index, std::uint8_t sub, bool ok, std::uint32_t v, std::uint32_t code) {
    if (phase_ != Phase::Configuring || n.configured) return;
    const std::string what = std::string(upload ? "read of " : "write of ") + hex(index, 4) + ":" + hex(sub, 2).substr(2);
    if (!ok) {
      n.sdoQueue.clear();
      failConfiguration(n, code == sdo::kAbortTimeout
                               ? what + ": no answer within " + std::to_string(cfg_.sdoTimeoutMs) +
                                     " ms (is the drive powered, on this bus, with node id " + std::to_string(n.id) + "?)"
                               : what + " aborted: " + sdo::abortText(code));
      return;
    }
    if (index == od::kDeviceType && (v & 0xFFFF) != 402) {
      n.sdoQueue.clear();
      failConfiguration(n, "device type " + hex(v, 8) + " is not a CiA 402 drive");
      return;
    }
    if (index == od::kStatusword) {
      n.statusword = static_cast<std::uint16_t>(v);
      n.state = decodeStatusword(n.statusword);
    }
    if (index == od::kPositionActual) {
      n.actual = static_cast<std::int32_t>(v);
      n.haveActual = true;
      const double pos = n.axis->fromCounts(n.actual);
      const double eps = 1e-6;
      if (pos < n.axis->minPosition - eps || pos > n.axis->maxPosition + eps) {
        failConfiguration(n, "reports " + value(n, pos) + ", outside the limits [" + value(n, n.axis->minPosition) + ", " +
                                 value(n, n.axis->maxPosition) + "]: refusing to enable it");
        return;
      }
      // The target equals the actual position before anything is enabled: no jump.
      n.target = n.actual;
      Node* np = &n;
      const int gen = configGeneration_;
      queueSdo(n, false, od::kTargetPosition, 0, static_cast<std::uint32_t>(n.actual), 4,
               [this, np, gen](bool ok2, std::uint32_t, std::uint32_t code2) {
                 if (phase_ != Phase::Configuring || gen != configGeneration_) return;
                 if (!ok2) {
                   failConfiguration(*np, "write of 0x607A:00 aborted: " + sdo::abortText(code2));
                   return;
                 }
                 np->configured = true;
                 if (++nodesConfigured_ == static_cast<int>(nodes_.size())) startNodes();
               });
    }
  }

  void failConfiguration(Node& n, const std::string& why) {
    latch(BackendFault::Other, n.axis->jointIndex, who(n) + ": configuration failed: " + why);
  }

  void startNodes() {
    const auto now = Clock::now();
    for (auto& n : nodes_) {
      send(kCobNmt, {static_cast<std::uint8_t>(NmtCommand::Start), static_cast<std::uint8_t>(n.id)});
      // The heartbeat consumer starts now, with a full timeout of grace. The node counts as
      // operational only once its heartbeat says so (one may be in flight from before).
      n.lastHeartbeat = now;
      n.nmt = NmtState::PreOperational;
    }
    beginEnable(now);
    syncTimer_->start();
  }

  // --- CiA 402 enable, cyclic exchange, supervision ----------------------------------------------
  void beginEnable(Clock::time_point now) {
    phase_ = Phase::Enabling;
    enableDeadline_ = now + std::chrono::milliseconds(cfg_.enableTimeoutMs);
    syncsInPhase_ = 0;
    for (auto& n : nodes_) {
      n.missingCycles = 0;
      n.followCycles = 0;
      n.faultResetHigh = false;
      if (n.haveActual) n.target = n.actual;
    }
    latched_ = false;
    {
      std::lock_guard lock(io_.m);
      io_.commandNew = false;
      io_.refused = false;
      io_.status.fault = BackendFault::None;
      io_.status.faultJoint = -1;
      io_.status.message.clear();
    }
    setState(BackendState::Connecting);
  }

  void latch(BackendFault f, int joint, const std::string& message) {
    if (latched_) return;  // the first cause is the one the operator needs
    latched_ = true;
    const auto now = Clock::now();
    if (phase_ != Phase::Idle) phase_ = Phase::Fault;
    // Stop where it is: the hold target is the last actual position.
    for (auto& n : nodes_)
      if (n.haveActual) n.target = n.actual;
    {
      std::lock_guard lock(io_.m);
      io_.status.state = BackendState::Fault;
      io_.status.fault = f;
      io_.status.faultJoint = joint;
      io_.status.message = message;
      io_.faultTime = now;
    }
    // Quick stop at once rather than at the next SYNC.
    if (connected_ && syncTimer_ && syncTimer_->isActive())
      for (auto& n : nodes_) sendRpdo(n, cw::kQuickStop, n.target);
  }

  void setState(BackendState s) {
    std::lock_guard lock(io_.m);
    if (!(latched_ && s != BackendState::Fault && s != BackendState::Disconnected)) io_.status.state = s;
  }

  void tick() {
    const auto now = Clock::now();
    // 1. What the control thread asked for.
    JointVector command;
    bool commandNew = false;
    bool refused = false;
    std::string refusedMessage;
    int refusedJoint = -1;
    {
      std::lock_guard lock(io_.m);
      if (io_.refused) {
        refused = true;
        io_.refused = false;
        refusedMessage = io_.refusedMessage;
        refusedJoint = io_.refusedJoint;
      }
      if (io_.commandNew) {
        command = io_.command;
        commandNew = true;
        io_.commandNew = false;
      }
    }
    if (refused) latch(BackendFault::Other, refusedJoint, refusedMessage);
    if (quickStopRequested.exchange(false)) latch(BackendFault::Other, -1, "quick stop requested: every axis holds");

    // 2. Supervise the cycle that has just ended. If this thread itself was held up (the tick
    // is late by more than a period), frames may still wait in the socket behind this timer
    // event: do not blame the drives for our delay, look again at the next tick.
    const double gapMs = lastTick_ == Clock::time_point{} ? 0.0 : msSince(lastTick_, now);
    lastTick_ = now;
    stats_.maxSyncGapMs = std::max(stats_.maxSyncGapMs, gapMs);
    const bool late = gapMs > 2000.0 / cfg_.controlRateHz;
    if (late) ++stats_.lateTicks;
    if (syncsInPhase_ > 0 && !late) supervise(now);

    // 3. Targets and controlwords.
    if (phase_ == Phase::Enabling) {
      bool all = true;
      for (auto& n : nodes_) {
        if (n.haveActual) n.target = n.actual;  // follow the actual until enabled: no jump
        all = all && n.state == DriveState::OperationEnabled && n.nmt == NmtState::Operational;
      }
      if (all) {
        phase_ = Phase::Running;
        firstCommand_ = true;
        {
          std::lock_guard lock(io_.m);
          io_.commandNew = false;  // commands from before Ready are stale
        }
        setState(BackendState::Ready);
        commandNew = false;
      } else if (now > enableDeadline_) {
        for (auto& n : nodes_) {
          if (n.state != DriveState::OperationEnabled) {
            latch(BackendFault::DriveFault, n.axis->jointIndex,
                  who(n) + ": did not reach Operation enabled within " + std::to_string(cfg_.enableTimeoutMs) +
                      " ms (stays in " + driveStateName(n.state) + ")");
            break;
          }
        }
      }
    }
    if (phase_ == Phase::Running && commandNew) applyCommand(command);

    // 4. SYNC, then the RPDOs the drives apply at the next SYNC.
    for (auto& n : nodes_) n.tpdoThisCycle = false;
    tpdosThisCycle_ = 0;
    if (send(kCobSync, QByteArray())) ++stats_.syncs;
    ++syncsInPhase_;
    for (auto& n : nodes_) {
      std::uint16_t c = cw::kQuickStop;
      if (phase_ == Phase::Running) c = cw::kEnableOperation;
      else if (phase_ == Phase::Enabling) c = controlwordTowardsEnabled(n.state, n.faultResetHigh);
      sendRpdo(n, c, n.target);
    }
    if (device_ && device_->hasBusStatus() && (stats_.syncs % 25) == 0) {
      const auto b = device_->busStatus();
      if (b == QCanBusDevice::CanBusStatus::BusOff) latch(BackendFault::BusError, -1, "CAN controller is bus-off");
      else if (b == QCanBusDevice::CanBusStatus::Error) latch(BackendFault::BusError, -1, "CAN controller is error passive");
    }
    publish(false);
  }

  void applyCommand(const JointVector& cmd) {
    // Limits were checked on the control thread. Here: the first command after Ready must
    // start where the drive is (the runtime re-syncs to the measured position).
    if (firstCommand_) {
      firstCommand_ = false;
      for (auto& n : nodes_) {
        const double c = cmd[n.axis->jointIndex];
        const double a = n.axis->fromCounts(n.actual);
        if (std::abs(c - a) > n.axis->followingError) {
          latch(BackendFault::Other, n.axis->jointIndex,
                who(n) + ": first command " + value(n, c) + " is " + value(n, std::abs(c - a)) +
                    " away from the measured " + value(n, a) + "; refused (no jumps)");
          return;
        }
      }
    }
    for (auto& n : nodes_) n.target = n.axis->toCounts(cmd[n.axis->jointIndex]);
  }

  void supervise(Clock::time_point now) {
    const double periodMs = 1000.0 / cfg_.controlRateHz;
    int missingAll = 0;
    for (auto& n : nodes_) {
      n.missingCycles = n.tpdoThisCycle ? 0 : n.missingCycles + 1;
      if (n.missingCycles >= cfg_.feedbackMissingCycles) ++missingAll;
    }
    if (latched_) return;
    if (missingAll == static_cast<int>(nodes_.size()) && nodes_.size() > 1) {
      latch(BackendFault::BusError, -1,
            "bus silent: no feedback from any drive for " + std::to_string(cfg_.feedbackMissingCycles) + " cycles (" +
                fmt(cfg_.feedbackMissingCycles * periodMs, 0) + " ms)");
      return;
    }
    for (auto& n : nodes_) {
      const double silent = msSince(n.lastHeartbeat, now);
      if (silent > cfg_.heartbeatTimeoutMs) {
        latch(BackendFault::HeartbeatTimeout, n.axis->jointIndex,
              who(n) + ": heartbeat lost for " + fmt(silent, 0) + " ms (timeout " + std::to_string(cfg_.heartbeatTimeoutMs) + " ms)");
        return;
      }
      if (n.missingCycles >= cfg_.feedbackMissingCycles) {
        latch(BackendFault::FeedbackMissing, n.axis->jointIndex,
              who(n) + ": no feedback (TPDO) for " + std::to_string(n.missingCycles) + " cycles (" +
                  fmt(n.missingCycles * periodMs, 0) + " ms)");
        return;
      }
      if (phase_ == Phase::Running && n.tpdoThisCycle) {
        const double err = std::abs(n.axis->fromCounts(n.actual) - n.axis->fromCounts(n.target));
        n.followCycles = err > n.axis->followingError ? n.followCycles + 1 : 0;
        if (n.followCycles >= cfg_.followingErrorCycles) {
          latch(BackendFault::FollowingError, n.axis->jointIndex,
                who(n) + ": following error " + value(n, err) + " (window " + value(n, n.axis->followingError) + ") at " +
                    value(n, n.axis->fromCounts(n.actual)) + ", commanded " + value(n, n.axis->fromCounts(n.target)));
          return;
        }
      }
    }
  }

  void publish(bool newFeedback) {
    bool all = true;
    for (const auto& n : nodes_) all = all && n.haveActual;
    std::lock_guard lock(io_.m);
    if (all && newFeedback) {
      io_.measured.resize(static_cast<Eigen::Index>(nodes_.size()));
      for (const auto& n : nodes_) io_.measured[n.axis->jointIndex] = n.axis->fromCounts(n.actual);
      io_.haveMeasured = true;
      ++io_.status.feedbackSequence;
    }
    io_.stats = stats_;
  }

  const CanConfig& cfg_;
  BusThread& thread_;
  SharedIo& io_;
  std::vector<Node> nodes_;
  std::map<int, int> nodeOfId_;
  std::vector<std::unique_ptr<Node>> externals_;
  std::map<int, Node*> externalOfId_;
  QCanBusDevice* device_ = nullptr;
  QTimer* syncTimer_ = nullptr;
  bool connected_ = false, closing_ = false, latched_ = false, firstCommand_ = false;
  Phase phase_ = Phase::Idle;
  int nodesConfigured_ = 0, tpdosThisCycle_ = 0, configGeneration_ = 0;
  std::uint64_t syncsInPhase_ = 0;
  Clock::time_point enableDeadline_{}, lastTick_{};
  CanBackend::Stats stats_;
};

// ------------------------------------------------------------------------------------------------

std::unique_ptr<CanBackend> makeCanBackend(const Manipulator& m, const std::string& description, const CanOverrides& o,
                                           std::string* error) {
  try {
    CanConfig c = loadCanConfig(description, m);
    if (!o.plugin.empty()) c.plugin = o.plugin;
    if (!o.interface.empty()) c.interface = o.interface;
    if (o.bitrate > 0) c.bitrate = o.bitrate;
    if (o.controlRateHz > 0.0) c.controlRateHz = o.controlRateHz;
    return std::make_unique<CanBackend>(std::move(c));
  } catch (const std::exception& e) {
    if (error) *error = e.what();
    return nullptr;
  }
}

std::unique_ptr<CanBackend> makeCanBackend(const Manipulator& m, const std::string& description, const std::string& plugin,
                                           const std::string& interface, std::string* error) {
  CanOverrides o;
  o.plugin = plugin;
  o.interface = interface;
  return makeCanBackend(m, description, o, error);
}

CanBackend::CanBackend(CanConfig config)
    : config_(std::move(config)), io_(std::make_unique<SharedIo>()) {
  io_->measured = JointVector::Zero(static_cast<Eigen::Index>(config_.axes.size()));
}

CanBackend::~CanBackend() { disconnect(); }

bool CanBackend::connect(std::string* error) {
  if (thread_) {
    if (error) *error = "already connected";
    return false;
  }
  if (config_.axes.empty()) {
    if (error) *error = "the CAN configuration has no drives";
    return false;
  }
  const BusLoad load = busLoad(static_cast<int>(config_.axes.size()), config_.controlRateHz, config_.bitrate,
                               config_.heartbeatProducerMs);
  // virtualcan has no bitrate; on a real bus a load over 100 % cannot work at all.
  if (config_.plugin != "virtualcan" && load.load > 1.0) {
    if (error) {
      *error = "bus load " + fmt(100.0 * load.load, 0) + " % at " + fmt(config_.controlRateHz, 0) + " Hz and " +
               std::to_string(config_.bitrate) + " bit/s; this bitrate allows at most " + fmt(load.maxRateHz, 0) + " Hz";
    }
    return false;
  }
  thread_ = std::make_unique<BusThread>("vgt-can-bus");
  // Best effort: without the privilege the bus still runs, with ordinary scheduling.
  if (config_.realtimePriority > 0) thread_->setRealtimePriority(config_.realtimePriority);
  master_ = new CanMaster(config_, *thread_, *io_);
  bool ok = false;
  std::string err;
  thread_->call([&] { ok = master_->open(&err); });
  if (!ok) {
    if (error) *error = err;
    CanMaster* m = master_;
    thread_->call([m] { delete m; });
    master_ = nullptr;
    thread_.reset();
  }
  return ok;
}

void CanBackend::disconnect() {
  if (!thread_) return;
  CanMaster* m = master_;
  thread_->call([m] {
    m->close();
    delete m;
  });
  master_ = nullptr;
  thread_.reset();
}

bool CanBackend::readMeasured(JointVector& measured, BackendStatus& status) {
  std::lock_guard lock(io_->m);
  status = io_->status;
  if (!io_->haveMeasured) return false;
  measured = io_->measured;
  return true;
}

void CanBackend::writeCommand(const JointVector& commanded) {
  // Checked here, on the control thread, so that a bad value never reaches the bus thread.
  std::string why;
  int joint = -1;
  if (commanded.size() != static_cast<Eigen::Index>(config_.axes.size())) {
    why = "command has " + std::to_string(commanded.size()) + " joints, the bus has " + std::to_string(config_.axes.size()) +
          " drives; refused";
  } else {
    for (const auto& a : config_.axes) {
      const double v = commanded[a.jointIndex];
      const double eps = 1e-9;
      if (!std::isfinite(v) || v < a.minPosition - eps || v > a.maxPosition + eps) {
        const auto show = [&](double x) { return fmt(a.angle ? radToDeg(x) : x) + (a.angle ? " deg" : " in"); };
        why = "command " + a.joint + " = " + (std::isfinite(v) ? show(v) : std::string("not a number")) +
              " is outside its limits [" + show(a.minPosition) + ", " + show(a.maxPosition) + "]; refused, every axis holds";
        joint = a.jointIndex;
        break;
      }
    }
  }
  std::lock_guard lock(io_->m);
  if (!why.empty()) {
    if (!io_->refused) {
      io_->refused = true;
      io_->refusedJoint = joint;
      io_->refusedMessage = why;
    }
    io_->commandNew = false;
    return;
  }
  io_->command = commanded;
  io_->commandNew = true;
}

void CanBackend::quickStop() {
  if (master_) master_->quickStopRequested = true;
}

bool CanBackend::resetFault(std::string* error) {
  if (!master_) {
    if (error) *error = "not connected";
    return false;
  }
  {
    std::lock_guard lock(io_->m);
    if (io_->status.state == BackendState::Disconnected) {
      if (error) *error = "not connected";
      return false;
    }
  }
  {
    // Seen at once by the caller; the bus thread takes over within microseconds and latches
    // again if the cause persists.
    std::lock_guard lock(io_->m);
    if (io_->status.state != BackendState::Fault) return true;  // nothing to reset
    io_->status.state = BackendState::Connecting;
    io_->status.fault = BackendFault::None;
    io_->status.faultJoint = -1;
    io_->status.message.clear();
  }
  CanMaster* m = master_;
  thread_->post([m] { m->reset(); });
  return true;
}

CanBackend::SdoResult CanBackend::sdoUpload(int node, std::uint16_t index, std::uint8_t sub) {
  return sdoDownload(node, index, sub, 0, -1);
}

CanBackend::SdoResult CanBackend::sdoDownload(int node, std::uint16_t index, std::uint8_t sub, std::uint32_t value, int size) {
  SdoResult r;
  if (!master_) {
    r.error = "not connected";
    return r;
  }
  const bool upload = size < 0;
  auto promise = std::make_shared<std::promise<SdoResult>>();
  auto future = promise->get_future();
  CanMaster* m = master_;
  thread_->post([m, promise, node, index, sub, value, size, upload] {
    m->sdo(node, upload, index, sub, value, upload ? 0 : size, [promise, index, sub, upload](bool ok, std::uint32_t v, std::uint32_t code) {
      SdoResult res;
      res.ok = ok;
      res.value = v;
      res.abortCode = code;
      if (!ok) {
        res.error = std::string(upload ? "SDO read of " : "SDO write of ") + hex(index, 4) + ":" + hex(sub, 2).substr(2) +
                    (code == sdo::kAbortTimeout ? ": timed out" : ": aborted " + sdo::abortText(code));
      }
      promise->set_value(res);
    });
  });
  if (future.wait_for(std::chrono::milliseconds(config_.sdoTimeoutMs * 20 + 1000)) != std::future_status::ready) {
    r.error = "SDO: no answer from the bus thread";
    return r;
  }
  return future.get();
}

bool CanBackend::waitReady(int timeoutMs, std::string* error) {
  const auto deadline = Clock::now() + std::chrono::milliseconds(timeoutMs);
  while (Clock::now() < deadline) {
    {
      std::lock_guard lock(io_->m);
      if (io_->status.state == BackendState::Ready) return true;
      if (io_->status.state == BackendState::Fault) {
        if (error) *error = io_->status.message;
        return false;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  if (error) *error = "not Ready within " + std::to_string(timeoutMs) + " ms";
  return false;
}

std::chrono::steady_clock::time_point CanBackend::faultTime() const {
  std::lock_guard lock(io_->m);
  return io_->faultTime;
}

CanBackend::Stats CanBackend::stats() const {
  std::lock_guard lock(io_->m);
  return io_->stats;
}

}  // namespace vgt::can
