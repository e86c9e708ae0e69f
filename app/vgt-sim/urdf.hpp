#pragma once
// `vgt-sim urdf --config NAME [--output FILE]`: the manipulator's virtual serial chain as a URDF
// robot description (docs/urdf.md), for RViz and the other ROS 2 tools.
namespace vgt::cli {

extern const char* const kUrdfUsage;

// argv[0] is "urdf". Returns the exit status.
int runUrdf(int argc, char** argv);

}  // namespace vgt::cli
