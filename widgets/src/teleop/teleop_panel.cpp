#include "vgt/widgets/teleop/teleop_panel.hpp"

#include "vgt/widgets/teleop/gamepad_device.hpp"
#include "vgt/widgets/teleop/spacemouse_device.hpp"
#include "vgt/widgets/teleop/teleop_settings.hpp"
#include "vgt/widgets/teleop/teleop_settings_dialog.hpp"

#include <QDockWidget>
#include <QPushButton>
#include <QSettings>
#include <QVBoxLayout>

namespace vgt::gui {

QStringList teleopInputKinds() {
  return {QStringLiteral("none"), QStringLiteral("spacemouse"), QStringLiteral("gamepad")};
}

TeleopPanel::TeleopPanel(InputDevice* device, ConsoleCommands* commands, QWidget* window,
                         QWidget* parent)
    : QWidget(parent) {
  setObjectName("teleopPanel");
  if (device) device->setParent(this);
  jog_ = new TeleopJog(device, commands, window, this);
  if (device) {
    QSettings store;
    QString error;
    jog_->setSettings(loadTeleopSettings(store, device->kind(), &error));
    if (!error.isEmpty()) qWarning("%s", qPrintable(error));
  }
  auto* lay = new QVBoxLayout(this);
  display_ = new TeleopDisplay(this);
  lay->addWidget(display_);
  auto* edit = new QPushButton(tr("Settings and neutral…"), this);
  edit->setObjectName("teleopEdit");
  edit->setEnabled(device != nullptr);
  lay->addWidget(edit);
  connect(edit, &QPushButton::clicked, this, &TeleopPanel::editSettings);
  connect(jog_, &TeleopJog::sampled, display_, &TeleopDisplay::setSample);
}

void TeleopPanel::editSettings() {
  if (!jog_->device()) return;
  TeleopSettingsDialog d(jog_, this);
  if (d.exec() != QDialog::Accepted) return;
  jog_->setSettings(d.settings());
  QSettings store;
  saveTeleopSettings(store, jog_->device()->kind(), jog_->settings());
}

TeleopPanel* installTeleop(QMainWindow* window, ConsoleHub* hub, const QString& kind) {
  InputDevice* device = nullptr;
  if (kind == QLatin1String("gamepad"))
    device = new GamepadDevice();
  else if (kind == QLatin1String("spacemouse"))
    device = new SpaceMouseDevice();
  else
    return nullptr;
  auto* panel = new TeleopPanel(device, hub->commands(), window, window);
  auto* dock = new QDockWidget(QObject::tr("Teleoperation input"), window);
  dock->setObjectName("dockTeleop");
  dock->setWidget(panel);
  dock->setFeatures(QDockWidget::DockWidgetMovable | QDockWidget::DockWidgetFloatable |
                    QDockWidget::DockWidgetClosable);
  window->addDockWidget(Qt::RightDockWidgetArea, dock);
  QObject::connect(hub, &ConsoleHub::stateChanged, panel->jog(), &TeleopJog::setState);
  panel->jog()->setState(hub->state());
  panel->jog()->start();
  return panel;
}

}  // namespace vgt::gui
