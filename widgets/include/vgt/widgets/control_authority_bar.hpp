#pragma once
// Who holds control of a runtime that several consoles share (docs/distributed.md, "Control
// authority"): this console, another one (then this one observes, read-only, with the E-stop
// live), or nobody; and the buttons to take control, give it up, and let ROS 2 nodes jog
// (TwistStamped, external input). Hidden with a runtime of this process's own.

#include "vgt/widgets/console_model.hpp"

#include <QToolBar>

class QAction;
class QLabel;

namespace vgt::gui {

class ControlAuthorityBar : public QToolBar {
  Q_OBJECT
 public:
  ControlAuthorityBar(ConsoleCommands* commands, QWidget* parent = nullptr);
  void setState(const ConsoleState& s);
  QString text() const;  // what the label says, for tests

 private:
  ConsoleCommands* commands_;
  QLabel* label_ = nullptr;
  QAction* take_ = nullptr;
  QAction* release_ = nullptr;
  QAction* external_ = nullptr;
};

}  // namespace vgt::gui
