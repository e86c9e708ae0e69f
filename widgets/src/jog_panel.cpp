#include "vgt/widgets/jog_panel.hpp"

#include <QApplication>
#include <QGridLayout>
#include <QGuiApplication>
#include <QKeyEvent>
#include <QLabel>
#include <QLineEdit>
#include <QTabWidget>
#include <QToolButton>
#include <QVBoxLayout>
#include <QWindow>

#include <cmath>

namespace vgt::gui {

namespace {
const char* kCartNames[6] = {"x", "y", "z", "rx", "ry", "rz"};
// Keyboard jogging (with the deadman held): one key pair per Cartesian component.
const int kKeysPlus[6] = {Qt::Key_Q, Qt::Key_W, Qt::Key_E, Qt::Key_R, Qt::Key_T, Qt::Key_Y};
const int kKeysMinus[6] = {Qt::Key_A, Qt::Key_S, Qt::Key_D, Qt::Key_F, Qt::Key_G, Qt::Key_H};
}  // namespace

JogPanel::JogPanel(std::shared_ptr<const Manipulator> manipulator, ConsoleCommands* commands,
                   QWidget* parent)
    : QWidget(parent), manip_(std::move(manipulator)), commands_(commands) {
  setObjectName("jogPanel");
  auto* lay = new QVBoxLayout(this);
  tabs_ = new QTabWidget(this);
  // Short labels in the paper's symbols: the three tabs fit the dock's width without scroll
  // arrows; the tooltips spell them out.
  tabs_->addTab(buildCartesianTab(), tr("Cartesian"));
  tabs_->addTab(buildJointTab(false), tr("Phi"));
  tabs_->addTab(buildJointTab(true), tr("L"));
  tabs_->setTabToolTip(0, tr("Cartesian jog of {P} in the chosen frame {F}"));
  tabs_->setTabToolTip(1, tr("Virtual joints Phi, one at a time"));
  tabs_->setTabToolTip(
      2, tr("Real actuators L, one at a time (a batten jog holds its module's others)"));
  lay->addWidget(tabs_);
  unfollowed_ = new QLabel(this);
  unfollowed_->setObjectName("jogUnfollowed");
  unfollowed_->setWordWrap(true);
  lay->addWidget(unfollowed_);
  hint_ = new QLabel(tr("Hold a button to move, release to stop. Keyboard: hold Space (deadman) "
                        "and Q/A W/S E/D R/F T/G Y/H for +/- x y z rx ry rz."),
                     this);
  hint_->setWordWrap(true);
  hint_->setStyleSheet("color: gray");
  lay->addWidget(hint_);
  lay->addStretch(1);
  // The deadman: a held command is re-sent well within the runtime's timeout, but
  // only while the guard finds its input live; if the re-sends stop (a frozen UI), the
  // runtime stops the motion on its own.
  refresh_.setInterval(HoldGuard::refreshIntervalMs(kDefaultDeadmanTimeout));
  connect(&refresh_, &QTimer::timeout, this, &JogPanel::tick);
  connect(&guard_, &HoldGuard::lost, this, &JogPanel::lose);
  // Space held while the window loses the keyboard is released where this cannot see it:
  // it counts as released, with or without a jog, and must be pressed here again.
  connect(qGuiApp, &QGuiApplication::focusWindowChanged, this, [this] {
    if (!isActiveWindow()) deadmanDown_ = false;
  });
  connect(qGuiApp, &QGuiApplication::applicationStateChanged, this,
          [this](Qt::ApplicationState st) {
            if (st != Qt::ApplicationActive) deadmanDown_ = false;
          });
  connect(qApp, &QApplication::focusChanged, this, [this] { deadmanDown_ = false; });
  qApp->installEventFilter(this);
}

JogPanel::~JogPanel() {
  // QWidget's destructor hides the widget, which moves the focus and emits the application's
  // focus signals, after this class's members are gone: cut those connections and the
  // event filter while they are still valid.
  QObject::disconnect(qApp, nullptr, this, nullptr);
  qApp->removeEventFilter(this);
}

QToolButton* JogPanel::cartesianButton(int c, int sign) const {
  return cart_[c][sign > 0 ? 1 : 0];
}

QWidget* JogPanel::buildCartesianTab() {
  auto* w = new QWidget(this);
  auto* g = new QGridLayout(w);
  for (int c = 0; c < 6; ++c) {
    auto* label = new QLabel(QString(kCartNames[c]), w);
    label->setAlignment(Qt::AlignCenter);
    g->addWidget(label, c, 1);
    for (int s = 0; s < 2; ++s) {
      const int sign = s ? 1 : -1;
      auto* b = new QToolButton(w);
      b->setText(QString("%1%2").arg(sign > 0 ? "+" : "−", kCartNames[c]));
      b->setObjectName(QString("jog%1%2").arg(sign > 0 ? "+" : "-", kCartNames[c]));
      b->setMinimumSize(56, 36);
      b->setAutoRepeat(false);
      connect(b, &QToolButton::pressed, this,
              [this, c, sign, b] { beginCartesian(c, sign, b, HoldGuard::Input::Pointer); });
      connect(b, &QToolButton::released, this, &JogPanel::end);
      g->addWidget(b, c, s ? 2 : 0);
      cart_[c][s] = b;
    }
  }
  return w;
}

QWidget* JogPanel::buildJointTab(bool real) {
  auto* w = new QWidget(this);
  auto* g = new QGridLayout(w);
  const auto& names = real ? manip_->realNames() : manip_->virtualNames();
  for (int i = 0; i < static_cast<int>(names.size()); ++i) {
    const bool angle = real ? manip_->realIsAngle(i) : manip_->virtualIsAngle(i);
    g->addWidget(new QLabel(QString::fromStdString(names[static_cast<std::size_t>(i)]) +
                                (angle ? " (deg)" : " (in)"),
                            w),
                 i, 1);
    for (int s = 0; s < 2; ++s) {
      const int sign = s ? 1 : -1;
      auto* b = new QToolButton(w);
      b->setText(sign > 0 ? "+" : "−");
      b->setObjectName(
          QString("%1%2%3").arg(real ? "jogReal" : "jogVirtual", sign > 0 ? "+" : "-").arg(i));
      b->setMinimumSize(40, 28);
      connect(b, &QToolButton::pressed, this, [this, i, sign, real, angle, b] {
        const double inc = increment_.value;
        if (inc <= 0) {
          begin([this, i, sign,
                 real] { real ? commands_->jogReal(i, sign) : commands_->jogVirtual(i, sign); },
                b, HoldGuard::Input::Pointer);
        } else {
          const double d = sign * (angle ? degToRad(inc) : inc);
          begin([this, i, d,
                 real] { real ? commands_->stepReal(i, d) : commands_->stepVirtual(i, d); },
                b, HoldGuard::Input::Pointer);
        }
      });
      connect(b, &QToolButton::released, this, &JogPanel::end);
      g->addWidget(b, i, s ? 2 : 0);
    }
  }
  g->setRowStretch(static_cast<int>(names.size()), 1);
  return w;
}

void JogPanel::beginCartesian(int c, int sign, QWidget* source, HoldGuard::Input input) {
  const double inc = increment_.value;
  if (inc <= 0) {
    Twist t = Twist::Zero();
    t[c] = sign;
    begin([this, t] { commands_->jogCartesian(t); }, source, input);
  } else {
    const double d = sign * (c >= 3 ? degToRad(inc) : inc);
    begin([this, c, d] { commands_->stepCartesian(c, d); }, source, input);
  }
}

void JogPanel::begin(std::function<void()> send, QWidget* source, HoldGuard::Input input) {
  if (input == HoldGuard::Input::Pointer) keyComponent_ = -1;
  held_ = std::move(send);
  guard_.arm(source, input);
  held_();
  refresh_.start();
}

void JogPanel::end() {
  keyComponent_ = -1;
  if (!held_) return;
  held_ = nullptr;
  refresh_.stop();
  guard_.disarm();
  commands_->stopMotion();
}

void JogPanel::lose(const QString& why) {
  deadmanDown_ = false;
  keyComponent_ = -1;
  if (!held_) return;
  held_ = nullptr;
  refresh_.stop();
  guard_.disarm();
  commands_->holdLost(tr("jog stopped: %1").arg(why).toStdString());
}

void JogPanel::tick() {
  if (!held_) return;
  QString why = guard_.check();
  if (why.isEmpty() && keyComponent_ >= 0 &&
      !cart_[keyComponent_][keySign_ > 0 ? 1 : 0]->isEnabled())
    why = tr("control disabled");
  if (!why.isEmpty()) {
    lose(why);
    return;
  }
  held_();
}

bool JogPanel::eventFilter(QObject* o, QEvent* e) {
  if (e->type() != QEvent::KeyPress && e->type() != QEvent::KeyRelease)
    return QWidget::eventFilter(o, e);
  auto* k = static_cast<QKeyEvent*>(e);
  const bool press = e->type() == QEvent::KeyPress;
  const bool deadman = k->key() == kDeadmanKey;
  int comp = -1, sign = 0;
  for (int c = 0; c < 6 && !sign; ++c) {
    sign = k->key() == kKeysPlus[c] ? 1 : (k->key() == kKeysMinus[c] ? -1 : 0);
    if (sign) comp = c;
  }
  if (!deadman && !sign) return false;
  const bool heldKey =
      keyComponent_ >= 0 && (deadman || (comp == keyComponent_ && sign == keySign_));
  // An auto-repeat (X11 sends it as a release and a press) shows that a key is still down;
  // it never starts anything: Space must have been pressed, not repeated, in this window.
  if (k->isAutoRepeat()) {
    if (heldKey) guard_.touch();
    return deadman ? deadmanDown_ || isVisible() : heldKey;
  }
  // A release ends what it held, whichever window or widget it is aimed at.
  if (!press) {
    if (deadman) {  // releasing the deadman stops everything at once
      const bool was = deadmanDown_;
      deadmanDown_ = false;
      if (keyComponent_ >= 0) end();
      return was;
    }
    if (heldKey) {
      end();
      return true;
    }
    return false;
  }
  // Presses only from this window while it has the keyboard, and not aimed at a text field.
  if (!isVisible() || !isActiveWindow() || qobject_cast<QLineEdit*>(QApplication::focusWidget()))
    return false;
  if (deadman) {
    deadmanDown_ = true;
    if (keyComponent_ >= 0) guard_.touch();
    return true;
  }
  if (deadmanDown_ && cart_[comp][sign > 0 ? 1 : 0]->isEnabled()) {
    keyComponent_ = comp;
    keySign_ = sign;
    beginCartesian(comp, sign, this, HoldGuard::Input::Keys);
    return true;
  }
  return false;
}

void JogPanel::setState(const ConsoleState& s) {
  // An observer of a shared runtime jogs nothing; a jog held when control goes stops (the hold
  // guard sees its button disabled).
  if (isEnabled() != s.inControl) setEnabled(s.inControl);
  if (const int ms = HoldGuard::refreshIntervalMs(s.deadmanTimeout); ms != refresh_.interval())
    refresh_.setInterval(ms);
  if (s.taskMask != taskMask_ || s.frame.kind != frameKind_) {
    taskMask_ = s.taskMask;
    frameKind_ = s.frame.kind;
    // A component the task cannot follow can be jogged only where it maps onto controlled
    // components: in {P} itself it cannot, so its buttons are disabled with the reason.
    for (int c = 0; c < 6; ++c) {
      const bool controlled = (taskMask_ >> c) & 1U;
      const bool usable = controlled || frameKind_ != ControlFrame::Kind::Tool;
      const QString reason = controlled
                                 ? QString()
                                 : tr("%1 about/along the tool axis is not controlled by %2: the "
                                      "truss cannot follow it "
                                      "(the task controls %3 of 6 components).%4")
                                       .arg(kCartNames[c], QString::fromStdString(manip_->name()))
                                       .arg(__builtin_popcount(taskMask_))
                                       .arg(frameKind_ == ControlFrame::Kind::Tool
                                                ? ""
                                                : tr(" In this frame only its followable part "
                                                     "moves; the rest is shown below."));
      for (int sIdx = 0; sIdx < 2; ++sIdx) {
        cart_[c][sIdx]->setEnabled(usable);
        cart_[c][sIdx]->setToolTip(reason.isEmpty() ? tr("Hold to jog %1 in {F}").arg(kCartNames[c])
                                                    : reason);
      }
    }
  }
  const double un = s.unfollowed.norm();
  if (un > 1e-9) {
    QStringList parts;
    for (int i = 0; i < 6; ++i)
      if (std::abs(s.unfollowed[i]) > 1e-9)
        parts << QString("%1 = %2 %3")
                     .arg(i < 3 ? QString("v%1_P").arg(QChar('x' + i))
                                : QString("w%1_P").arg(QChar('x' + i - 3)))
                     .arg(i < 3 ? s.unfollowed[i] : radToDeg(s.unfollowed[i]), 0, 'f', 3)
                     .arg(i < 3 ? "in/s" : "deg/s");
    unfollowed_->setText(tr("Not followed (the task cannot move there): %1").arg(parts.join(", ")));
    unfollowed_->setStyleSheet("color: #c80");
  } else {
    unfollowed_->clear();
  }
}

}  // namespace vgt::gui
