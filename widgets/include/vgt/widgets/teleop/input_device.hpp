#pragma once
// A 6-axis teleoperation input device as the console sees it: a deflection, buttons, and
// whether it is there and reporting. GamepadDevice (SDL2) and SpaceMouseDevice (libspnav)
// implement it; TeleopJog turns readings into jogs.

#include "vgt/types.hpp"

#include <QObject>
#include <QString>

#include <cstdint>

namespace vgt::gui {

struct DeviceReading {
  // Each component in [-1, 1] of full travel, in the jog's order (x, y, z, rx, ry, rz),
  // before any shaping.
  Twist deflection = Twist::Zero();
  std::uint32_t buttons = 0;  // bit n: button n held
  bool live = false;          // connected and reporting
  QString status;             // for the operator: the device's name, or why it is not live
};

class InputDevice : public QObject {
  Q_OBJECT
 public:
  using QObject::QObject;
  // The latest reading. Called from the jog's refresh timer on the UI thread.
  virtual DeviceReading read() = 0;
  // Short name for the start options and the settings ("gamepad", "spacemouse").
  virtual QString kind() const = 0;

 signals:
  // The device appeared, went away or changed its status text.
  void statusChanged(const QString& status);
};

}  // namespace vgt::gui
