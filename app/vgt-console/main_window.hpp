#pragma once
// The console's main window: the 3D view in the centre and largest, the panels in docks on
// either side, the menus. Only
// wiring: every behaviour lives in the views or behind ConsoleCommands.

#include "session.hpp"

#include <QByteArray>
#include <QMainWindow>
#include <QRect>
#include <QSize>
#include <QString>

#include <functional>

#include <vector>

class QDockWidget;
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
class CellEditorPanel;
class TimelinePanel;
class ControlAuthorityBar;

// Where the window opens without a saved geometry, on a screen whose available geometry is
// `available`: centred, 85 % of each side, at most 2560x1440, at least `minimum`.
QRect defaultWindowGeometry(const QRect& available, const QSize& minimum);

class MainWindow : public QMainWindow {
  Q_OBJECT
 public:
  // `rendererChoice`: a TrussView::Renderer, which 3D renderer the truss view uses (Auto: Qt3D
  // where it can render).
  MainWindow(Session& session, int rendererChoice = 0, QWidget* parent = nullptr);
  ~MainWindow() override;

  ConsoleHub* hub() const { return hub_; }
  TrussView* trussView() const { return truss_; }
  JogPanel* jogPanel() const { return jog_; }
  ReadoutsPanel* readouts() const { return readouts_; }
  WaypointsPanel* waypoints() const { return waypoints_; }
  EventLogPanel* events() const { return events_; }
  ChartsPanel* charts() const { return charts_; }
  ConsoleToolBar* consoleToolBar() const { return toolbar_; }
  ControlAuthorityBar* authorityBar() const { return authority_; }
  ConsoleStatus* status() const { return status_; }
  CellEditorPanel* cellEditor() const { return cellEditor_; }
  // Replaying: the timeline and the REPLAY banner; null otherwise.
  TimelinePanel* timeline() const { return timeline_; }
  QLabel* replayBanner() const { return replayBanner_; }
  // File → Open recording… asks for the file with this (an open dialog by default; tests
  // replace it); an empty answer does nothing.
  std::function<QString()> chooseRecording;
  void resetLayout();
  // Size the window to most of its screen's available geometry, centred (what it opens at
  // when no saved geometry is restored).
  void placeOnScreen();

 signals:
  // File → Open recording…: the operator chose this file (the application opens it).
  void recordingChosen(const QString& path);

 protected:
  void closeEvent(QCloseEvent* e) override;
  void showEvent(QShowEvent* e) override;

 private:
  QDockWidget* dock(QWidget* w, const QString& title, const char* name, Qt::DockWidgetArea area);
  void buildMenus(const std::vector<QDockWidget*>& docks);
  void buildReplay(QDockWidget* jogDock);

  Session& session_;
  ConsoleHub* hub_ = nullptr;
  TrussView* truss_ = nullptr;
  JogPanel* jog_ = nullptr;
  ReadoutsPanel* readouts_ = nullptr;
  WaypointsPanel* waypoints_ = nullptr;
  EventLogPanel* events_ = nullptr;
  ChartsPanel* charts_ = nullptr;
  ConsoleToolBar* toolbar_ = nullptr;
  ControlAuthorityBar* authority_ = nullptr;
  ConsoleStatus* status_ = nullptr;
  CellEditorPanel* cellEditor_ = nullptr;
  TimelinePanel* timeline_ = nullptr;
  QLabel* replayBanner_ = nullptr;
  QByteArray defaultState_;
  bool placeWhenShown_ = false;  // no saved geometry: placeOnScreen() at the first show
};

}  // namespace vgt::gui
