#pragma once
// The console's docks and toolbar. Each is a thin view: it shows ConsoleState snapshots handed
// to it by a ConsoleHub and turns the operator's gestures into ConsoleCommands calls. None of
// them keeps machine state of its own beyond what the gesture needs (which button is held).

#include "vgt/manipulator.hpp"
#include "vgt/widgets/console_model.hpp"
#include "vgt/widgets/hold_guard.hpp"

#include <QDockWidget>
#include <QPointer>
#include <QTimer>
#include <QToolBar>
#include <QWidget>

#include <functional>
#include <memory>
#include <set>

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QListWidget;
class QPushButton;
class QSlider;
class QSpinBox;
class QStatusBar;
class QTableWidget;
class QTabWidget;
class QToolButton;
class QChartView;
class QLineSeries;
class QValueAxis;

namespace vgt::gui {

// Pulls snapshots from the backend at display rate and hands them to the views. It is the
// only place that calls snapshot(); a busy backend simply means this frame shows the last one.
class ConsoleHub : public QObject {
  Q_OBJECT
 public:
  explicit ConsoleHub(ConsoleBackend* backend, QObject* parent = nullptr);
  ConsoleBackend* backend() const { return backend_; }
  ConsoleCommands* commands() const { return backend_; }
  const ConsoleState& state() const { return state_; }
  void start(int intervalMs = 16) { timer_.start(intervalMs); }
  void stop() { timer_.stop(); }
  // Take one snapshot now and notify (the timer calls it; tests call it in virtual time).
  bool pump();

 signals:
  void stateChanged(const vgt::gui::ConsoleState& state);

 private:
  ConsoleBackend* backend_;
  ConsoleState state_;
  QTimer timer_;
};

// Jog increments chosen on the toolbar: 0 means continuous.
struct JogIncrement {
  double value = 0.0;  // inches for lengths, degrees for angles
};

// The jog dock: Cartesian, virtual-joint and real-actuator tabs of hold-to-move buttons, and
// keyboard jogging while the deadman key is held. A held jog is re-sent only while its
// HoldGuard finds the input live; when it is not, the jog stops and the event log says why.
class JogPanel : public QWidget {
  Q_OBJECT
 public:
  JogPanel(std::shared_ptr<const Manipulator> manipulator, ConsoleCommands* commands,
           QWidget* parent = nullptr);

  void setState(const ConsoleState& state);
  void setIncrement(JogIncrement inc) { increment_ = inc; }
  JogIncrement increment() const { return increment_; }
  // Re-send the held command if its input is still live, else stop it (the timer calls it
  // every 50 ms; tests call it in virtual time).
  void tick();
  bool holding() const { return static_cast<bool>(held_); }
  bool deadmanDown() const { return deadmanDown_; }
  HoldGuard& holdGuard() { return guard_; }
  // Key that must be held for keyboard jogging (the deadman).
  static constexpr int kDeadmanKey = Qt::Key_Space;
  QToolButton* cartesianButton(int component, int sign) const;

 protected:
  bool eventFilter(QObject* o, QEvent* e) override;

 private:
  void begin(std::function<void()> send, QWidget* source, HoldGuard::Input input);
  void end();
  // The input stopped being live: stop, and Space must be pressed again.
  void lose(const QString& why);
  void beginCartesian(int component, int sign, QWidget* source, HoldGuard::Input input);
  QWidget* buildCartesianTab();
  QWidget* buildJointTab(bool real);

  std::shared_ptr<const Manipulator> manip_;
  ConsoleCommands* commands_;
  JogIncrement increment_;
  std::function<void()> held_;
  QTimer refresh_;
  HoldGuard guard_;
  bool deadmanDown_ = false;  // Space pressed in this window and not released or lost since
  int keyComponent_ = -1;     // the Cartesian component the keys jog, -1 if none
  int keySign_ = 0;
  QToolButton* cart_[6][2] = {};
  QLabel* unfollowed_ = nullptr;
  QLabel* hint_ = nullptr;
  QTabWidget* tabs_ = nullptr;
  unsigned taskMask_ = 0x3F;
  JogFrame::Kind frameKind_ = JogFrame::Kind::Base;
};

// Virtual and real joints, bar gauges, pose, singularity, discrepancy, loop and backend.
class ReadoutsPanel : public QWidget {
  Q_OBJECT
 public:
  ReadoutsPanel(std::shared_ptr<const Manipulator> manipulator, QWidget* parent = nullptr);
  void setState(const ConsoleState& state);
  // Thresholds of the singularity indicator on sigma_min (amber below, red below).
  double sigmaAmber = 0.05, sigmaRed = 0.01;

 private:
  std::shared_ptr<const Manipulator> manip_;
  QTableWidget* virtual_ = nullptr;
  QTableWidget* real_ = nullptr;
  QLabel* pose_ = nullptr;
  QLabel* singular_ = nullptr;
  QLabel* discrepancy_ = nullptr;
  QLabel* loop_ = nullptr;
  QLabel* backend_ = nullptr;
  double lastUpdate_ = -1.0;
};

// The teach / touch-up / go-to / play list of waypoints, and program files (the core's program
// format, vgt/runtime/program.hpp: validated on load, saved atomically).
class WaypointsPanel : public QWidget {
  Q_OBJECT
 public:
  WaypointsPanel(std::shared_ptr<const Manipulator> manipulator, ConsoleCommands* commands,
                 QWidget* parent = nullptr);

