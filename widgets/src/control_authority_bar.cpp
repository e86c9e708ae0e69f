#include "vgt/widgets/control_authority_bar.hpp"

#include <QAction>
#include <QLabel>

namespace vgt::gui {

ControlAuthorityBar::ControlAuthorityBar(ConsoleCommands* commands, QWidget* parent)
    : QToolBar(tr("Control"), parent), commands_(commands) {
  setObjectName("controlAuthorityBar");
  label_ = new QLabel(this);
  label_->setObjectName("controlHolder");
  label_->setMargin(4);
  addWidget(label_);
  take_ = addAction(tr("Take control"));
  take_->setObjectName("takeControl");
  take_->setToolTip(
      tr("Command the machine from this console. Refused while a motion runs; the console that "
         "held control then observes."));
  connect(take_, &QAction::triggered, this, [this] { commands_->takeControl(); });
  release_ = addAction(tr("Release control"));
  release_->setObjectName("releaseControl");
  connect(release_, &QAction::triggered, this, [this] { commands_->releaseControl(); });
  external_ = addAction(tr("External input"));
  external_->setObjectName("externalInput");
  external_->setCheckable(true);
  external_->setToolTip(
      tr("Accept Cartesian jogs (geometry_msgs/TwistStamped) from ROS 2 nodes, under the same "
         "deadman and limits, while this console holds control"));
  connect(external_, &QAction::triggered, this,
          [this](bool on) { commands_->setExternalInput(on); });
  setVisible(false);
}

void ControlAuthorityBar::setState(const ConsoleState& s) {
  if (isVisible() != s.shared) setVisible(s.shared);
  if (!s.shared) return;
  QString text;
  QString style;
  if (s.inControl) {
    text = tr("Control: this console");
    style = "background: #1a7f37; color: white; font-weight: bold";
  } else if (s.controlHolder.empty()) {
    text = tr("Observing: nobody holds control");
    style = "background: #d0d0d0; font-weight: bold";
  } else {
    text = tr("Observing: %1 holds control").arg(QString::fromStdString(s.controlHolder));
    style = "background: #ffb000; font-weight: bold";
  }
  if (label_->text() != text) {
    label_->setText(text);
    label_->setStyleSheet(style);
  }
  take_->setEnabled(!s.inControl && s.connected);
  release_->setEnabled(s.inControl);
  external_->setEnabled(s.inControl);
  if (external_->isChecked() != (s.inControl && s.externalInput))
    external_->setChecked(s.inControl && s.externalInput);
}

QString ControlAuthorityBar::text() const {
  return label_->text();
}

}  // namespace vgt::gui
