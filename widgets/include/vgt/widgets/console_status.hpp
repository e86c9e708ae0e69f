#pragma once
// A thin view: it shows the ConsoleState snapshots handed to it and turns the operator's
// gestures into ConsoleCommands calls.

#include "vgt/widgets/console_model.hpp"

#include <QObject>
#include <QString>

class QLabel;
class QStatusBar;

namespace vgt::gui {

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
