#pragma once
// The console toolbar: the operator's settings (enable, E-stop, override, {F}, jog mode,
// null space, limit mode, clearance) as ConsoleCommands calls, and their present state shown.

#include "vgt/widgets/console_model.hpp"
#include "vgt/widgets/jog_increment.hpp"

#include <QToolBar>

#include <optional>
#include <string>
#include <vector>

class QAction;
class QComboBox;
class QDoubleSpinBox;
class QSpinBox;

namespace vgt::gui {

// Enable, E-stop, override, jog frame, jog mode, null space, limit mode and clearance.
// The largest clearance the toolbar offers, inches: more than a module's length is a typo.
inline constexpr double kMaxClearanceSetting = 100.0;

class ConsoleToolBar : public QToolBar {
  Q_OBJECT
 public:
  ConsoleToolBar(ConsoleCommands* commands, QWidget* parent = nullptr);
  void setState(const ConsoleState& state);
  QAction* estopAction() const { return estop_; }
  QAction* enableAction() const { return enable_; }
  // A user frame the operator created (a pose in {B}), under its name; it becomes {F}.
  void addUserFrame(const Pose& poseInBase, const std::string& name);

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
  QDoubleSpinBox* clearance_ = nullptr;
  struct UserFrame {
    std::string name;
    Pose poseInBase;
  };
  std::vector<UserFrame> userFrames_;
  ConsoleState state_;
  // The settings as the last state gave them: the choosers follow a change of the state (a
  // replay's recorded command, another console's), never undo the operator's own choice
  // before the backend has reported it.
  struct Shown {
    std::string frameName;
    LimitMode limitMode = LimitMode::Stop;
    NullSpaceObjective nullSpace = NullSpaceObjective::None;
    double gain = 0.0;
  };
  std::optional<Shown> shown_;
  void showSettings(const ConsoleState& s);
};

}  // namespace vgt::gui
