#include "console_app.hpp"

#include "vgt/can/can_backend.hpp"
#include "vgt/config.hpp"
#include "vgt/version.hpp"
#include "vgt/widgets/panels.hpp"
#include "vgt/widgets/truss_view.hpp"

#include <QAction>
#include <QApplication>
#include <QCanBus>
#include <QCloseEvent>
#include <QComboBox>
#include <QCommandLineParser>
#include <QDialogButtonBox>
#include <QDockWidget>
#include <QElapsedTimer>
#include <QFile>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QMenuBar>
#include <QMessageBox>
#include <QProgressDialog>
#include <QPushButton>
#include <QRadioButton>
#include <QRegularExpression>
#include <QScreen>
#include <QSettings>
#include <QStatusBar>
#include <QTimer>
#include <QVBoxLayout>

#include <algorithm>
#include <cstdio>
#include <mutex>
#include <string>
#include <vector>

namespace vgt::gui {

bool parseStartOptions(const QStringList& args, StartOptions& o, QString* error) {
  QCommandLineParser p;
  p.setApplicationDescription("VGT operator console");
  p.addHelpOption();
  const QCommandLineOption version("version", "Print the version and exit.");
  const QCommandLineOption config("config", "Manipulator: a built-in name or a description file.",
                                  "name|file");
  const QCommandLineOption backend("backend", "Backend: sim (default) or can.", "sim|can");
  const QCommandLineOption plugin("can-plugin", "Qt SerialBus plugin (socketcan, virtualcan).",
                                  "plugin");
  const QCommandLineOption iface("can-interface",
                                 "CAN interface (can0, tcp://127.0.0.1:35468/can0).", "interface");
  const QCommandLineOption bitrate("can-bitrate", "CAN bitrate in bit/s.", "bitrate");
  const QCommandLineOption selfTest(
      "self-test", "Start, render the 3D view, save it as PNG to <path>, exit 0.", "path");
  const QCommandLineOption size("size", "Window size for --self-test, e.g. 1280x720.", "WxH");
  const QCommandLineOption measure(
      "measure",
      "With --self-test: jog for <s> seconds and report the 3D frame rate "
      "and the control loop period statistics as JSON.",
      "s");
  const QCommandLineOption realtime(
      "realtime-priority",
      "Run the control loop SCHED_FIFO at this priority (1-99, default 20; "
      "0: ordinary scheduling). Needs CAP_SYS_NICE or an rtprio limit, "
      "else a warning and ordinary scheduling.",
      "priority");
  p.addOptions(
      {version, config, backend, plugin, iface, bitrate, selfTest, size, measure, realtime});
  if (!p.parse(args)) {
    if (error) *error = p.errorText();
    return false;
  }
  if (p.isSet("help")) {
    if (error) *error = p.helpText();
    return false;
  }
  o.version = p.isSet(version);
  if (p.isSet(config)) o.config = p.value(config);
  if (p.isSet(backend)) o.backend = p.value(backend);
  if (p.isSet(plugin)) o.canPlugin = p.value(plugin);
  if (p.isSet(iface)) o.canInterface = p.value(iface);
  if (p.isSet(bitrate)) {
    bool ok = false;
    o.canBitrate = p.value(bitrate).toInt(&ok);
    if (!ok || o.canBitrate <= 0) {
      if (error) *error = "--can-bitrate: expected a positive integer";
      return false;
    }
  }
  if (o.backend != "sim" && o.backend != "can") {
    if (error) *error = QString("--backend: \"%1\" is not sim or can").arg(o.backend);
    return false;
  }
  o.skipDialog = p.isSet(config) || p.isSet(backend) || p.isSet(plugin) || p.isSet(iface);
  o.selfTest = p.value(selfTest);
  if (p.isSet(size)) {
    const QStringList wh = p.value(size).split('x');
    if (wh.size() != 2 || wh[0].toInt() < 320 || wh[1].toInt() < 240) {
      if (error) *error = "--size: expected WxH, at least 320x240";
      return false;
    }
    o.size = QSize(wh[0].toInt(), wh[1].toInt());
  }
  if (p.isSet(measure)) o.measureSeconds = p.value(measure).toDouble();
  if (p.isSet(realtime)) {
    bool ok = false;
    o.realtimePriority = p.value(realtime).toInt(&ok);
    if (!ok || o.realtimePriority < 0 || o.realtimePriority > 99) {
      if (error) *error = "--realtime-priority: expected an integer from 0 (off) to 99";
      return false;
    }
  }
  return true;
}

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
}  // namespace

