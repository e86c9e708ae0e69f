#pragma once
// Waypoint programs and their JSON file format (format "vgt-program", version 1). Angles are
// written in degrees, lengths in inches (people read these files). Saves are atomic (QSaveFile:
// written to a temporary and renamed), loads are validated against the manipulator, and any
// error names the field.
//
//   {"format": "vgt-program", "version": 1, "manipulator": "sers-8dof",
//    "waypoints": [{"name": "P1", "phi": [...], "real": [...],
//                   "pose": {"xyz": [x, y, z], "rpy": [r, p, y]}, "speed": 0.5, "dwell": 1.0}]}

#include "vgt/manipulator.hpp"

#include <QString>

#include <vector>

namespace vgt::gui {

inline constexpr int kProgramFormatVersion = 1;

struct Waypoint {
  QString name;
  JointVector phi;
  JointVector real;
  Pose pose = Pose::Identity();  // {P} in {B} when taught (for display and checking)
  double speed = 0.5;  // fraction of the maximum
  double dwell = 0.0;  // s
};

struct Program {
  QString manipulator;
  std::vector<Waypoint> waypoints;
};

QByteArray programToJson(const Program& program, const Manipulator& m);
// false and a reason ("waypoints/2/phi: expected 8 numbers") when the text is not a valid
// program for this manipulator.
bool programFromJson(const QByteArray& text, const Manipulator& m, Program& out, QString* error);
bool saveProgram(const QString& path, const Program& program, const Manipulator& m, QString* error);
bool loadProgram(const QString& path, const Manipulator& m, Program& out, QString* error);

}  // namespace vgt::gui
