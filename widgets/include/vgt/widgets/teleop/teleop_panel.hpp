#pragma once
// The console's teleoperation input: the device chosen at start (--input, the start dialog),
// its jog, its live display and its settings, in a dock of the main window of their own.

#include "vgt/widgets/console_hub.hpp"
#include "vgt/widgets/teleop/input_device.hpp"
#include "vgt/widgets/teleop/teleop_display.hpp"
#include "vgt/widgets/teleop/teleop_jog.hpp"

#include <QMainWindow>
#include <QString>
#include <QStringList>
#include <QWidget>

namespace vgt::gui {

// The device kinds --input accepts; "none": buttons and keys only.
QStringList teleopInputKinds();

class TeleopPanel : public QWidget {
  Q_OBJECT
 public:
  // Takes ownership of `device` (may be null: no device).
  TeleopPanel(InputDevice* device, ConsoleCommands* commands, QWidget* window,
              QWidget* parent = nullptr);
  TeleopJog* jog() const { return jog_; }
  TeleopDisplay* display() const { return display_; }
  // Open the settings dialog; saves what the operator accepts.
  void editSettings();

 private:
  TeleopJog* jog_;
  TeleopDisplay* display_;
};

// Open the device of `kind` ("gamepad", "spacemouse"; anything else: none, returns null),
// put its panel in a dock of `window` (object name "dockTeleop"), follow the hub's states and
// start refreshing. A device that is not there makes a panel that says so and never moves.
TeleopPanel* installTeleop(QMainWindow* window, ConsoleHub* hub, const QString& kind);

}  // namespace vgt::gui