std::optional<Session> openSession(const StartOptions& o, QString* error, bool threaded) {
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
  std::string why;
  s.backend = RuntimeConsole::create(s.manipulator, ro, &why);
  if (!s.backend) {
    if (error)
      *error = QString("The %1 backend cannot be opened.\n\n%2\nProblem: %3")
                   .arg(o.backend, backendDescription(o), QString::fromStdString(why));
    return std::nullopt;
  }
  s.backend->connect();
  return s;
}

bool waitForConnection(Session& session, const StartOptions& o, QString* error) {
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

// ---------------------------------------------------------------------------------------------

StartDialog::StartDialog(const StartOptions& initial, QWidget* parent)
    : QDialog(parent), base_(initial) {
  setWindowTitle(tr("VGT console — start"));
  setObjectName("startDialog");
  auto* lay = new QVBoxLayout(this);
  auto* man = new QGroupBox(tr("Manipulator"), this);
  auto* mf = new QFormLayout(man);
  config_ = new QComboBox(man);
  config_->setObjectName("startConfig");
  for (const auto& n : builtinConfigNames()) config_->addItem(QString::fromStdString(n));
  config_->addItem(tr("From file…"));
  file_ = new QLineEdit(man);
  file_->setObjectName("startFile");
  auto* browse = new QPushButton(tr("Browse…"), man);
  auto* fileRow = new QHBoxLayout();
  fileRow->addWidget(file_);
  fileRow->addWidget(browse);
  mf->addRow(tr("Built-in"), config_);
  mf->addRow(tr("File"), fileRow);
  const int idx = config_->findText(initial.config);
  if (idx >= 0)
    config_->setCurrentIndex(idx);
  else {
    config_->setCurrentIndex(config_->count() - 1);
    file_->setText(initial.config);
  }
  auto syncFile = [this] { file_->setEnabled(config_->currentIndex() == config_->count() - 1); };
  connect(config_, &QComboBox::currentIndexChanged, this, syncFile);
  syncFile();
  connect(browse, &QPushButton::clicked, this, [this] {
    const QString f = QFileDialog::getOpenFileName(this, tr("Manipulator description"), {},
                                                   tr("Descriptions (*.json)"));
    if (!f.isEmpty()) {
      config_->setCurrentIndex(config_->count() - 1);
      file_->setText(f);
    }
  });
  lay->addWidget(man);

  auto* be = new QGroupBox(tr("Backend"), this);
  auto* bf = new QFormLayout(be);
  sim_ = new QRadioButton(tr("Simulated"), be);
  can_ = new QRadioButton(tr("CAN (CANopen / CiA 402)"), be);
  sim_->setObjectName("startSim");
  can_->setObjectName("startCan");
  (initial.backend == "can" ? can_ : sim_)->setChecked(true);
  bf->addRow(sim_);
  bf->addRow(can_);
  // The first entry of each means "what the description's hardware.can section says".
  plugin_ = new QComboBox(be);
  plugin_->setObjectName("startCanPlugin");
  plugin_->addItem(tr("from the description"), QString());
  for (const QString& p : QCanBus::instance()->plugins()) plugin_->addItem(p, p);
  if (!initial.canPlugin.isEmpty() && plugin_->findData(initial.canPlugin) < 0)
    plugin_->addItem(initial.canPlugin, initial.canPlugin);
  plugin_->setCurrentIndex(std::max(0, plugin_->findData(initial.canPlugin)));
  interface_ = new QLineEdit(initial.canInterface, be);
  interface_->setObjectName("startCanInterface");
  interface_->setPlaceholderText(
      tr("from the description (e.g. can0, tcp://127.0.0.1:35468/can0)"));
  bitrate_ = new QComboBox(be);
  bitrate_->addItem(tr("from the description"), 0);
  for (int b : {125000, 250000, 500000, 1000000}) bitrate_->addItem(QString::number(b), b);
  if (initial.canBitrate > 0 && bitrate_->findData(initial.canBitrate) < 0)
    bitrate_->addItem(QString::number(initial.canBitrate), initial.canBitrate);
  bitrate_->setCurrentIndex(std::max(0, bitrate_->findData(initial.canBitrate)));
  bf->addRow(tr("Plugin"), plugin_);
  bf->addRow(tr("Interface"), interface_);
  bf->addRow(tr("Bitrate (bit/s)"), bitrate_);
  auto syncCan = [this] {
    for (QWidget* w : {static_cast<QWidget*>(plugin_), static_cast<QWidget*>(interface_),
                       static_cast<QWidget*>(bitrate_)})
      w->setEnabled(can_->isChecked());
  };
  connect(can_, &QRadioButton::toggled, this, syncCan);
  syncCan();
  lay->addWidget(be);
  message_ = new QLabel(this);
  message_->setObjectName("startMessage");
  message_->setWordWrap(true);
  message_->setStyleSheet("color: #b00000");
  message_->hide();
  lay->addWidget(message_);
  auto* bb = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, this);
  bb->button(QDialogButtonBox::Ok)->setText(tr("Start"));
  connect(bb, &QDialogButtonBox::accepted, this, &QDialog::accept);
  connect(bb, &QDialogButtonBox::rejected, this, &QDialog::reject);
  lay->addWidget(bb);
}

