// The hub, the jog dock, the toolbar and the status bar.
#include "vgt/widgets/panels.hpp"

#include <QAction>
#include <QApplication>
#include <QComboBox>
#include <QDialog>
#include <QDialogButtonBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QGridLayout>
#include <QGuiApplication>
#include <QKeyEvent>
#include <QLabel>
#include <QLineEdit>
#include <QSpinBox>
#include <QStatusBar>
#include <QTabWidget>
#include <QToolButton>
#include <QVBoxLayout>
#include <QWindow>

#include <cmath>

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

// ---------------------------------------------------------------------------------------------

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
  tabs_->addTab(buildCartesianTab(), "Cartesian");
  tabs_->addTab(buildJointTab(false), "Virtual joints");
  tabs_->addTab(buildJointTab(true), "Real actuators");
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
  // The deadman: a held command is re-sent well within the runtime's 150 ms timeout, but
  // only while the guard finds its input live; if the re-sends stop (a frozen UI), the
  // runtime stops the motion on its own.
  refresh_.setInterval(50);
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
  if (s.taskMask != taskMask_ || s.frame.kind != frameKind_) {
    taskMask_ = s.taskMask;
    frameKind_ = s.frame.kind;
    // A component the task cannot follow can be jogged only where it maps onto controlled
    // components: in {P} itself it cannot, so its buttons are disabled with the reason.
    for (int c = 0; c < 6; ++c) {
      const bool controlled = (taskMask_ >> c) & 1U;
      const bool usable = controlled || frameKind_ != JogFrame::Kind::Tool;
      const QString reason = controlled
                                 ? QString()
                                 : tr("%1 about/along the tool axis is not controlled by %2: the "
                                      "truss cannot follow it "
                                      "(the task controls %3 of 6 components).%4")
                                       .arg(kCartNames[c], QString::fromStdString(manip_->name()))
                                       .arg(__builtin_popcount(taskMask_))
                                       .arg(frameKind_ == JogFrame::Kind::Tool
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

// ---------------------------------------------------------------------------------------------

ConsoleToolBar::ConsoleToolBar(ConsoleCommands* commands, QWidget* parent)
    : QToolBar(tr("Console"), parent), commands_(commands) {
  setObjectName("consoleToolBar");
  enable_ = addAction(tr("Enable"));
  enable_->setObjectName("enable");
  enable_->setCheckable(true);
  enable_->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_E));
  enable_->setToolTip(tr("Enable / disable the drives (Ctrl+E)"));
  connect(enable_, &QAction::triggered, this, [this](bool on) { commands_->enable(on); });

  estop_ = new QAction(tr("E-STOP"), this);
  estop_->setObjectName("estop");
  // Esc and Pause: two keys so that one is always under the hand; application-wide.
  estop_->setShortcuts({QKeySequence(Qt::Key_Escape), QKeySequence(Qt::Key_Pause)});
  estop_->setShortcutContext(Qt::ApplicationShortcut);
  estop_->setToolTip(
      tr("Emergency stop: hold every axis now (Esc or Pause). Acknowledge and reset to continue."));
  connect(estop_, &QAction::triggered, this, [this] { commands_->estop(); });
  addAction(estop_);
  if (auto* b = qobject_cast<QToolButton*>(widgetForAction(estop_))) {
    b->setMinimumSize(110, 44);
    b->setStyleSheet(
        "QToolButton { background: #d01010; color: white; font-weight: bold; font-size: 16px;"
        " border: 3px solid #ffd000; border-radius: 6px; }");
  }
  addSeparator();

  addWidget(new QLabel(tr(" Override "), this));
  override_ = new QSpinBox(this);
  override_->setObjectName("override");
  override_->setRange(1, 100);
  override_->setSuffix(" %");
  override_->setValue(25);  // reduced speed by default while teaching
  override_->setToolTip(tr("Speed override, 1 to 100 % (Ctrl+Up / Ctrl+Down)"));
  connect(override_, &QSpinBox::valueChanged, this,
          [this](int v) { commands_->setSpeedOverride(v / 100.0); });
  addWidget(override_);
  auto* up = new QAction(this);
  up->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_Up));
  connect(up, &QAction::triggered, this, [this] { override_->setValue(override_->value() + 5); });
  auto* down = new QAction(this);
  down->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_Down));
  connect(down, &QAction::triggered, this, [this] { override_->setValue(override_->value() - 5); });
  QWidget::addAction(up);
  QWidget::addAction(down);

  addWidget(new QLabel(tr(" {F} "), this));
  frame_ = new QComboBox(this);
  frame_->setObjectName("jogFrame");
  frame_->addItem(tr("Base {B}"));
  frame_->addItem(tr("Tool {P}"));
  frame_->addItem(tr("New user frame from current pose…"));
  frame_->addItem(tr("Type a user frame…"));
  frame_->setToolTip(tr("Jog frame {F} (Ctrl+1 base, Ctrl+2 tool)"));
  frame_->setSizeAdjustPolicy(QComboBox::AdjustToMinimumContentsLengthWithIcon);
  frame_->setMinimumContentsLength(9);
  connect(frame_, &QComboBox::activated, this, [this] { applyFrame(); });
  addWidget(frame_);
  auto* fb = new QAction(this);
  fb->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_1));
  connect(fb, &QAction::triggered, this, [this] {
    frame_->setCurrentIndex(0);
    applyFrame();
  });
  auto* ft = new QAction(this);
  ft->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_2));
  connect(ft, &QAction::triggered, this, [this] {
    frame_->setCurrentIndex(1);
    applyFrame();
  });
  QWidget::addAction(fb);
  QWidget::addAction(ft);

  addWidget(new QLabel(tr(" Jog "), this));
  mode_ = new QComboBox(this);
  mode_->setObjectName("jogMode");
  mode_->addItems({tr("Continuous"), tr("Step 0.1"), tr("Step 1"), tr("Step 10")});
  mode_->setToolTip(tr("Continuous jog, or steps of 0.1, 1 or 10 (inches or degrees)"));
  connect(mode_, &QComboBox::currentIndexChanged, this, [this](int i) {
    static const double v[] = {0.0, 0.1, 1.0, 10.0};
    emit incrementChanged(JogIncrement{v[std::clamp(i, 0, 3)]});
  });
  addWidget(mode_);

  addWidget(new QLabel(tr(" Null space "), this));
  nullSpace_ = new QComboBox(this);
  nullSpace_->setObjectName("nullSpace");
  nullSpace_->addItems({"none", "ones", "limits", "manip", "obstacles"});
  nullSpace_->setToolTip(tr("Null-space objective: self-motion that leaves {P} in place"));
  gain_ = new QDoubleSpinBox(this);
  gain_->setObjectName("nullSpaceGain");
  gain_->setRange(0.0, 10.0);
  gain_->setSingleStep(0.05);
  gain_->setValue(0.1);
  gain_->setToolTip(tr("Gain k of the null-space objective"));
  auto applyNs = [this] {
    commands_->setNullSpace(static_cast<NullSpaceObjective>(nullSpace_->currentIndex()),
                            gain_->value());
  };
  connect(nullSpace_, &QComboBox::currentIndexChanged, this, applyNs);
  connect(gain_, &QDoubleSpinBox::valueChanged, this, applyNs);
  addWidget(nullSpace_);
  addWidget(gain_);

  addWidget(new QLabel(tr(" Limits "), this));
  limits_ = new QComboBox(this);
  limits_->setObjectName("limitMode");
  limits_->addItems({"stop", "scale", "sns"});
  limits_->setToolTip(
      tr("stop: halt at the first limit (the paper); scale: slow down near limits; "
         "sns: hold a saturated joint and carry on with the remaining redundancy"));
  connect(limits_, &QComboBox::currentIndexChanged, this,
          [this](int i) { commands_->setLimitMode(static_cast<LimitMode>(i)); });
  addWidget(limits_);
  commands_->setSpeedOverride(override_->value() / 100.0);
}

