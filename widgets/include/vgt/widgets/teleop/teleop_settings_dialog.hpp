#pragma once
// The settings of the teleoperation device in use: deadband, sensitivity, lock, per-axis
// inversion and gain, the enabling control, and the calibration of neutral (the reading of
// the device let go, taken as its rest). Accepting applies them to the jog, which then waits
// for the device to be back at neutral, and saves them (teleop_settings.hpp).

#include "vgt/widgets/teleop/teleop_jog.hpp"

#include <QDialog>

#include <array>

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QSpinBox;

namespace vgt::gui {

class TeleopSettingsDialog : public QDialog {
  Q_OBJECT
 public:
  TeleopSettingsDialog(TeleopJog* jog, QWidget* parent = nullptr);
  TeleopSettings settings() const;
  // Take the device's present reading as neutral; false (and nothing taken) when the device
  // is not live.
  bool calibrateNeutral();

 private:
  void display(const TeleopSettings& s);

  TeleopJog* jog_;
  Twist neutral_ = Twist::Zero();
  QDoubleSpinBox* deadband_ = nullptr;
  QComboBox* sensitivity_ = nullptr;
  QComboBox* lock_ = nullptr;
  QComboBox* component_ = nullptr;
  QComboBox* enabling_ = nullptr;
  QSpinBox* button_ = nullptr;
  std::array<QCheckBox*, 6> invert_{};
  std::array<QDoubleSpinBox*, 6> gain_{};
  QLabel* neutralLabel_ = nullptr;
};

}  // namespace vgt::gui