void StartDialog::setMessage(const QString& m) {
  message_->setText(m);
  message_->setVisible(!m.isEmpty());
}

StartOptions StartDialog::options() const {
  StartOptions o = base_;
  o.config =
      config_->currentIndex() == config_->count() - 1 ? file_->text() : config_->currentText();
  o.backend = can_->isChecked() ? "can" : "sim";
  o.canPlugin = plugin_->currentData().toString();
  o.canInterface = interface_->text().trimmed();
  o.canBitrate = bitrate_->currentData().toInt();
  return o;
}

// ---------------------------------------------------------------------------------------------

MainWindow::MainWindow(Session& session, int rendererChoice, QWidget* parent)
    : QMainWindow(parent), session_(session) {
  setObjectName("mainWindow");
  setWindowTitle(
      QString("VGT console — %1 [*]").arg(QString::fromStdString(session.manipulator->name())));
  setDockOptions(AnimatedDocks | AllowNestedDocks | AllowTabbedDocks);
  ConsoleCommands* cmd = session.backend.get();
  hub_ = new ConsoleHub(session.backend.get(), this);

  truss_ =
      new TrussView(session.manipulator, static_cast<TrussView::Renderer>(rendererChoice), this);
  setCentralWidget(truss_);
  toolbar_ = new ConsoleToolBar(cmd, this);
  addToolBar(Qt::TopToolBarArea, toolbar_);
  jog_ = new JogPanel(session.manipulator, cmd, this);
  readouts_ = new ReadoutsPanel(session.manipulator, this);
  waypoints_ = new WaypointsPanel(session.manipulator, cmd, this);
  events_ = new EventLogPanel(cmd, this);
  charts_ = new ChartsPanel(session.manipulator, this);
  status_ = new ConsoleStatus(statusBar());

  QDockWidget* jogDock = dock(jog_, tr("Jog"), "dockJog", Qt::LeftDockWidgetArea);
  QDockWidget* wpDock = dock(waypoints_, tr("Waypoints"), "dockWaypoints", Qt::LeftDockWidgetArea);
  QDockWidget* roDock = dock(readouts_, tr("Readouts"), "dockReadouts", Qt::RightDockWidgetArea);
  QDockWidget* evDock =
      dock(events_, tr("Events and faults"), "dockEvents", Qt::BottomDockWidgetArea);
  QDockWidget* chDock = dock(charts_, tr("Strip charts"), "dockCharts", Qt::BottomDockWidgetArea);
  tabifyDockWidget(jogDock, wpDock);
  jogDock->raise();
  splitDockWidget(evDock, chDock, Qt::Horizontal);
  // The 3D view gets most of the window; the docks start narrow.
  resizeDocks({jogDock, roDock}, {300, 430}, Qt::Horizontal);
  resizeDocks({evDock}, {190}, Qt::Vertical);

  connect(hub_, &ConsoleHub::stateChanged, truss_, &TrussView::setState);
  connect(hub_, &ConsoleHub::stateChanged, jog_, &JogPanel::setState);
  connect(hub_, &ConsoleHub::stateChanged, readouts_, &ReadoutsPanel::setState);
  connect(hub_, &ConsoleHub::stateChanged, waypoints_, &WaypointsPanel::setState);
  connect(hub_, &ConsoleHub::stateChanged, events_, &EventLogPanel::setState);
  connect(hub_, &ConsoleHub::stateChanged, charts_, &ChartsPanel::setState);
  connect(hub_, &ConsoleHub::stateChanged, toolbar_, &ConsoleToolBar::setState);
  connect(hub_, &ConsoleHub::stateChanged, status_, &ConsoleStatus::setState);
  connect(toolbar_, &ConsoleToolBar::incrementChanged, jog_, &JogPanel::setIncrement);
  connect(waypoints_, &WaypointsPanel::waypointsChanged, truss_, &TrussView::setWaypoints);
  connect(waypoints_, &WaypointsPanel::dirtyChanged, this,
          [this](bool d) { setWindowModified(d); });

  QMenu* file = menuBar()->addMenu(tr("&File"));
  connect(file->addAction(tr("&Teach waypoint"), QKeySequence(Qt::CTRL | Qt::Key_T)),
          &QAction::triggered, waypoints_, [this] { waypoints_->teach(); });
  connect(file->addAction(tr("&Save program…"), QKeySequence::Save), &QAction::triggered,
          waypoints_, [this] { waypoints_->findChild<QPushButton*>("wpSave")->click(); });
  connect(file->addAction(tr("&Load program…"), QKeySequence::Open), &QAction::triggered,
          waypoints_, [this] { waypoints_->findChild<QPushButton*>("wpLoad")->click(); });
  file->addSeparator();
  connect(file->addAction(tr("&Quit"), QKeySequence::Quit), &QAction::triggered, this,
          &QWidget::close);
  QMenu* view = menuBar()->addMenu(tr("&View"));
  connect(view->addAction(tr("Iso"), QKeySequence(Qt::Key_F5)), &QAction::triggered, truss_,
          [this] { truss_->setPreset(ViewPreset::Iso); });
  connect(view->addAction(tr("Top"), QKeySequence(Qt::Key_F6)), &QAction::triggered, truss_,
          [this] { truss_->setPreset(ViewPreset::Top); });
  connect(view->addAction(tr("Side"), QKeySequence(Qt::Key_F7)), &QAction::triggered, truss_,
          [this] { truss_->setPreset(ViewPreset::Side); });
  connect(view->addAction(tr("Fit"), QKeySequence(Qt::Key_F8)), &QAction::triggered, truss_,
          [this] { truss_->fit(); });
  view->addSeparator();
  for (QDockWidget* d : {jogDock, wpDock, roDock, evDock, chDock})
    view->addAction(d->toggleViewAction());
  view->addSeparator();
  connect(view->addAction(tr("Reset layout")), &QAction::triggered, this, &MainWindow::resetLayout);
  QMenu* help = menuBar()->addMenu(tr("&Help"));
  connect(help->addAction(tr("About")), &QAction::triggered, this, [this] {
    QMessageBox::about(this, tr("About"),
                       QString("vgt-console %1\nSee docs/user-guide.md.").arg(vgt::kVersion));
  });

  // The layout as the code builds it, for "Reset layout"; then the operator's saved one.
  defaultState_ = saveState();
  QSettings settings;
  restoreGeometry(settings.value("mainWindow/geometry").toByteArray());
  restoreState(settings.value("mainWindow/state").toByteArray());
  hub_->pump();
}

