#include "can_test_support.hpp"

#include "vgt/can/bus_thread.hpp"

#include <gtest/gtest.h>

#include <QCanBus>
#include <QCanBusDevice>
#include <QLoggingCategory>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <csignal>

#include <thread>

namespace vgt::can::test {

int freePort() {
  // Bind port 0 and read back what the kernel chose; closed again at once, so another process
  // could take it in between, but the window is microseconds.
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  int port = 0;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0) {
    socklen_t len = sizeof a;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
    port = ntohs(a.sin_port);
  }
  ::close(fd);
  return port;
}

namespace {
// The tests measure reaction times of a few milliseconds on a shared 2-core machine; the bus
// threads (server, master, drives) run SCHED_FIFO where allowed. They sleep most of the time.
// Not under ThreadSanitizer: there they are busy several times as long, and SCHED_FIFO threads
// that no longer sleep starve every other thread of the test (the listener, the loop).
#ifdef VGT_TSAN_BUILD
constexpr int kTestRealtimePriority = 0;
#else
constexpr int kTestRealtimePriority = 10;
#endif
}  // namespace
int testRealtimePriority() {
  return kTestRealtimePriority;
}
const int kTestFeedbackMissingCycles = 5;
namespace {

struct Keeper {
  int port = 0;
  std::string interface;
  BusThread thread{"vgt-test-virtualcan-server"};
  Keeper() {
    // The plugin reports every client at info level; the tests' output is about the tests.
    QLoggingCategory::setFilterRules("qt.canbus.plugins.virtualcan.info=false");
    // Every frame passes through the server: on a loaded machine it must not wait for a core.
    if (kTestRealtimePriority > 0) thread.setRealtimePriority(kTestRealtimePriority);
    port = freePort();
    interface = "tcp://127.0.0.1:" + std::to_string(port) + "/can0";
    // The first device of the process starts the server, on this thread, which never ends
    // before the process does. The device itself is closed once it has connected.
    thread.call([this] {
      QCanBusDevice* d =
          QCanBus::instance()->createDevice("virtualcan", QString::fromStdString(interface));
      if (!d) return;
      d->setParent(thread.context());
      QObject::connect(d, &QCanBusDevice::stateChanged, thread.context(),
                       [d](QCanBusDevice::CanBusDeviceState s) {
                         if (s == QCanBusDevice::ConnectedState) d->disconnectDevice();
                       });
      d->connectDevice();
    });
  }
};
Keeper& keeper() {
  static Keeper k;
  return k;
}
}  // namespace

const std::string& privateBus() {
  return keeper().interface;
}
int privateBusPort() {
  return keeper().port;
}

bool makeRig(Rig& rig, const std::function<void(CanConfig&)>& tweak, bool connect) {
  return makeRigOf(rig, "sers-6dof", tweak, connect);
}

bool makeRigOf(Rig& rig, const std::string& manipulator,
               const std::function<void(CanConfig&)>& tweak, bool connect,
               const JointVector& start) {
  rig.manipulator = loadManipulator(manipulator);
  rig.config = defaultCanConfig(*rig.manipulator);
  rig.config.plugin = "virtualcan";
  rig.config.interface = privateBus();
  rig.config.realtimePriority = kTestRealtimePriority;
  // Loopback TCP delivery can be deferred to the kernel's ksoftirqd, which no SCHED_FIFO
  // reaches; on the shared build machine that cost 12 ms now and then. Five cycles (20 ms)
  // instead of the default three keep the tests about the backend. The detection-time checks
  // use this value, so they are as strict as before relative to it.
  rig.config.feedbackMissingCycles = kTestFeedbackMissingCycles;
  if (tweak) tweak(rig.config);
#ifdef VGT_TSAN_BUILD
  // Every frame is several times slower under ThreadSanitizer: the supervision windows widen
  // with it (the detection-time checks use the configured values). A fresh machine, busy with
  // other builds, once left a configuration SDO unanswered for 300 ms under TSan.
  rig.config.sdoTimeoutMs *= 10;
  rig.config.heartbeatTimeoutMs *= 3;
  rig.config.feedbackMissingCycles *= 3;
#endif
#ifdef VGT_ASAN_BUILD
  // Under AddressSanitizer the loopback bus went without delivering feedback for 20 ms on a
  // fresh 2-core root, and for 40 ms on an idle one, with the master's SYNC on time (longest
  // gap 4.9 ms): the window is four times as wide there (the detection-time checks use the
  // configured value).
  rig.config.feedbackMissingCycles *= 4;
#endif
  rig.drives = std::make_unique<DriveEmulator>(
      rig.config, start.size() > 0 ? start : *rig.manipulator->startReal);
  if (const auto started = rig.drives->start(); !started) {
    ADD_FAILURE() << "drive emulator: " << started.error();
    return false;
  }
  std::string err;
  rig.backend = std::make_unique<CanBackend>(rig.config);
  if (!connect) return true;
  if (const Result<> connected = rig.backend->connect(); !connected) {
    ADD_FAILURE() << "connect: " << connected.error();
    return false;
  }
  if (!becomesReady(*rig.backend, 5000, err)) {
    ADD_FAILURE() << "not ready: " << err;
    return false;
  }
  return true;
}

