#pragma once
// How a 6-axis input device's deflection becomes a unit jog twist: neutral offset, deadband,
// sensitivity curve, per-axis inversion and gain, and locks. Pure functions of plain values,
// so that what the operator's hand does to the commanded rate can be checked without a device.
//
// Deflection is unitless, each component in [-1, 1] of the device's full travel, in the
// order of the Cartesian jog (x, y, z, rx, ry, rz). The result is the unit twist the console
// sends (ConsoleCommands::jogCartesian), which the runtime scales by the maximum rates and the
// speed override.

#include "vgt/types.hpp"

#include <array>

namespace vgt::teleop {

enum class Sensitivity {
  Linear,  // rate proportional to deflection past the deadband
  Cubic,   // fine control near neutral, full rate at full deflection
};

enum class Lock {
  None,
  TranslationOnly,  // rotations dropped
  RotationOnly,     // translations dropped
  DominantAxis,     // only the component with the largest shaped rate
  SingleComponent,  // only ShapingSettings::component
};

struct AxisShaping {
  double gain = 1.0;  // 0..1 of the jog speed at full deflection
  bool invert = false;
};

struct ShapingSettings {
  // The fraction of full travel around neutral that commands nothing. A device never rests
  // exactly at zero; without it a resting hand, or a stick's spring, would creep the tool.
  double deadband = 0.1;
  Sensitivity sensitivity = Sensitivity::Linear;
  std::array<AxisShaping, 6> axes{};
  Lock lock = Lock::None;
  int component = 0;  // 0..5, for Lock::SingleComponent
  // The device's reading at rest (calibrated), subtracted before anything else.
  Twist neutral = Twist::Zero();
};

// Deflection relative to the calibrated neutral, clamped to [-1, 1].
Twist centred(const Twist& deflection, const ShapingSettings& s);
// True when every component of the centred deflection lies within the deadband: the device
// asks for nothing, whatever the locks let through.
bool atNeutral(const Twist& deflection, const ShapingSettings& s);
// The unit twist for a deflection, each component in [-1, 1].
Twist shape(const Twist& deflection, const ShapingSettings& s);
// A setting out of range (deadband outside [0, 1), gain outside [0, 1], component outside
// 0..5, a non-finite value), or empty if the settings are usable.
const char* invalidReason(const ShapingSettings& s);

}  // namespace vgt::teleop