  void setState(const ConsoleState& state);
  const Program& program() const { return program_; }
  bool dirty() const { return dirty_; }
  const QString& fileName() const { return file_; }

  void teach(const QString& name = {});
  void touchUp(int row);
  void remove(int row);
  void moveRow(int row, int delta);
  void rename(int row, const QString& name);
  bool save(const QString& path, QString* error = nullptr);
  bool load(const QString& path, QString* error = nullptr);
  // Ask before unsaved changes would be lost: true if it is fine to go on. The question is
  // asked through `confirm` (a message box by default; tests replace it).
  enum class Choice { Save, Discard, Cancel };
  std::function<Choice()> confirm;
  bool maybeKeepChanges();
  int currentRow() const;
  void setCurrentRow(int row);
  // Hold-to-run: begin/stop going to the current waypoint or playing; tick() re-arms while
  // the HoldGuard finds the button (`by`, or this panel) still held. The buttons take no
  // keyboard focus: Space is the jog deadman, and a hold must come from the pointer.
  void beginGoTo(int row, QWidget* by = nullptr);
  void beginPlay(bool singleStep, QWidget* by = nullptr);
  void endHold();
  void tick();
  HoldGuard& holdGuard() { return guard_; }

 signals:
  void waypointsChanged(const std::vector<vgt::Pose>& poses);
  void dirtyChanged(bool dirty);

 private:
  void refreshList();
  void setDirty(bool d);

  std::shared_ptr<const Manipulator> manip_;
  ConsoleCommands* commands_;
  Program program_;
  ConsoleState state_;
  QString file_;
  bool dirty_ = false;
  void loseHold(const QString& why);
  bool holding_ = false;
  bool playing_ = false;
  QTimer refresh_;
  HoldGuard guard_;
  QListWidget* list_ = nullptr;
  QDoubleSpinBox* speed_ = nullptr;
  QDoubleSpinBox* dwell_ = nullptr;
  QLabel* status_ = nullptr;
  bool updatingList_ = false;
};

// Time, severity and text; faults are acknowledged, then reset. When a real joint stands
// outside its limits, a "Recover L11 toward its range…" button (hidden otherwise) gives the
// recovery permission after the operator confirms it.
class EventLogPanel : public QWidget {
  Q_OBJECT
 public:
  EventLogPanel(ConsoleCommands* commands, QWidget* parent = nullptr);
  void setState(const ConsoleState& state);
  int rowCount() const;
  bool resetEnabled() const;
  // Asked before the permission is given, with the joint's name: a message box by default;
  // tests replace it.
  std::function<bool(const QString& joint)> confirmRecovery;

 private:
  ConsoleCommands* commands_;
  QTableWidget* table_ = nullptr;
  QPushButton* ack_ = nullptr;
  QPushButton* reset_ = nullptr;
  QPushButton* recover_ = nullptr;
  int recoverable_ = -1;
  std::uint64_t lastId_ = 0;
  std::size_t lastUnacked_ = ~std::size_t{0};
};

// Strip charts of chosen real joints against their limits over the last N seconds.
class ChartsPanel : public QWidget {
  Q_OBJECT
 public:
  ChartsPanel(std::shared_ptr<const Manipulator> manipulator, QWidget* parent = nullptr);
  void setState(const ConsoleState& state);

 private:
  void rebuildSeries();
  std::shared_ptr<const Manipulator> manip_;
  QListWidget* joints_ = nullptr;
  QSpinBox* window_ = nullptr;
  QChartView* view_ = nullptr;
  std::vector<QLineSeries*> series_;
  std::vector<int> shown_;
  QValueAxis* axisX_ = nullptr;
  QValueAxis* axisY_ = nullptr;
  double lastSample_ = -1.0;
};

// Enable, E-stop, override, jog frame, jog mode, null space and limit mode.
class ConsoleToolBar : public QToolBar {
  Q_OBJECT
 public:
  ConsoleToolBar(ConsoleCommands* commands, QWidget* parent = nullptr);
  void setState(const ConsoleState& state);
  QAction* estopAction() const { return estop_; }
  QAction* enableAction() const { return enable_; }
  // User frames the operator created (name -> pose in {B}).
  void addUserFrame(const JogFrame& frame);

 signals:
  void incrementChanged(vgt::gui::JogIncrement inc);

 private:
  void applyFrame();
  ConsoleCommands* commands_;
  QAction* enable_ = nullptr;
  QAction* estop_ = nullptr;
  QSpinBox* override_ = nullptr;
  QComboBox* frame_ = nullptr;
  QComboBox* mode_ = nullptr;
  QComboBox* nullSpace_ = nullptr;
  QDoubleSpinBox* gain_ = nullptr;
  QComboBox* limits_ = nullptr;
  std::vector<JogFrame> userFrames_;
  ConsoleState state_;
};

// Backend, mode, fault state, {F} and override, as permanent status-bar labels.
class ConsoleStatus : public QObject {
  Q_OBJECT
 public:
  ConsoleStatus(QStatusBar* bar);
  void setState(const ConsoleState& state);
  QString text() const;

 private:
  QLabel* backend_;
  QLabel* mode_;
  QLabel* fault_;
  QLabel* frame_;
  QLabel* override_;
};

}  // namespace vgt::gui