bool becomesReady(CanBackend& b, int timeoutMs, std::string& why) {
  const auto ready = b.waitReady(timeoutMs);
  why = ready.error();
  return ready.ok();
}

LoopResult runLoop(CanBackend& b, double seconds, double periodS,
                   const std::function<JointVector(double, const JointVector&)>& command,
                   bool stopAtFault) {
  LoopResult r;
  const auto t0 = Clock::now();
  auto next = t0;
  const auto period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(periodS));
  JointVector measured;
  while (Clock::now() - t0 < std::chrono::duration<double>(seconds)) {
    BackendStatus s;
    const bool have = b.readMeasured(measured, s);
    r.status = s;
    if (s.state == BackendState::Fault) {
      if (!r.faulted) {
        r.faultSeen = Clock::now();
        const auto st = b.stats();
        // Scheduling of the bus thread, for when a timing test fails on a loaded machine.
        r.status.message += " [bus thread: longest SYNC gap " + std::to_string(st.maxSyncGapMs) +
                            " ms, " + std::to_string(st.lateTicks) + " late ticks]";
      }
      r.faulted = true;
      if (stopAtFault) break;
    }
    if (have) {
      r.lastMeasured = measured;
      if (s.state == BackendState::Ready) {
        r.lastCommand = command(std::chrono::duration<double>(Clock::now() - t0).count(), measured);
        b.writeCommand(r.lastCommand);
      }
    }
    ++r.cycles;
    next += period;
    std::this_thread::sleep_until(next);
  }
  return r;
}

double ms(Clock::duration d) {
  return std::chrono::duration<double, std::milli>(d).count();
}

bool waitForFault(CanBackend& b, BackendStatus& status, double limitMs) {
  const auto until =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(
                         std::chrono::duration<double, std::milli>(limitMs * kTimingSlack));
  JointVector measured;
  for (;;) {
    b.readMeasured(measured, status);
    if (status.state == BackendState::Fault) return true;
    if (Clock::now() >= until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

ChildProgram::ChildProgram() {
  ensureQtApplication();
  process.setProcessChannelMode(QProcess::MergedChannels);
  // Runs in the child between fork and exec: it dies with its parent, however the parent ends.
  process.setChildProcessModifier([] { ::prctl(PR_SET_PDEATHSIG, SIGKILL); });
}

ChildProgram::~ChildProgram() {
  kill();
}

bool ChildProgram::start(const QString& program, const QStringList& args) {
  process.start(program, args);
  return process.waitForStarted(5000);
}

bool ChildProgram::waitForOutput(const std::string& text, double seconds) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(seconds);
  while (output.find(text) == std::string::npos) {
    if (Clock::now() > deadline || process.state() == QProcess::NotRunning) {
      output += process.readAll().toStdString();
      return output.find(text) != std::string::npos;
    }
    process.waitForReadyRead(50);
    output += process.readAll().toStdString();
  }
  return true;
}

void ChildProgram::readFor(double seconds) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < deadline && process.state() != QProcess::NotRunning) {
    process.waitForReadyRead(50);
    output += process.readAll().toStdString();
  }
}

void ChildProgram::kill() {
  if (process.state() == QProcess::NotRunning) return;
  process.kill();
  process.waitForFinished(3000);
  output += process.readAll().toStdString();
}

bool DriveSim::start(const std::string& config, QStringList extra) {
#ifndef VGT_DRIVE_SIM
  (void)config;
  (void)extra;
  output = "this build has no vgt-drive-sim";
  return false;
#else
  QLoggingCategory::setFilterRules("qt.canbus.plugins.virtualcan.info=false");
  interface = "tcp://127.0.0.1:" + std::to_string(freePort()) + "/can0";
  QStringList args{
      "--config",        QString::fromStdString(config),    "--can-plugin", "virtualcan",
      "--can-interface", QString::fromStdString(interface), "--realtime",   "10"};
  args += extra;
  if (!ChildProgram::start(VGT_DRIVE_SIM, args)) return false;
  // It prints its banner once its device is connected, i.e. once it hosts the server.
  return waitForOutput("waiting for the master", 10.0);
#endif
}

}  // namespace vgt::can::test
