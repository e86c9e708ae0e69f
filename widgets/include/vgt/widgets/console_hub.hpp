#pragma once
// The one reader of a ConsoleBackend's snapshots for all views.

#include "vgt/widgets/console_model.hpp"

#include <QObject>
#include <QTimer>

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

}  // namespace vgt::gui
