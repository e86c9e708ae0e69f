#include "vgt/widgets/console_status.hpp"

#include <QLabel>
#include <QStatusBar>
#include <QStringList>

#include <cmath>

namespace vgt::gui {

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
  backend_->setToolTip(QString::fromStdString(s.backendMessage));
  const bool recovering = s.recoveryJoint >= 0;
  mode_->setText(recovering ? QString("Mode: %1 | RECOVERY %2")
                                  .arg(modeLabel(s.mode), QString::fromStdString(s.recoveryName))
                            : QString("Mode: %1").arg(modeLabel(s.mode)));
  mode_->setStyleSheet(recovering ? "background: #ffb000; font-weight: bold" : "");
  const bool fault = s.mode == Mode::Fault;
  fault_->setText(fault ? QString("FAULT: %1").arg(QString::fromStdString(s.faultReason))
                        : QString("No fault"));
  fault_->setStyleSheet(fault ? "background: #d01010; color: white; font-weight: bold" : "");
  frame_->setText(QString("{F}: %1").arg(QString::fromStdString(s.frameName)));
  override_->setText(QString("Override: %1 %").arg(std::lround(s.speedOverride * 100)));
}

QString ConsoleStatus::text() const {
  return QStringList{backend_->text(), mode_->text(), fault_->text(), frame_->text(),
                     override_->text()}
      .join(" | ");
}

}  // namespace vgt::gui
