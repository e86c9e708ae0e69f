#pragma once
// The waypoint table, a thin view over the console state: it keeps the program being taught
// and sends go-to and play as hold-to-run ConsoleCommands.

#include "vgt/manipulator.hpp"
#include "vgt/widgets/console_model.hpp"
#include "vgt/widgets/hold_guard.hpp"

#include <QString>
#include <QTimer>
#include <QWidget>

#include <functional>
#include <memory>
#include <vector>

class QDoubleSpinBox;
class QLabel;

namespace vgt::gui {

class WaypointTable;

// The teach / touch-up / go-to / play table of waypoints (name, target, pose of {P}, speed
// and dwell, the last two edited in place), and program files (the core's program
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
  WaypointTable* table_ = nullptr;
  QDoubleSpinBox* speed_ = nullptr;
  QDoubleSpinBox* dwell_ = nullptr;
  QLabel* status_ = nullptr;
};

}  // namespace vgt::gui
