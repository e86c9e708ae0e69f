#pragma once
// A manipulator's virtual serial chain as a URDF robot description (docs/urdf.md), for ROS 2
// tools: one URDF joint per elementary step, coupled steps as mimic joints, the rigid members
// of the real truss as cylinder visuals. Lengths in metres, angles in radians (REP 103).

#include "vgt/manipulator.hpp"

#include <string>
#include <string_view>

namespace vgt {

// The names the export gives: the link of {B} and of {P}; the link at the end of an element is
// named after the element, a step's master joint after its virtual joint Phi, and a module's
// dependent twist `<element>` + kUrdfTwistSuffix.
inline constexpr std::string_view kUrdfBaseLink = "B";
inline constexpr std::string_view kUrdfToolLink = "P";
inline constexpr std::string_view kUrdfTwistSuffix = "_twist";

// The URDF text. Throws std::invalid_argument when two elements' names collide with each other
// or with the frame links.
std::string exportUrdf(const Manipulator& manipulator, VirtualModel model);

}  // namespace vgt