MainWindow::~MainWindow() = default;

QDockWidget* MainWindow::dock(QWidget* w, const QString& title, const char* name,
                              Qt::DockWidgetArea area) {
  auto* d = new QDockWidget(title, this);
  d->setObjectName(name);  // the key QSettings remembers the layout by
  d->setWidget(w);
  d->setFeatures(QDockWidget::DockWidgetMovable | QDockWidget::DockWidgetFloatable |
                 QDockWidget::DockWidgetClosable);
  addDockWidget(area, d);
  return d;
}

void MainWindow::resetLayout() {
  restoreState(defaultState_);
}

void MainWindow::closeEvent(QCloseEvent* e) {
  if (!waypoints_->maybeKeepChanges()) {
    e->ignore();
    return;
  }
  QSettings settings;
  settings.setValue("mainWindow/geometry", saveGeometry());
  settings.setValue("mainWindow/state", saveState());
  session_.backend->stopMotion();
  e->accept();
}

// ---------------------------------------------------------------------------------------------

namespace {
// The machine's load while measuring, for the record (the figures mean little without it).
std::string loadAverage() {
  QFile f("/proc/loadavg");
  if (!f.open(QIODevice::ReadOnly)) return "unknown";
  const QStringList parts = QString::fromLatin1(f.readLine()).split(' ');
  return parts.size() >= 3 ? QStringList(parts.mid(0, 3)).join(' ').toStdString() : "unknown";
}
}  // namespace

