#include "vgt/widgets/console_toolbar.hpp"
#include "vgt/runtime/runtime_config.hpp"

#include <QAction>
#include <QComboBox>
#include <QDialog>
#include <QDialogButtonBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QLabel>
#include <QLineEdit>
#include <QSpinBox>
#include <QToolButton>

#include <algorithm>
#include <cmath>

namespace vgt::gui {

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
  // The runtime's own range, in percent.
  override_->setRange(static_cast<int>(std::lround(100.0 * kMinSpeedOverride)),
                      static_cast<int>(std::lround(100.0 * kMaxSpeedOverride)));
  override_->setSuffix(" %");
  override_->setValue(static_cast<int>(std::lround(100.0 * kStartSpeedOverride)));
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

  addWidget(new QLabel(tr(" Clearance "), this));
  clearance_ = new QDoubleSpinBox(this);
  clearance_->setObjectName("clearance");
  clearance_->setRange(0.0, kMaxClearanceSetting);
  clearance_->setDecimals(2);
  clearance_->setSingleStep(0.5);
  clearance_->setSuffix(" in");
  clearance_->setValue(kDefaultClearance);
  clearance_->setKeyboardTracking(false);
  clearance_->setToolTip(
      tr("Hard minimum clearance between every truss member and every obstacle of the cell"));
  connect(clearance_, &QDoubleSpinBox::valueChanged, this,
          [this](double v) { commands_->setClearance(v); });
  addWidget(clearance_);
  commands_->setSpeedOverride(override_->value() / 100.0);
}

void ConsoleToolBar::addUserFrame(const Pose& poseInBase, const std::string& name) {
  userFrames_.push_back({name, poseInBase});
  frame_->insertItem(frame_->count() - 2, QString::fromStdString(name));
  frame_->setCurrentIndex(frame_->count() - 3);
  commands_->setJogFrame(ControlFrame::user(poseInBase), name);
}

void ConsoleToolBar::applyFrame() {
  const int i = frame_->currentIndex();
  const int users = static_cast<int>(userFrames_.size());
  if (i == 0) {
    commands_->setJogFrame(ControlFrame::base(), "base");
  } else if (i == 1) {
    commands_->setJogFrame(ControlFrame::tool(), "tool");
  } else if (i < 2 + users) {
    const UserFrame& u = userFrames_[static_cast<std::size_t>(i - 2)];
    commands_->setJogFrame(ControlFrame::user(u.poseInBase), u.name);
  } else if (i == 2 + users) {
    addUserFrame(state_.toolInBase, QString("user%1").arg(users + 1).toStdString());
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
      addUserFrame(p, name->text().toStdString());
    } else {
      frame_->setCurrentIndex(0);
      applyFrame();
    }
  }
}

void ConsoleToolBar::showSettings(const ConsoleState& s) {
  const Shown now{s.frameName, s.limitMode, s.nullSpace, s.nullSpaceGain};
  const bool first = !shown_;
  if (first || shown_->frameName != now.frameName) {
    int index = s.frame.kind == ControlFrame::Kind::Tool ? 1 : 0;
    if (s.frame.kind == ControlFrame::Kind::User) {
      const auto it = std::find_if(userFrames_.begin(), userFrames_.end(),
                                   [&](const UserFrame& u) { return u.name == s.frameName; });
      if (it == userFrames_.end()) {
        // A frame this toolbar did not make (recorded, or another console's): listed, not sent.
        userFrames_.push_back({s.frameName, s.frame.pose});
        frame_->insertItem(frame_->count() - 2, QString::fromStdString(s.frameName));
        index = frame_->count() - 3;
      } else {
        index = 2 + static_cast<int>(it - userFrames_.begin());
      }
    }
    const QSignalBlocker block(frame_);
    frame_->setCurrentIndex(index);
  }
  if (first || shown_->limitMode != now.limitMode) {
    const QSignalBlocker block(limits_);
    limits_->setCurrentIndex(static_cast<int>(s.limitMode));
  }
  if (first || shown_->nullSpace != now.nullSpace || shown_->gain != now.gain) {
    const QSignalBlocker b1(nullSpace_), b2(gain_);
    nullSpace_->setCurrentIndex(static_cast<int>(s.nullSpace));
    // No objective carries no gain: the spin box keeps the operator's for the next one.
    if (s.nullSpace != NullSpaceObjective::None) gain_->setValue(s.nullSpaceGain);
  }
  shown_ = now;
}

void ConsoleToolBar::setState(const ConsoleState& s) {
  state_ = s;
  showSettings(s);
  const bool enabled = s.mode != Mode::Disabled && s.mode != Mode::Fault;
  if (enable_->isChecked() != enabled) enable_->setChecked(enabled);
  enable_->setEnabled(s.inControl && s.mode != Mode::Fault);
  // An observer of a shared runtime commands nothing but the E-stop (control authority).
  for (QWidget* w : std::initializer_list<QWidget*>{override_, frame_, mode_, nullSpace_, gain_,
                                                    limits_, clearance_})
    w->setEnabled(s.inControl);
  // Show the override the backend applies (it may have been set elsewhere), unless the
  // operator is editing it right now.
  const int pct = static_cast<int>(std::lround(s.speedOverride * 100));
  if (!override_->hasFocus() && override_->value() != pct) {
    const QSignalBlocker block(override_);
    override_->setValue(pct);
  }
  // The clearance the controller keeps (--clearance sets it before the window exists).
  if (!clearance_->hasFocus() && std::abs(clearance_->value() - s.clearance) > 0.005) {
    const QSignalBlocker block(clearance_);
    clearance_->setValue(s.clearance);
  }
}

}  // namespace vgt::gui
