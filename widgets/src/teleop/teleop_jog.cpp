#include "vgt/widgets/teleop/teleop_jog.hpp"

#include "vgt/widgets/hold_guard.hpp"

#include <QApplication>
#include <QGuiApplication>
#include <QKeyEvent>

namespace vgt::gui {

TeleopJog::TeleopJog(InputDevice* device, ConsoleCommands* commands, QWidget* window,
                     QObject* parent)
    : QObject(parent), device_(device), commands_(commands), window_(window) {
  timer_.setInterval(HoldGuard::refreshIntervalMs(kDefaultDeadmanTimeout));
  connect(&timer_, &QTimer::timeout, this, &TeleopJog::tick);
  // Space as the enabling control: seen wherever the keyboard focus is, never consumed (the
  // jog panel's keys use it as their deadman too). Losing the window releases it.
  qApp->installEventFilter(this);
  connect(qApp, &QApplication::focusChanged, this, [this] { spaceDown_ = false; });
  connect(qGuiApp, &QGuiApplication::applicationStateChanged, this,
          [this](Qt::ApplicationState st) {
            if (st != Qt::ApplicationActive) {
              spaceDown_ = false;
              tick();  // end a running jog now, not at the next refresh
            }
          });
}

TeleopJog::~TeleopJog() {
  QObject::disconnect(qApp, nullptr, this, nullptr);
  qApp->removeEventFilter(this);
  if (gate_.state() == teleop::GateState::Jogging) commands_->stopMotion();
}

void TeleopJog::setSettings(const TeleopSettings& s) {
  settings_ = s;
  // New shaping or a new neutral changes what "at rest" means: start from rest again.
  send(gate_.requireNeutral());
}

void TeleopJog::start() {
  timer_.start();
}

bool TeleopJog::focused() const {
  return window_ && window_->isActiveWindow() &&
         QGuiApplication::applicationState() == Qt::ApplicationActive;
}

void TeleopJog::setState(const ConsoleState& s) {
  timer_.setInterval(HoldGuard::refreshIntervalMs(s.deadmanTimeout));
  sample_.unfollowed = s.unfollowed;
  const bool movable = sendsCommands(s.mode);
  if (haveState_ && movable != movable_) send(gate_.requireNeutral());
  movable_ = movable;
  haveState_ = true;
}

void TeleopJog::tick() {
  DeviceReading r;
  if (device_) r = device_->read();
  teleop::GateInput in;
  in.deviceLive = r.live;
  in.deflection = r.deflection;
  in.focused = focused();
  const bool button = settings_.enablingButton >= 0 && settings_.enablingButton < 32 &&
                      ((r.buttons >> settings_.enablingButton) & 1U) != 0;
  in.enabling = settings_.enabling == EnablingControl::SpaceKey ? spaceDown_ : button;
  const teleop::GateAction a = gate_.step(in, settings_.shaping);
  send(a);
  sample_.raw = r.deflection;
  sample_.commanded = a.kind == teleop::GateAction::Kind::Jog ? a.rate : Twist::Zero();
  sample_.enabling = in.enabling;
  sample_.live = r.live;
  sample_.gate = gate_.state();
  sample_.status = r.status;
  emit sampled(sample_);
}

void TeleopJog::send(const teleop::GateAction& a) {
  using K = teleop::GateAction::Kind;
  switch (a.kind) {
    case K::None:
      break;
    case K::Jog:
      commands_->jogCartesian(a.rate);
      break;
    case K::Stop:
      commands_->stopMotion();
      break;
    case K::Lost:
      commands_->holdLost(std::string("teleoperation jog stopped: ") + a.why);
      break;
  }
}

bool TeleopJog::eventFilter(QObject* o, QEvent* e) {
  if (e->type() == QEvent::KeyPress || e->type() == QEvent::KeyRelease) {
    const auto* k = static_cast<QKeyEvent*>(e);
    if (k->key() == Qt::Key_Space && !k->isAutoRepeat()) {
      // A press counts only in the console's window while it has the keyboard.
      if (e->type() == QEvent::KeyRelease)
        spaceDown_ = false;
      else if (focused())
        spaceDown_ = true;
    }
  }
  return QObject::eventFilter(o, e);
}

}  // namespace vgt::gui
