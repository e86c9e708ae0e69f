#pragma once
// The teleoperation settings of each device kind, kept in the console's QSettings under
// teleop/<kind>/ (kind: "gamepad", "spacemouse"), so that each device keeps its own shaping,
// neutral and enabling control.

#include "vgt/widgets/teleop/teleop_jog.hpp"

#include <QSettings>
#include <QString>

namespace vgt::gui {

// The defaults of a device kind: deadband 0.1, linear, no lock, its own enabling button.
TeleopSettings defaultTeleopSettings(const QString& kind);
// The saved settings, or the defaults where none are saved. A saved set the shaping refuses
// (teleop::invalidReason) is not used: the defaults are, and `error` (if given) says which
// file, key and why.
TeleopSettings loadTeleopSettings(QSettings& store, const QString& kind, QString* error = nullptr);
void saveTeleopSettings(QSettings& store, const QString& kind, const TeleopSettings& s);

}  // namespace vgt::gui
