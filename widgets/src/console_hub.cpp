#include "vgt/widgets/console_hub.hpp"

namespace vgt::gui {

ConsoleHub::ConsoleHub(ConsoleBackend* backend, QObject* parent)
    : QObject(parent), backend_(backend) {
  connect(&timer_, &QTimer::timeout, this, &ConsoleHub::pump);
  backend_->snapshot(state_);
}

bool ConsoleHub::pump() {
  if (!backend_->snapshot(state_)) return false;  // busy: keep showing the last snapshot
  emit stateChanged(state_);
  return true;
}

}  // namespace vgt::gui