int runSelfTest(const StartOptions& o) {
  QString err;
  auto session = startSession(o, &err);
  if (!session) {
    std::fprintf(stderr, "vgt-console --self-test: %s\n", err.toLocal8Bit().constData());
    return 2;
  }
  MainWindow w(*session);
  w.resize(o.size);
  w.show();
  w.hub()->start();
  int rc = 1;
  QElapsedTimer clock;
  clock.start();
  // Let the view render a few frames; with --measure, jog for S seconds while sampling the
  // frame rate once a second, then capture.
  const int warmUpMs = 1500;
  QTimer jog, sample;
  std::vector<double> fps;
  double travel = 0.0;
  const Eigen::Vector3d start = w.hub()->state().toolInBase.translation();
  Eigen::Vector3d last = start;
  bool up = true;
  // How late the UI thread runs the 50 ms refresh: the deadman stops a jog after 150 ms.
  QElapsedTimer sinceTick;
  qint64 worstGapMs = 0;
  int lateTicks = 0;
  if (o.measureSeconds > 0) {
    session->backend->enable(true);
    session->backend->setSpeedOverride(1.0);
    QObject::connect(&jog, &QTimer::timeout, [&] {
      if (sinceTick.isValid() && clock.elapsed() > warmUpMs) {
        worstGapMs = std::max(worstGapMs, sinceTick.elapsed());
        lateTicks += sinceTick.elapsed() > 100;
      }
      sinceTick.start();
      const ConsoleState& s = w.hub()->state();
      const Eigen::Vector3d p = s.toolInBase.translation();
      travel += (p - last).norm();
      last = p;
      // A jog sent before the enable has landed would be refused (and stay refused while held).
      if (s.mode != ConsoleMode::Enabled && s.mode != ConsoleMode::Jogging) return;
      // Up and down between 1 and 7 in above the start (the SERS starts with theta2 on its
      // limit, so going below the start would stop at it), reversing by position, not by
      // time: a refresh the UI thread delivers late only shortens one stroke.
      if (p.z() > start.z() + 7.0) up = false;
      if (p.z() < start.z() + 1.0) up = true;
      Twist t = Twist::Zero();
      t[2] = up ? 0.5 : -0.5;
      session->backend->jogCartesian(t);
    });
    jog.start(50);
    QObject::connect(&sample, &QTimer::timeout, [&] {
      if (clock.elapsed() > warmUpMs) fps.push_back(w.trussView()->framesPerSecond());
    });
    sample.start(1000);
  }
  const int waitMs = warmUpMs + static_cast<int>(o.measureSeconds * 1000);
  int deadmanStops = 0;
  QTimer::singleShot(waitMs, &w, [&] {
    jog.stop();
    sample.stop();
    // Counted now: releasing the jog to end the measurement stops it 150 ms later, and that
    // stop is not one of the UI thread's late refreshes.
    for (const auto& e : w.hub()->state().events)
      deadmanStops += e.text.find("deadman released") != std::string::npos;
    // The whole window as the X server shows it (with the GL content), next to the 3D view's
    // own capture: <path>-window.png.
    if (QScreen* scr = w.screen()) {
      QString wp = o.selfTest;
      wp.replace(QRegularExpression("\\.png$"), "");
      scr->grabWindow(w.winId()).save(wp + "-window.png");
    }
    w.trussView()->capture([&](const QImage& img) {
      if (img.isNull() || !img.save(o.selfTest)) {
        std::fprintf(stderr, "vgt-console --self-test: no image captured or cannot write %s\n",
                     o.selfTest.toLocal8Bit().constData());
        rc = 1;
      } else {
        if (fps.empty()) fps.push_back(w.trussView()->framesPerSecond());
        double mean = 0.0;
        for (double f : fps) mean += f / static_cast<double>(fps.size());
        const LoopStatistics st = session->backend->runtime().statistics();
        const char* realtime = o.realtimePriority > 0 ? "refused" : "off";
        for (const auto& e : w.hub()->state().events)
          if (e.text.find("control loop at real-time priority") != std::string::npos)
            realtime = "on";
        std::printf(
            "{\"screenshot\": \"%s\", \"width\": %d, \"height\": %d, \"renderer\": \"%s\", "
            "\"fps\": %.1f, \"fps_min\": %.1f, \"fps_samples\": %zu, \"jogged_in\": %.2f, "
            "\"deadman_stops\": %d, "
            "\"ui_gap_max_ms\": %lld, \"ui_gaps_over_100ms\": %d, \"loadavg\": \"%s\", "
            "\"realtime\": \"%s\", "
            "\"loop\": {\"nominal_ms\": %.3f, \"p50_ms\": %.3f, \"p99_ms\": %.3f, \"max_ms\": "
            "%.3f, "
            "\"overruns\": %llu, \"cycles\": %llu, \"exec_p50_ms\": %.3f, \"exec_p99_ms\": %.3f, "
            "\"exec_max_ms\": %.3f}}\n",
            o.selfTest.toLocal8Bit().constData(), img.width(), img.height(),
            w.trussView()->uses3D() ? "qt3d" : "painter", mean,
            *std::min_element(fps.begin(), fps.end()), fps.size(), travel, deadmanStops,
            static_cast<long long>(worstGapMs), lateTicks, loadAverage().c_str(), realtime,
            st.nominalPeriod * 1e3, st.periodP50 * 1e3, st.periodP99 * 1e3, st.periodMax * 1e3,
            static_cast<unsigned long long>(st.overruns),
            static_cast<unsigned long long>(st.cycles), st.execP50 * 1e3, st.execP99 * 1e3,
            st.execMax * 1e3);
        std::fflush(stdout);
        rc = 0;
      }
      qApp->exit(rc);
    });
  });
  QTimer::singleShot(waitMs + 20000, &w, [&] {
    std::fprintf(stderr,
                 "vgt-console --self-test: the 3D view did not deliver a frame within 20 s\n");
    qApp->exit(3);
  });
  const int code = qApp->exec();
  session->backend->stopMotion();
  return code;
}

int runConsole(StartOptions o) {
  QString message;
  for (;;) {
    if (!o.skipDialog) {
      StartDialog d(o);
      d.setMessage(message);
      if (d.exec() != QDialog::Accepted) return 0;
      o = d.options();
    }
    QString err;
    auto session = startSession(o, &err);
    if (!session) {
      // Never a crash and never a dead end: say what is wrong and go back to the dialog.
      QMessageBox::critical(nullptr, QObject::tr("Cannot start"), err);
      message = err;
      o.skipDialog = false;
      continue;
    }
    MainWindow w(*session);
    w.show();
    w.hub()->start();
    return qApp->exec();
  }
}

}  // namespace vgt::gui
