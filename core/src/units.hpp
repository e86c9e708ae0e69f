#pragma once
// Inches, the core's length unit, in metres: the SI unit of URDF and of ROS 2's messages.

namespace vgt {

inline constexpr double kMetresPerInch = 0.0254;

}  // namespace vgt