void ConsoleToolBar::addUserFrame(const JogFrame& f) {
  userFrames_.push_back(f);
  frame_->insertItem(frame_->count() - 2, QString::fromStdString(f.name));
  frame_->setCurrentIndex(frame_->count() - 3);
  commands_->setJogFrame(f);
}

void ConsoleToolBar::applyFrame() {
  const int i = frame_->currentIndex();
  const int users = static_cast<int>(userFrames_.size());
  if (i == 0) {
    commands_->setJogFrame(JogFrame{JogFrame::Kind::Base, "base", Pose::Identity()});
  } else if (i == 1) {
    commands_->setJogFrame(JogFrame{JogFrame::Kind::Tool, "tool", Pose::Identity()});
  } else if (i < 2 + users) {
    commands_->setJogFrame(userFrames_[static_cast<std::size_t>(i - 2)]);
  } else if (i == 2 + users) {
    JogFrame f{JogFrame::Kind::User, QString("user%1").arg(users + 1).toStdString(),
               state_.toolInBase};
    addUserFrame(f);
  } else {
    // Typed in: xyz (in) and rpy (deg) of {F} in {B}.
    QDialog d(this);
    d.setWindowTitle(tr("User frame"));
    auto* form = new QFormLayout(&d);
    auto* name = new QLineEdit(QString("user%1").arg(users + 1), &d);
    form->addRow(tr("Name"), name);
    QDoubleSpinBox* v[6];
    const char* labels[6] = {"x (in)",     "y (in)",      "z (in)",
                             "roll (deg)", "pitch (deg)", "yaw (deg)"};
    for (int k = 0; k < 6; ++k) {
      v[k] = new QDoubleSpinBox(&d);
      v[k]->setRange(k < 3 ? -10000 : -180, k < 3 ? 10000 : 180);
      v[k]->setDecimals(3);
      form->addRow(labels[k], v[k]);
    }
    auto* bb = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, &d);
    connect(bb, &QDialogButtonBox::accepted, &d, &QDialog::accept);
    connect(bb, &QDialogButtonBox::rejected, &d, &QDialog::reject);
    form->addRow(bb);
    if (d.exec() == QDialog::Accepted) {
      Pose p = Pose::Identity();
      p.translation() = Eigen::Vector3d(v[0]->value(), v[1]->value(), v[2]->value());
      p.linear() = (Eigen::AngleAxisd(degToRad(v[5]->value()), Eigen::Vector3d::UnitZ()) *
                    Eigen::AngleAxisd(degToRad(v[4]->value()), Eigen::Vector3d::UnitY()) *
                    Eigen::AngleAxisd(degToRad(v[3]->value()), Eigen::Vector3d::UnitX()))
                       .toRotationMatrix();
      addUserFrame(JogFrame{JogFrame::Kind::User, name->text().toStdString(), p});
    } else {
      frame_->setCurrentIndex(0);
      applyFrame();
    }
  }
}

