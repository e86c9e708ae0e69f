#include "vgt/widgets/hold_guard.hpp"

#include <QAbstractButton>
#include <QApplication>
#include <QEvent>
#include <QGuiApplication>
#include <QWindow>

#include <chrono>

namespace vgt::gui {

HoldGuard::HoldGuard(QObject* parent) : QObject(parent) {
  connect(qGuiApp, &QGuiApplication::applicationStateChanged, this, [this](Qt::ApplicationState s) {
    if (s != Qt::ApplicationActive)
      lose(tr("window lost focus (the console is no longer the active application)"));
  });
  // Emitted after QApplication has moved its active window, so isActiveWindow() is current.
  connect(qGuiApp, &QGuiApplication::focusWindowChanged, this, [this] {
    if (armed_ && source_ && !source_->isActiveWindow()) lose(tr("window lost focus"));
  });
  // The keys of a keyboard hold arrive wherever the focus is: once it moves, their release
  // may go to a control that keeps it (a text field), or to another window.
  connect(qApp, &QApplication::focusChanged, this, [this](QWidget*, QWidget* now) {
    if (!armed_ || input_ != Input::Keys) return;
    const bool leftWindow =
        !now || !source_ || now->window() != source_->window() || !source_->isActiveWindow();
    lose(leftWindow ? tr("window lost focus") : tr("keyboard focus moved"));
  });
}

HoldGuard::~HoldGuard() {
  unwatch();
}

qint64 HoldGuard::now() const {
  if (clock_) return clock_();
  using namespace std::chrono;
  return duration_cast<milliseconds>(steady_clock::now().time_since_epoch()).count();
}

void HoldGuard::setClock(std::function<qint64()> nowMs) {
  clock_ = std::move(nowMs);
}

void HoldGuard::watch(QObject* o) {
  if (o) o->installEventFilter(this);
}

void HoldGuard::unwatch() {
  if (source_) source_->removeEventFilter(this);
  if (window_) window_->removeEventFilter(this);
}

void HoldGuard::arm(QWidget* source, Input input) {
  unwatch();
  armed_ = true;
  input_ = input;
  source_ = source;
  window_ = source ? source->window() : nullptr;
  lastInput_ = now();
  watch(source_);
  if (window_ != source_) watch(window_);
}

void HoldGuard::disarm() {
  unwatch();
  armed_ = false;
  source_ = nullptr;
  window_ = nullptr;
}

void HoldGuard::touch() {
  if (armed_) lastInput_ = now();
}

void HoldGuard::lose(const QString& why) {
  if (!armed_) return;
  disarm();
  emit lost(why);
}

QString HoldGuard::check() const {
  if (!armed_) return tr("not held");
  if (!source_) return tr("control closed");
  if (!source_->isVisible()) return tr("control hidden");
  if (!source_->isEnabled()) return tr("control disabled");
  if (input_ == Input::Pointer)
    if (const auto* b = qobject_cast<const QAbstractButton*>(source_.data()); b && !b->isDown())
      return tr("button no longer held");
  if (QGuiApplication::applicationState() != Qt::ApplicationActive)
    return tr("window lost focus (the console is no longer the active application)");
  if (!source_->isActiveWindow()) return tr("window lost focus");
  const qint64 quiet = now() - lastInput_;
  if (input_ == Input::Keys && quiet > kKeyQuietMs)
    return tr("no key event for %1 s (its release may have gone to another window)")
        .arg(kKeyQuietMs / 1000.0);
  if (input_ == Input::Pointer && quiet > kPointerQuietMs)
    return tr("button held %1 s without pointer movement").arg(kPointerQuietMs / 1000);
  return {};
}

bool HoldGuard::eventFilter(QObject* o, QEvent* e) {
  if (!armed_) return false;
  switch (e->type()) {
    case QEvent::WindowDeactivate:
      if (o == window_) lose(tr("window lost focus"));
      break;
    case QEvent::Hide:
      if (o == source_ || o == window_) lose(tr("control hidden"));
      break;
    case QEvent::EnabledChange:
      if (o == source_ && !source_->isEnabled()) lose(tr("control disabled"));
      break;
    case QEvent::FocusOut:
      if (o == source_) lose(tr("focus moved away"));
      break;
    case QEvent::MouseButtonPress:
    case QEvent::MouseMove:
    case QEvent::TouchBegin:
    case QEvent::TouchUpdate:
      if (o == source_ && input_ == Input::Pointer) touch();
      break;
    default:
      break;
  }
  return false;
}

}  // namespace vgt::gui
