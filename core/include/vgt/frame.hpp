#pragma once
// The frame {F} a Cartesian rate or a target pose is given in: the base {B}, the tool {P} (which
// moves with the manipulator), or a user frame fixed in {B}. One type for the controller, the
// runtime, the console and the command line.

#include "vgt/types.hpp"

#include <cstdint>

namespace vgt {

struct ControlFrame {
  enum class Kind : std::uint8_t { Base, Tool, User };
  Kind kind = Kind::Base;
  Pose pose = Pose::Identity();  // Kind::User: the pose of {F} in {B}

  static ControlFrame base() { return {}; }
  static ControlFrame tool() { return {Kind::Tool, Pose::Identity()}; }
  static ControlFrame user(const Pose& poseInBase) { return {Kind::User, poseInBase}; }
};

}  // namespace vgt
