#pragma once
// The status bar labels: backend, mode, fault, {F} and override of each snapshot.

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
