#pragma once
// Programs: an ordered list of taught waypoints, each with its target (Phi, L and the pose of
// {P} in {B}, as taught), the move's speed and a dwell time. Stored as JSON (docs/runtime.md,
// "Program format"): versioned, validated on load with errors that name the file, the JSON
// path and the reason, and saved through vgt::saveFileAtomically so that a crash or a full
// disk never leaves half a program behind.
//
// In the file, angles are in degrees and lengths in inches; in memory they are in the core's
// units (radians, inches).

#include "vgt/manipulator.hpp"
#include "vgt/result.hpp"
#include "vgt/runtime/control_law.hpp"

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace vgt {

inline constexpr int kProgramFormatVersion = 1;

// A waypoint's speed lies in [kMinWaypointSpeed, 1]: slower than a thousandth of the maximum
// is not a move an operator taught but a typo (1e-300 would take longer than the plant lives).
inline constexpr double kMinWaypointSpeed = 0.001;
// The longest dwell at a waypoint, s.
inline constexpr double kMaxDwell = 3600.0;
// How far a waypoint's real joints may lie from those its virtual joints need (module inverse
// kinematics): in inches for lengths, in degrees for angles. A taught waypoint agrees to
// rounding, and a file written by hand with two decimals (Phi of 26.64 for 26.6449) to about
// 0.02 in; a waypoint whose two halves describe different configurations is refused. The
// tolerance is a fifth of the default following-error window of a length drive (0.25 in).
inline constexpr double kWaypointJointTolerance = 0.05;

class ProgramError : public std::runtime_error {
 public:
  ProgramError(std::string file, std::string path, std::string reason);
  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }  // JSON pointer, e.g. /waypoints/2/speed
  const std::string& reason() const { return reason_; }

 private:
  std::string file_, path_, reason_;
};

struct Waypoint {
  std::string name;
  std::optional<JointVector> virtualJoints;  // Phi
  std::optional<JointVector> realJoints;     // L
  std::optional<Pose> pose;                  // {P} in {B}
  // Which of the three the move goes to; by default the first present of Phi, L, pose.
  MoveTarget::Kind target = MoveTarget::Kind::Virtual;
  double speed = 0.25;  // fraction of the maximum speed, [kMinWaypointSpeed, 1]
  double dwell = 0.0;   // s, held at the waypoint before the next, [0, kMaxDwell]
};

struct Program {
  std::string name;
  std::string manipulator;  // the config it was taught on
  std::vector<Waypoint> waypoints;

  // The move target of waypoint i.
  MoveTarget target(std::size_t i) const;
};

// Parse; `source` names the text in errors. Checks joint counts against `manipulator`, that
// every real joint lies within its limits, that Phi maps to real joints within them and, when
// a waypoint gives both, to its real joints within kWaypointJointTolerance. The file must be a
// regular file within kMaxInputFileBytes.
Program parseProgram(const std::string& text, const std::string& source,
                     const Manipulator& manipulator);
Program loadProgramFile(const std::string& path, const Manipulator& manipulator);
std::string serializeProgram(const Program& program, const Manipulator& manipulator);
// Atomic save. Fails (with the file and the reason) and leaves any existing file untouched
// when the program is invalid or the file cannot be written.
Result<> saveProgramFile(const Program& program, const Manipulator& manipulator,
                         const std::string& path);

// A waypoint from the present state (the "teach" button).
Waypoint teachWaypoint(std::string name, const Manipulator& manipulator, const JointVector& phi,
                       const JointVector& real, VirtualModel model = VirtualModel::Exact);

}  // namespace vgt
