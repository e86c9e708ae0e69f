#include "main_window.hpp"

#include "vgt/recording/session_recorder.hpp"
#include "vgt/version.hpp"
#include "vgt/widgets/cell_editor_panel.hpp"
#include "vgt/widgets/control_authority_bar.hpp"
#include "vgt/widgets/panels.hpp"
#include "vgt/widgets/timeline_panel.hpp"
#include "vgt/widgets/truss_view.hpp"

#include <QAction>
#include <QCloseEvent>
#include <QDockWidget>
#include <QFileDialog>
#include <QFileInfo>
#include <QGuiApplication>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QPushButton>
#include <QScreen>
#include <QSettings>
#include <QStatusBar>
#include <QStyle>
#include <QTimer>
#include <QToolBar>

#include <algorithm>
#include <utility>

namespace vgt::gui {

namespace {

constexpr double kScreenFraction = 0.85;
const QSize kLargestDefaultSize{2560, 1440};
// The window the layout is made for: on a screen this small or smaller the window takes all
// of it rather than 85 %.
const QSize kLayoutSize{1280, 720};

}  // namespace

MainWindow::MainWindow(Session& session, int rendererChoice, QWidget* parent)
    : QMainWindow(parent), session_(session) {
  setObjectName("mainWindow");
  if (session.replay)
    setWindowTitle(
        QString("REPLAY — %1 [*]")
            .arg(QFileInfo(QString::fromStdString(session.replay->source().name())).fileName()));
  else if (session.remote)
    setWindowTitle(QString("VGT console — %1 on %2 [*]")
                       .arg(QString::fromStdString(session.manipulator->name()),
                            QString::fromStdString(session.remote->runtimeName())));
  else
    setWindowTitle(
        QString("VGT console — %1 [*]").arg(QString::fromStdString(session.manipulator->name())));
  chooseRecording = [this] {
    return QFileDialog::getOpenFileName(this, tr("Open recording"),
                                        QString::fromStdString(defaultRecordingDirectory()),
                                        tr("Session recordings (*.mcap);;All files (*)"));
  };
  setDockOptions(AnimatedDocks | AllowNestedDocks | AllowTabbedDocks);
  ConsoleCommands* cmd = session.console();
  hub_ = new ConsoleHub(session.console(), this);

  truss_ =
      new TrussView(session.manipulator, static_cast<TrussView::Renderer>(rendererChoice), this);
  setCentralWidget(truss_);
  toolbar_ = new ConsoleToolBar(cmd, this);
  addToolBar(Qt::TopToolBarArea, toolbar_);
  // A row of its own: who holds control must never be behind the toolbar's overflow.
  addToolBarBreak(Qt::TopToolBarArea);
  authority_ = new ControlAuthorityBar(cmd, this);
  addToolBar(Qt::TopToolBarArea, authority_);
  jog_ = new JogPanel(session.manipulator, cmd, this);
  readouts_ = new ReadoutsPanel(session.manipulator, this);
  waypoints_ = new WaypointsPanel(session.manipulator, cmd, this);
  events_ = new EventLogPanel(cmd, this);
  charts_ = new ChartsPanel(session.manipulator, this);
  status_ = new ConsoleStatus(statusBar());
  cellEditor_ = new CellEditorPanel(cmd, this);

  // The 3D view gets the largest part of the window: one narrow column of tabbed docks on
  // each side and none below it, so that at 1280x720 it keeps at least 800x500 px. Left, what
  // the operator works with: jog, waypoints, events; right, the readouts (every joint in
  // compact rows from top to bottom) with the charts (and the cell editor, when open) behind
  // them.
  QDockWidget* jogDock = dock(jog_, tr("Jog"), "dockJog", Qt::LeftDockWidgetArea);
  QDockWidget* wpDock = dock(waypoints_, tr("Waypoints"), "dockWaypoints", Qt::LeftDockWidgetArea);
  // Short titles: a dock is never narrower than its title bar, tabbed or not, and the tabs
  // of a column share its width.
  QDockWidget* evDock = dock(events_, tr("Events"), "dockEvents", Qt::LeftDockWidgetArea);
  QDockWidget* roDock = dock(readouts_, tr("Readouts"), "dockReadouts", Qt::RightDockWidgetArea);
  QDockWidget* chDock = dock(charts_, tr("Charts"), "dockCharts", Qt::RightDockWidgetArea);
  tabifyDockWidget(jogDock, wpDock);
  tabifyDockWidget(wpDock, evDock);
  QDockWidget* cellDock = dock(cellEditor_, tr("Cell"), "dockCell", Qt::RightDockWidgetArea);
  tabifyDockWidget(roDock, chDock);
  tabifyDockWidget(chDock, cellDock);
  // The cell editor is for preparing a cell, not for jogging: it starts closed (View → Cell),
  // so that its fields do not widen the column the 3D view shares the window with.
  cellDock->hide();
  jogDock->raise();
  roDock->raise();
  // Both columns as narrow as their panels allow: the rest is the 3D view's.
  resizeDocks({jogDock, roDock},
              {std::max({jog_->minimumSizeHint().width(), waypoints_->minimumSizeHint().width(),
                         events_->minimumSizeHint().width()}),
               std::max(readouts_->minimumSizeHint().width(), charts_->minimumSizeHint().width())},
              Qt::Horizontal);

  connect(hub_, &ConsoleHub::stateChanged, truss_, &TrussView::setState);
  connect(hub_, &ConsoleHub::stateChanged, jog_, &JogPanel::setState);
  connect(hub_, &ConsoleHub::stateChanged, readouts_, &ReadoutsPanel::setState);
  connect(hub_, &ConsoleHub::stateChanged, waypoints_, &WaypointsPanel::setState);
  connect(hub_, &ConsoleHub::stateChanged, events_, &EventLogPanel::setState);
  connect(hub_, &ConsoleHub::stateChanged, charts_, &ChartsPanel::setState);
  connect(hub_, &ConsoleHub::stateChanged, toolbar_, &ConsoleToolBar::setState);
  connect(hub_, &ConsoleHub::stateChanged, authority_, &ControlAuthorityBar::setState);
  connect(hub_, &ConsoleHub::stateChanged, status_, &ConsoleStatus::setState);
  connect(hub_, &ConsoleHub::stateChanged, cellEditor_, &CellEditorPanel::setState);
  // A fault, or a joint the operator may recover, is never behind another tab: the events
  // dock comes to the front when one appears (a hold-to-run control it covers stops anyway).
  connect(hub_, &ConsoleHub::stateChanged, evDock,
          [evDock, shown = false](const ConsoleState& s) mutable {
            const bool needed = s.mode == Mode::Fault || s.recoverableJoint >= 0;
            if (needed && !shown) evDock->raise();
            shown = needed;
          });
  connect(toolbar_, &ConsoleToolBar::incrementChanged, jog_, &JogPanel::setIncrement);
  connect(waypoints_, &WaypointsPanel::waypointsChanged, truss_, &TrussView::setWaypoints);
  connect(waypoints_, &WaypointsPanel::dirtyChanged, this,
          [this](bool d) { setWindowModified(d); });

  buildMenus({jogDock, wpDock, cellDock, roDock, evDock, chDock});
  if (session.replay) buildReplay(jogDock);

  // The layout as the code builds it, for "Reset layout"; then the operator's saved one.
  defaultState_ = saveState();
  QSettings settings;
  placeWhenShown_ = !restoreGeometry(settings.value("mainWindow/geometry").toByteArray());
  restoreState(settings.value("mainWindow/state").toByteArray());
  hub_->pump();
}

MainWindow::~MainWindow() = default;

void MainWindow::showEvent(QShowEvent* e) {
  QMainWindow::showEvent(e);
  // Placed once the shown layout has its real minimum: before the first show, tabbed docks
  // still count as stacked, and a window sized then stays taller than a 720 px screen.
  if (std::exchange(placeWhenShown_, false))
    QTimer::singleShot(0, this, &MainWindow::placeOnScreen);
}

QRect defaultWindowGeometry(const QRect& available, const QSize& minimum) {
  // Most of the screen, leaving the desktop visible around it; on a very large screen no
  // larger than a window a person still takes in at a glance; never smaller than the window
  // can be. A window larger than the screen keeps its title bar on it.
  const QSize size = (available.size() * kScreenFraction)
                         .expandedTo(available.size().boundedTo(kLayoutSize))
                         .boundedTo(kLargestDefaultSize)
                         .expandedTo(minimum);
  QRect g = QStyle::alignedRect(Qt::LeftToRight, Qt::AlignCenter, size, available);
  g.moveTopLeft(QPoint(std::max(g.left(), available.left()), std::max(g.top(), available.top())));
  return g;
}

void MainWindow::placeOnScreen() {
  const QScreen* scr = screen() ? screen() : QGuiApplication::primaryScreen();
  if (scr) setGeometry(defaultWindowGeometry(scr->availableGeometry(), minimumSizeHint()));
}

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

void MainWindow::buildMenus(const std::vector<QDockWidget*>& docks) {
  QMenu* file = menuBar()->addMenu(tr("&File"));
  connect(file->addAction(tr("&Teach waypoint"), QKeySequence(Qt::CTRL | Qt::Key_T)),
          &QAction::triggered, waypoints_, [this] { waypoints_->teach(); });
  connect(file->addAction(tr("&Save program…"), QKeySequence::Save), &QAction::triggered,
          waypoints_, [this] { waypoints_->findChild<QPushButton*>("wpSave")->click(); });
  connect(file->addAction(tr("&Load program…"), QKeySequence::Open), &QAction::triggered,
          waypoints_, [this] { waypoints_->findChild<QPushButton*>("wpLoad")->click(); });
  file->addSeparator();
  file->addActions(
      {cellEditor_->openAction(), cellEditor_->saveAction(), cellEditor_->saveAsAction()});
  file->addSeparator();
  QAction* openRecording = file->addAction(tr("Open &recording…"));
  openRecording->setObjectName("openRecording");
  connect(openRecording, &QAction::triggered, this, [this] {
    const QString path = chooseRecording ? chooseRecording() : QString();
    if (!path.isEmpty()) emit recordingChosen(path);
  });
  file->addSeparator();
  connect(file->addAction(tr("&Quit"), QKeySequence::Quit), &QAction::triggered, this,
          &QWidget::close);
  menuBar()
      ->addMenu(tr("&Edit"))
      ->addActions({cellEditor_->undoAction(), cellEditor_->redoAction()});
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
  for (QDockWidget* d : docks) view->addAction(d->toggleViewAction());
  view->addSeparator();
  connect(view->addAction(tr("Reset layout")), &QAction::triggered, this, &MainWindow::resetLayout);
  QMenu* help = menuBar()->addMenu(tr("&Help"));
  connect(help->addAction(tr("About")), &QAction::triggered, this, [this] {
    QMessageBox::about(this, tr("About"),
                       QString("vgt-console %1\nSee docs/user-guide.md.").arg(vgt::kVersion));
  });
}

void MainWindow::buildReplay(QDockWidget* jogDock) {
  ReplayConsole* replay = session_.replay.get();
  timeline_ = new TimelinePanel(replay, this);
  auto* bar = new QToolBar(tr("Timeline"), this);
  bar->setObjectName("timelineBar");
  bar->setMovable(false);
  bar->addWidget(timeline_);
  addToolBar(Qt::BottomToolBarArea, bar);
  replayBanner_ = new QLabel(tr(" REPLAY "), this);
  replayBanner_->setObjectName("replayBanner");
  replayBanner_->setToolTip(QString::fromStdString(replay->source().name()));
  replayBanner_->setStyleSheet(QString("QLabel { background: %1; color: white; font-weight: bold; "
                                       "padding: 2px 12px; }")
                                   .arg(replayBannerColor().name()));
  statusBar()->insertPermanentWidget(0, replayBanner_);
  // Nothing can be commanded: the jog dock and the settings toolbar are greyed out (their
  // commands would be refused anyway, with a note in the event log).
  jog_->setEnabled(false);
  jogDock->setWindowTitle(tr("Jog (replay)"));
  toolbar_->setEnabled(false);
  // The E-stop keys (Esc, Pause) are application-wide: they stay the live session's, whose
  // window may be open beside this one (two actions on one key: neither would fire).
  toolbar_->estopAction()->setShortcuts({});
  toolbar_->enableAction()->setShortcut({});
  connect(hub_, &ConsoleHub::stateChanged, timeline_, &TimelinePanel::setState);
  charts_->setHistory(
      [replay](double time, ConsoleState& out) { return replay->stateAt(time, out); });
  connect(events_, &EventLogPanel::eventActivated, timeline_,
          [this](std::uint64_t, double time) { timeline_->jumpTo(time); });
  replay->forgetRefusals();
}

void MainWindow::resetLayout() {
  restoreState(defaultState_);
}

void MainWindow::closeEvent(QCloseEvent* e) {
  if (!waypoints_->maybeKeepChanges()) {
    e->ignore();
    return;
  }
  // A replay window leaves the operator's layout of the live console as it was.
  if (!session_.replay) {
    QSettings settings;
    settings.setValue("mainWindow/geometry", saveGeometry());
    settings.setValue("mainWindow/state", saveState());
  }
  session_.console()->stopMotion();
  e->accept();
}

}  // namespace vgt::gui
