#include "session.hpp"

#include "vgt/can/can_backend.hpp"
#include "vgt/config.hpp"
#include "vgt/controller/obstacle_file.hpp"
#include "vgt/recording/session_recorder.hpp"
#include "vgt/widgets/cell_file.hpp"
#include "vgt/widgets/recorded_session.hpp"

#include <QCanBus>
#include <QElapsedTimer>
#include <QEventLoop>
#include <QObject>
#include <QProgressDialog>
#include <QTimer>
#include <map>

#include <mutex>
#include <string>

namespace vgt::gui {

void registerConsoleBackends() {
  static std::once_flag once;
  std::call_once(once, [] { vgt::can::registerCanBackend(); });
}

namespace {
// "Backend: can (plugin virtualcan, interface can0, 1000000 bit/s)", for messages.
QString backendDescription(const StartOptions& o) {
  if (o.backend != "can") return QString("Backend: %1 (simulated drives)").arg(o.backend);
  const QString fromDescription = QObject::tr("from the description");
  return QString("Backend: can (plugin %1, interface %2, bitrate %3; plugins on this machine: %4)")
      .arg(o.canPlugin.isEmpty() ? fromDescription : o.canPlugin,
           o.canInterface.isEmpty() ? fromDescription : o.canInterface,
           o.canBitrate > 0 ? QString("%1 bit/s").arg(o.canBitrate) : fromDescription,
           QCanBus::instance()->plugins().join(", "));
}

// The session's recording, from before the first cycle (docs/recording.md). A recording that
// cannot start does not stop the session: the event log says why.
void startRecording(RuntimeConsole& rc, const StartOptions& o, const std::string& cellText,
                    bool threaded) {
  if (!o.record) {
    rc.noteInfo("recording off (--no-record)");
    return;
  }
  // Tests and self-tests do not fill the operator's recordings directory.
  if (o.recordDir.isEmpty() && (!threaded || !o.selfTest.isEmpty())) return;
  RecordingOptions ro;
  ro.directory = o.recordDir.toStdString();
  ro.cell = cellText;
  ro.settings = QString(R"({"program": "vgt-console", "config": "%1", "backend": "%2"})")
                    .arg(QString(o.config).replace('\\', "\\\\").replace('"', "\\\""), o.backend)
                    .toStdString();
  const Result<std::string> started = rc.runtime().startRecording(ro);
  if (started)
    rc.noteInfo("recording to " + *started);
  else
    rc.noteWarning("recording off: " + started.error());
}
}  // namespace

namespace {
// A vgt-runtime elsewhere on the DDS domain: the manipulator is the one it runs.
std::optional<Session> openRemoteSession(const StartOptions& o, QString* error) {
  remote::RemoteOptions ro;
  ro.runtime = o.connect.toStdString();
  if (o.domain >= 0) ro.domain = static_cast<dds_domainid_t>(o.domain);
  auto made = remote::RemoteConsole::connect(ro);
  if (!made) {
    if (error)
      *error = QString("The remote runtime \"%1\" cannot be reached.\n\nProblem: %2")
                   .arg(o.connect, QString::fromStdString(made.error()));
    return std::nullopt;
  }
  Session s;
  s.remote = std::move(made).value();
  s.manipulator = s.remote->manipulator();
  return s;
}
}  // namespace

std::optional<Session> openSession(const StartOptions& o, QString* error, bool threaded) {
  if (!o.connect.isEmpty()) return openRemoteSession(o, error);
  Session s;
  try {
    s.manipulator = std::shared_ptr<const Manipulator>(loadManipulator(o.config.toStdString()));
  } catch (const ConfigError& e) {
    if (error)
      *error =
          QString("The manipulator description cannot be used.\n\nFile: %1\nField: %2\nProblem: %3")
              .arg(QString::fromStdString(e.file()),
                   QString::fromStdString(e.path().empty() ? "(whole file)" : e.path()),
                   QString::fromStdString(e.reason()));
    return std::nullopt;
  } catch (const std::exception& e) {
    if (error)
      *error = QString("The manipulator \"%1\" cannot be loaded:\n%2").arg(o.config, e.what());
    return std::nullopt;
  }
  registerConsoleBackends();
  RuntimeConsole::Options ro;
  ro.backend = o.backend.toStdString();
  ro.backendOptions.configDescription = o.config.toStdString();
  if (o.backend == "can") {
    // The CAN backend's own settings (core/can/src/can_registration.cpp).
    std::map<std::string, std::string>& p = ro.backendOptions.parameters;
    if (!o.canPlugin.isEmpty()) p["plugin"] = o.canPlugin.toStdString();
    if (!o.canInterface.isEmpty()) p["interface"] = o.canInterface.toStdString();
    if (o.canBitrate > 0) p["bitrate"] = std::to_string(o.canBitrate);
    // Configuring and enabling the drives takes the CAN backend up to its own timeouts (the
    // CiA 402 enable alone may take 2 s); it fails by itself, with the reason, when a drive
    // does not answer. The runtime's limit only catches a backend that never says anything.
    ro.runtime.connectTimeout = 10.0;
  }
  ro.virtualTime = !threaded;
  ro.runtime.realtimePriority = o.realtimePriority;
  auto made = RuntimeConsole::create(s.manipulator, ro);
  if (!made) {
    if (error)
      *error = QString("The %1 backend cannot be opened.\n\n%2\nProblem: %3")
                   .arg(o.backend, backendDescription(o), QString::fromStdString(made.error()));
    return std::nullopt;
  }
  s.backend = std::move(made).value();
  // The cell before the first cycle: the controller never runs without the obstacles it was
  // given.
  std::string cellText;  // for the recording
  if (!o.obstacles.isEmpty()) {
    CellLoad cell = loadCellFile(o.obstacles);
    if (!cell.ok()) {
      if (error) *error = cell.error;
      return std::nullopt;
    }
    cellText = writeObstacleSet(cell.cell);
    s.backend->setCell(std::move(cell.cell), o.obstacles.toStdString());
  } else {
    CellLoad cell = loadDescriptionCell(*s.manipulator);
    if (!cell.ok()) {
      if (error) *error = cell.error;
      return std::nullopt;
    }
    if (!cell.source.isEmpty()) {
      cellText = writeObstacleSet(cell.cell);
      s.backend->setCell(std::move(cell.cell), cell.source.toStdString());
    }
  }
  if (o.clearance >= 0.0) s.backend->setClearance(o.clearance);
  startRecording(*s.backend, o, cellText, threaded);
  s.backend->connect();
  return s;
}

namespace {
// A remote runtime has connected its backend once its state says so.
bool waitForRemote(remote::RemoteConsole& rc, const StartOptions& o, QString* error) {
  QEventLoop loop;
  QTimer poll;
  QElapsedTimer clock;
  clock.start();
  ConsoleState s;
  bool ok = false;
  QObject::connect(&poll, &QTimer::timeout, &loop, [&] {
    rc.snapshot(s);
    ok = s.connected || s.recoverableJoint >= 0;
    if (ok || clock.elapsed() > 10000) loop.quit();
  });
  poll.start(20);
  loop.exec();
  if (!ok && error)
    *error = QString(
                 "The remote runtime \"%1\" did not report a connected backend.\n\n"
                 "State: %2\n%3")
                 .arg(o.connect, QString::fromStdString(s.backendState),
                      QString::fromStdString(s.backendMessage));
  return ok;
}
}  // namespace

bool waitForConnection(Session& session, const StartOptions& o, QString* error) {
  if (session.remote) return waitForRemote(*session.remote, o, error);
  RuntimeConsole& rc = *session.backend;
  const bool virtualTime = rc.options().virtualTime;
  // The runtime fails by itself within its connect timeout; this bound only guards the UI
  // against a runtime that never answers at all.
  const int limitMs = static_cast<int>(rc.options().runtime.connectTimeout * 1000) + 5000;
  QProgressDialog progress(
      QObject::tr("Connecting to the %1 backend…\n%2").arg(o.backend, backendDescription(o)),
      QObject::tr("Cancel"), 0, 0);
  progress.setWindowTitle(QObject::tr("VGT console — connecting"));
  progress.setObjectName("connectProgress");
  progress.setMinimumDuration(400);  // a simulated backend connects before it would show
  progress.setAutoReset(false);
  QEventLoop loop;
  QTimer poll;
  QElapsedTimer clock;
  clock.start();
  QString why;
  bool ok = false;
  ConsoleState s;
  QObject::connect(&poll, &QTimer::timeout, &loop, [&] {
    if (virtualTime) rc.advance(rc.options().runtime.period);
    if (!rc.snapshot(s)) return;
    if (s.connected || s.recoverableJoint >= 0) {
      // A joint measured outside its limits is a fault of the main window, which offers its
      // recovery; refusing to start would leave the operator no way to give it.
      ok = true;
    } else if (!s.connectError.empty()) {
      why = QString::fromStdString(s.connectError);
    } else if (progress.wasCanceled()) {
      why = QObject::tr("cancelled by the operator");
    } else if (clock.elapsed() > limitMs) {
      why = QObject::tr("no answer from the backend within %1 s").arg(limitMs / 1000);
    } else {
      return;
    }
    loop.quit();
  });
  poll.start(virtualTime ? 0 : 20);
  loop.exec();
  progress.reset();
  if (!ok && error)
    *error =
        QString("The %1 backend did not connect.\n\n%2\nProblem: %3\n\n%4")
            .arg(o.backend, backendDescription(o), why,
                 o.backend == "can"
                     ? QObject::tr(
                           "Check that the drives are powered and on this bus (or that "
                           "vgt-drive-sim serves this interface), or choose the simulated backend.")
                     : QObject::tr("Choose another backend or manipulator."));
  return ok;
}

std::optional<Session> startSession(const StartOptions& o, QString* error, bool threaded) {
  auto session = openSession(o, error, threaded);
  if (!session || !waitForConnection(*session, o, error)) return std::nullopt;
  return session;
}

std::optional<Session> openReplaySession(const QString& path, QString* error) {
  Result<RecordedSession> r = openRecordedSession(path.toStdString());
  if (!r) {
    if (error)
      *error = QString("The recording cannot be replayed.\n\nFile: %1\nProblem: %2")
                   .arg(path, QString::fromStdString(r.error()));
    return std::nullopt;
  }
  Session s;
  s.manipulator = std::move(r->manipulator);
  s.replay = std::move(r->console);
  return s;
}

}  // namespace vgt::gui
