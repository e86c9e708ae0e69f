#pragma once
// vgt-console's start-up: options (command line or start dialog), the session they open
// (manipulator + backend) and the thin main window that wires the views to it.

#include "vgt/manipulator.hpp"
#include "vgt/widgets/console_model.hpp"
#include "vgt/widgets/runtime_console.hpp"

#include <QDialog>
#include <QMainWindow>
#include <QString>
#include <QStringList>

#include <memory>
#include <optional>

class QComboBox;
class QLineEdit;
class QRadioButton;
class QLabel;

namespace vgt::gui {

class ConsoleHub;
class TrussView;
class JogPanel;
class ReadoutsPanel;
class WaypointsPanel;
class EventLogPanel;
class ChartsPanel;
class ConsoleToolBar;
class ConsoleStatus;

struct StartOptions {
  QString config = "sers-8dof";  // built-in name or file path
  QString backend = "sim";       // sim | can
  // Empty (0): what the description's hardware.can section says (docs/can-interface.md).
  QString canPlugin;
  QString canInterface;
  int canBitrate = 0;
  bool skipDialog = false;  // --config or --backend given
  QString selfTest;         // path of the screenshot, or empty
  QSize size{1280, 800};
  double measureSeconds = 0.0;  // --measure: report fps and loop statistics
  // SCHED_FIFO priority of the control loop; 0: ordinary. On by default, as in ros2_control:
  // on two cores, the console's own software-rendered 3D view delayed ordinary ticks by up
  // to 3.4 ms at p99 (docs/performance.md, Console).
  int realtimePriority = 20;
  bool version = false;
};

// Parse the command line; false and a message on a bad flag.
bool parseStartOptions(const QStringList& args, StartOptions& out, QString* error);

// What a session needs: the manipulator and the runtime with its backend.
struct Session {
  std::shared_ptr<const Manipulator> manipulator;
  std::unique_ptr<RuntimeConsole> backend;
};

// Registers the backends the console offers beyond the core's "sim" ("can"); once per process.
void registerConsoleBackends();

// Load the config, create the backend by name and start connecting (it returns before the
// backend is connected). On failure: nothing, and a message for a person (which file, which
// field, why; or why the backend cannot be created). `threaded` false: the runtime runs in
// virtual time (tests).
std::optional<Session> openSession(const StartOptions& options, QString* error,
                                   bool threaded = true);
// Wait, with the event loop running (a progress dialog after a moment, with Cancel), until
// the session's backend has connected: true; or false with why (no drive answers, a timeout,
// the operator cancelled). The UI stays live meanwhile; nothing blocks on the bus.
bool waitForConnection(Session& session, const StartOptions& options, QString* error);
// openSession and waitForConnection: a connected session, or nothing and the message.
std::optional<Session> startSession(const StartOptions& options, QString* error,
                                    bool threaded = true);

class StartDialog : public QDialog {
  Q_OBJECT
 public:
  explicit StartDialog(const StartOptions& initial, QWidget* parent = nullptr);
  StartOptions options() const;
  void setMessage(const QString& message);

 private:
  StartOptions base_;
  QComboBox* config_ = nullptr;
  QLineEdit* file_ = nullptr;
  QRadioButton* sim_ = nullptr;
  QRadioButton* can_ = nullptr;
  QComboBox* plugin_ = nullptr;
  QLineEdit* interface_ = nullptr;
  QComboBox* bitrate_ = nullptr;
  QLabel* message_ = nullptr;
};

// Only wiring: every behaviour lives in the views or behind ConsoleCommands.
class MainWindow : public QMainWindow {
  Q_OBJECT
 public:
  // `renderer`: which 3D renderer the truss view uses (Auto: Qt3D where it can render).
  MainWindow(Session& session, int rendererChoice = 0, QWidget* parent = nullptr);
  ~MainWindow() override;

  ConsoleHub* hub() const { return hub_; }
  TrussView* trussView() const { return truss_; }
  JogPanel* jogPanel() const { return jog_; }
  ReadoutsPanel* readouts() const { return readouts_; }
  WaypointsPanel* waypoints() const { return waypoints_; }
  EventLogPanel* events() const { return events_; }
  ConsoleToolBar* consoleToolBar() const { return toolbar_; }
  ConsoleStatus* status() const { return status_; }
  void resetLayout();

 protected:
  void closeEvent(QCloseEvent* e) override;

 private:
  QDockWidget* dock(QWidget* w, const QString& title, const char* name, Qt::DockWidgetArea area);

  Session& session_;
  ConsoleHub* hub_ = nullptr;
  TrussView* truss_ = nullptr;
  JogPanel* jog_ = nullptr;
  ReadoutsPanel* readouts_ = nullptr;
  WaypointsPanel* waypoints_ = nullptr;
  EventLogPanel* events_ = nullptr;
  ChartsPanel* charts_ = nullptr;
  ConsoleToolBar* toolbar_ = nullptr;
  ConsoleStatus* status_ = nullptr;
  QByteArray defaultState_;
};

// --self-test: start, render, save a screenshot of the 3D view to `options.selfTest`, exit 0.
int runSelfTest(const StartOptions& options);
// The interactive program.
int runConsole(StartOptions options);

}  // namespace vgt::gui