void ConsoleToolBar::setState(const ConsoleState& s) {
  state_ = s;
  const bool enabled = s.mode != ConsoleMode::Disabled && s.mode != ConsoleMode::Fault;
  if (enable_->isChecked() != enabled) enable_->setChecked(enabled);
  enable_->setEnabled(s.mode != ConsoleMode::Fault);
  // Show the override the backend applies (it may have been set elsewhere), unless the
  // operator is editing it right now.
  const int pct = static_cast<int>(std::lround(s.speedOverride * 100));
  if (!override_->hasFocus() && override_->value() != pct) {
    const QSignalBlocker block(override_);
    override_->setValue(pct);
  }
}

// ---------------------------------------------------------------------------------------------

ConsoleStatus::ConsoleStatus(QStatusBar* bar) : QObject(bar) {
  auto make = [bar](const char* name) {
    auto* l = new QLabel(bar);
    l->setObjectName(name);
    l->setMargin(2);
    bar->addPermanentWidget(l);
    return l;
  };
  backend_ = make("statusBackend");
  mode_ = make("statusMode");
  fault_ = make("statusFault");
  frame_ = make("statusFrame");
  override_ = make("statusOverride");
}

void ConsoleStatus::setState(const ConsoleState& s) {
  backend_->setText(
      QString("Backend: %1 (%2)")
          .arg(QString::fromStdString(s.backend), QString::fromStdString(s.backendState)));
  const bool recovering = s.recoveryJoint >= 0;
  mode_->setText(recovering ? QString("Mode: %1 | RECOVERY %2")
                                  .arg(toString(s.mode), QString::fromStdString(s.recoveryName))
                            : QString("Mode: %1").arg(toString(s.mode)));
  mode_->setStyleSheet(recovering ? "background: #ffb000; font-weight: bold" : "");
  const bool fault = s.mode == ConsoleMode::Fault;
  fault_->setText(fault ? QString("FAULT: %1").arg(QString::fromStdString(s.faultReason))
                        : QString("No fault"));
  fault_->setStyleSheet(fault ? "background: #d01010; color: white; font-weight: bold" : "");
  frame_->setText(QString("{F}: %1").arg(QString::fromStdString(s.frame.name)));
  override_->setText(QString("Override: %1 %").arg(std::lround(s.speedOverride * 100)));
}

QString ConsoleStatus::text() const {
  return QStringList{backend_->text(), mode_->text(), fault_->text(), frame_->text(),
                     override_->text()}
      .join(" | ");
}

}  // namespace vgt::gui
