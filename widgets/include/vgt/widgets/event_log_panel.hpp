#pragma once
// The event log dock: the console's events, and the acknowledge, reset and recovery
// commands the operator gives from it.

#include "vgt/widgets/console_model.hpp"

#include <QString>
#include <QWidget>

#include <cstddef>
#include <cstdint>
#include <functional>

class QPushButton;
class QTableWidget;

namespace vgt::gui {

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

 signals:
  // The operator clicked the row of this event (a replay jumps to its time).
  void eventActivated(std::uint64_t id, double time);

 private:
  ConsoleCommands* commands_;
  QTableWidget* table_ = nullptr;
  QPushButton* ack_ = nullptr;
  QPushButton* reset_ = nullptr;
  QPushButton* recover_ = nullptr;
  int recoverable_ = -1;
  std::uint64_t lastId_ = 0;
  std::size_t lastUnacked_ = ~std::size_t{0};
  std::size_t lastCount_ = ~std::size_t{0};
};

}  // namespace vgt::gui
